// Writes a small labelled take with opticap's own C3D writer: eight markers on
// a box that walks a circle and turns, 4 s at 120 Hz, one marker hidden for a
// short stretch. The demo prints `opticap info` for it until the full
// pipeline demo exists.
//
// usage: opticap_sample_take OUT.c3d

#include <cmath>
#include <iostream>
#include <numbers>

#include <Eigen/Geometry>

#include "opticap/core/error.h"
#include "opticap/core/trajectories.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: opticap_sample_take OUT.c3d\n";
    return 2;
  }
  using opticap::core::MarkerTrajectories;
  using opticap::core::SampleState;
  constexpr double kRateHz = 120.0;
  constexpr int kFrames = 480;
  const std::vector<std::string> names = {"BOX1", "BOX2", "BOX3", "BOX4", "BOX5", "BOX6", "BOX7", "BOX8"};
  MarkerTrajectories take(names, kFrames, kRateHz);
  for (int frame = 0; frame < kFrames; ++frame) {
    const double t = frame / kRateHz;
    const double heading = 2.0 * std::numbers::pi * t / 4.0;
    const Eigen::Vector3d centre(1.5 * std::cos(heading), 1.5 * std::sin(heading), 1.0 + 0.05 * std::sin(4.0 * t));
    const Eigen::AngleAxisd turn(heading + std::numbers::pi / 2.0, Eigen::Vector3d::UnitZ());
    for (int marker = 0; marker < 8; ++marker) {
      const Eigen::Vector3d corner((marker & 1) ? 0.2 : -0.2, (marker & 2) ? 0.15 : -0.15, (marker & 4) ? 0.1 : -0.1);
      auto& sample = take.At(frame, marker);
      if (marker == 5 && frame >= 200 && frame < 212) continue;  // hidden: stays missing
      sample.p_in_world = centre + turn * corner;
      sample.residual_m = 0.0004;
      sample.camera_mask = 0x0F;
      sample.state = SampleState::kMeasured;
    }
  }
  try {
    opticap::io::WriteC3d(opticap::io::C3dFromTrajectories(take), argv[1]);
  } catch (const opticap::core::Error& error) {
    std::cerr << "opticap_sample_take: " << error.what() << "\n";
    return 1;
  }
  return 0;
}

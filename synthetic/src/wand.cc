#include "opticap/synthetic/wand.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

constexpr double kLongestWand_m = 0.5;  // MakeWand3 and MakeWand5
constexpr int kMaxFrameCount = 10'000'000;

void RequireWandWaveOption(bool condition, const std::string& problem) {
  if (!condition) throw core::Error("wand wave options: " + problem);
}

// The wave's shape, drawn from the seed. The person walks kLanes lanes
// across the floor plan (along x or y, from a drawn corner), turning at the
// ends, while sweeping the wand up and down and turning it. The counts of
// lanes and sweeps are fixed per wave, not per second, so that a wave of any
// length sweeps the whole volume; a shorter wave is a faster one.
struct WaveShape {
  bool lanes_along_y = false;  // false: lanes run along x, stepping in y
  double along_sign = 1.0;     // which end the first lane starts from
  double across_sign = 1.0;    // which side the first lane is on
  double sweep_cycles = 0.0;   // up-and-down sweeps of the centre over the wave
  double sweep_phase = 0.0;
  double azimuth_turns = 0.0;  // turns of the axis about the vertical
  double azimuth_phase = 0.0;
  double elevation_cycles = 0.0;  // swings of the axis from down to up and back
  double elevation_phase = 0.0;
};

constexpr int kLanes = 4;

WaveShape DrawShape(SeededRandom& random) {
  WaveShape shape;
  shape.lanes_along_y = random.Uniform() < 0.5;
  shape.along_sign = random.Uniform() < 0.5 ? -1.0 : 1.0;
  shape.across_sign = random.Uniform() < 0.5 ? -1.0 : 1.0;
  shape.sweep_cycles = random.Uniform(7.5, 8.5);
  shape.sweep_phase = random.Uniform(0.0, 2.0 * std::numbers::pi);
  shape.azimuth_turns = random.Uniform(2.5, 3.5) * (random.Uniform() < 0.5 ? -1.0 : 1.0);
  shape.azimuth_phase = random.Uniform(0.0, 2.0 * std::numbers::pi);
  shape.elevation_cycles = random.Uniform(4.5, 5.5);
  shape.elevation_phase = random.Uniform(0.0, 2.0 * std::numbers::pi);
  return shape;
}

// Position along the lanes' direction (-1 .. 1) and across them (lane
// centres at -0.75, -0.25, 0.25, 0.75 of the half-width), for the wave's
// progress k in [0, kLanes]: each lane takes one unit of k, from end to end;
// the step to the next lane happens around the turn (the
// across-motion is flat mid-lane and steepest at the ends), smooth to the
// second derivative.
Eigen::Vector2d LanePosition(double k) {
  // Two terms of a triangle wave: nearly even speed along the lane, so that
  // the middle of a lane gets as many sweeps as its ends.
  const double along = -(std::cos(std::numbers::pi * k) + std::cos(3.0 * std::numbers::pi * k) / 9.0) / (1.0 + 1.0 / 9.0);
  const double u = std::clamp(k - 0.5, 0.0, kLanes - 1.0);
  const double lane = u - std::sin(2.0 * std::numbers::pi * u) / (2.0 * std::numbers::pi);  // 0 .. kLanes - 1
  const double across = -0.75 + 0.5 * lane;
  return {along, across};
}

}  // namespace

Wand MakeWand3() { return {{"wand1", "wand2", "wand3"}, {0.0, 0.12, 0.50}}; }

Wand MakeWand5() { return {{"wand1", "wand2", "wand3", "wand4", "wand5"}, {0.0, 0.08, 0.20, 0.34, 0.50}}; }

void WandWaveOptions::Check() const {
  RequireWandWaveOption(frame_count >= 2 && frame_count <= kMaxFrameCount,
          "frame_count must be in [2, " + std::to_string(kMaxFrameCount) + "]");
  RequireWandWaveOption(std::isfinite(rate_hz) && rate_hz > 0.0, "rate_hz must be positive");
  RequireWandWaveOption(std::isfinite(inset_m) && inset_m >= 0.0, "inset_m must be >= 0");
  RequireWandWaveOption(volume.size_m.allFinite(), "volume sides must be finite");
  const double least_side = 2.0 * inset_m + kLongestWand_m + 0.1;
  RequireWandWaveOption((volume.size_m.array() >= least_side).all(),
          "every volume side must be at least " + std::to_string(least_side) + " m (the wand plus the insets)");
}

core::MarkerTrajectories WaveWand(const Wand& wand, const WandWaveOptions& options, SeededRandom& random) {
  options.Check();
  if (wand.positions_m.empty() || wand.positions_m.size() != wand.marker_names.size()) {
    throw core::Error("wand: needs one position per marker name, and at least one marker");
  }
  const double half_length = 0.5 * wand.Length_m();
  const double middle = 0.5 * (wand.positions_m.front() + wand.positions_m.back());
  // The centre stays half a wand plus the inset inside every face, so that
  // the markers stay inside whatever the wand's direction.
  const Eigen::Vector3d keep_in = Eigen::Vector3d::Constant(half_length + options.inset_m);
  const Eigen::Vector3d low = options.volume.Min() + keep_in;
  const Eigen::Vector3d high = options.volume.Max() - keep_in;
  if (!((high - low).array() > 0.0).all()) {
    throw core::Error("wand wave: a " + std::to_string(wand.Length_m()) + " m wand does not fit the volume");
  }
  const Eigen::Vector3d mid = 0.5 * (low + high);
  const Eigen::Vector3d amplitude = 0.5 * (high - low);
  // Lane centres on the middles of the volume's quarters across the lanes,
  // pulled in where the wand would leave the volume.
  const Eigen::Vector3d across_scale = (0.5 * options.volume.size_m).cwiseMin(amplitude / 0.75);

  const WaveShape shape = DrawShape(random);
  core::MarkerTrajectories trajectories(wand.marker_names, options.frame_count, options.rate_hz);
  for (int frame = 0; frame < options.frame_count; ++frame) {
    const double s = static_cast<double>(frame) / (options.frame_count - 1);  // 0 .. 1 over the wave
    const double turn = 2.0 * std::numbers::pi * s;
    const Eigen::Vector2d lane = LanePosition(kLanes * s);
    const int along_axis = shape.lanes_along_y ? 1 : 0;
    const int across_axis = 1 - along_axis;
    Eigen::Vector3d centre = mid;
    centre[along_axis] += amplitude[along_axis] * shape.along_sign * lane.x();
    centre[across_axis] += across_scale[across_axis] * shape.across_sign * lane.y();
    centre.z() += amplitude.z() * std::sin(shape.sweep_cycles * turn + shape.sweep_phase);
    // The axis's elevation swings between straight down and straight up
    // (slowing to a stop at each, so the axis stays smooth) while its
    // azimuth turns steadily: over the wave it points every way.
    const double elevation = 0.5 * std::numbers::pi * std::sin(shape.elevation_cycles * turn + shape.elevation_phase);
    const double azimuth = shape.azimuth_turns * turn + shape.azimuth_phase;
    const Eigen::Vector3d axis(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                               std::sin(elevation));
    for (int m = 0; m < static_cast<int>(wand.positions_m.size()); ++m) {
      core::MarkerSample& sample = trajectories.At(frame, m);
      sample.p_in_world = centre + (wand.positions_m[static_cast<std::size_t>(m)] - middle) * axis;
      sample.residual_m = 0.0;
      sample.camera_mask = 0;
      sample.state = core::SampleState::kMeasured;
    }
  }
  return trajectories;
}

}  // namespace opticap::synthetic

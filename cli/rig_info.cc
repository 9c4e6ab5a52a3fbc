// `opticap info` for a rig file (.toml).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/core/rig.h"
#include "opticap/io/rig_file.h"

namespace opticap::cli {
namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// The optical axis (+z of the camera) in the world frame.
Eigen::Vector3d ViewDirectionInWorld(const core::Camera& camera) {
  return camera.cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
}

std::string ModelName(const core::Distortion& distortion) {
  return distortion.CoefficientCount() == 8 ? "opencv8" : "opencv5";
}

nlohmann::ordered_json Vector(const Eigen::Vector3d& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }

}  // namespace

void PrintRigInfo(const std::filesystem::path& path, bool json) {
  const core::Rig rig = io::ReadRigFile(path);

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "rig";
    out["camera_count"] = rig.cameras.size();
    out["frame_rate_hz"] = rig.frame_rate_hz;
    nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
    for (const core::Camera& camera : rig.cameras) {
      const core::Intrinsics& k = camera.intrinsics;
      nlohmann::ordered_json entry;
      entry["id"] = camera.id.value();
      entry["name"] = camera.name;
      entry["width_px"] = camera.image_size.width_px;
      entry["height_px"] = camera.image_size.height_px;
      entry["fx_px"] = k.fx_px;
      entry["fy_px"] = k.fy_px;
      entry["cx_px"] = k.cx_px;
      entry["cy_px"] = k.cy_px;
      entry["skew"] = k.skew;
      entry["model"] = ModelName(camera.distortion);
      const auto coefficients = camera.distortion.Coefficients();
      entry["distortion"] = std::vector<double>(
          coefficients.begin(), coefficients.begin() + camera.distortion.CoefficientCount());
      entry["centre_in_world_m"] = Vector(camera.CentreInWorld());
      entry["view_direction_in_world"] = Vector(ViewDirectionInWorld(camera));
      entry["time_offset_s"] = camera.time_offset_s;
      cameras.push_back(entry);
    }
    out["cameras"] = cameras;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           rig (TOML)\n");
  std::printf("cameras:          %zu\n", rig.cameras.size());
  if (rig.frame_rate_hz > 0.0) {
    std::printf("frame rate:       %g Hz\n", rig.frame_rate_hz);
  } else {
    std::printf("frame rate:       not stated\n");
  }
  for (const core::Camera& camera : rig.cameras) {
    const core::Intrinsics& k = camera.intrinsics;
    const Eigen::Vector3d centre = camera.CentreInWorld();
    const Eigen::Vector3d view = ViewDirectionInWorld(camera);
    const double azimuth_deg = std::atan2(view.y(), view.x()) * kDegreesPerRadian;
    const double down_deg = -std::asin(std::clamp(view.z(), -1.0, 1.0)) * kDegreesPerRadian;
    std::printf("\n%s (camera %d)\n", camera.name.c_str(), camera.id.value());
    std::printf("  image:          %d x %d px\n", camera.image_size.width_px, camera.image_size.height_px);
    std::printf("  fx fy cx cy:    %.3f %.3f %.3f %.3f px%s\n", k.fx_px, k.fy_px, k.cx_px, k.cy_px,
                k.skew != 0.0 ? (" (skew " + std::to_string(k.skew) + ")").c_str() : "");
    std::printf("  distortion:     %s", ModelName(camera.distortion).c_str());
    const auto coefficients = camera.distortion.Coefficients();
    const char* names[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
    for (int i = 0; i < camera.distortion.CoefficientCount(); ++i) {
      std::printf(" %s %.6g", names[i], coefficients[static_cast<std::size_t>(i)]);
    }
    std::printf("\n");
    std::printf("  centre:         (%.4f, %.4f, %.4f) m\n", centre.x(), centre.y(), centre.z());
    std::printf("  looks along:    (%.4f, %.4f, %.4f): azimuth %.1f°, %.1f° %s horizontal\n", view.x(), view.y(),
                view.z(), azimuth_deg, std::abs(down_deg), down_deg >= 0.0 ? "below" : "above");
    std::printf("  time offset:    %.9g s\n", camera.time_offset_s);
  }
}

}  // namespace opticap::cli

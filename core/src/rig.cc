#include "opticap/core/rig.h"

#include <cmath>
#include <set>

#include "opticap/core/error.h"

namespace opticap::core {

const Camera* Rig::Find(std::string_view name) const {
  for (const Camera& camera : cameras) {
    if (camera.name == name) return &camera;
  }
  return nullptr;
}

void Rig::Check() const {
  std::set<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& camera = cameras[i];
    const std::string label = "camera " + std::to_string(i) + " ('" + camera.name + "')";
    if (camera.id.value() != static_cast<int>(i)) throw Error(label + " has id " + std::to_string(camera.id.value()));
    if (!names.insert(camera.name).second) throw Error(label + ": name used twice");
    if (!(camera.intrinsics.fx_px > 0.0) || !(camera.intrinsics.fy_px > 0.0)) {
      throw Error(label + ": focal length must be positive");
    }
    if (camera.image_size.width_px <= 0 || camera.image_size.height_px <= 0) {
      throw Error(label + ": image size must be positive");
    }
    if (!(std::abs(camera.cam_from_world.rotation.norm() - 1.0) < 1e-9)) {
      throw Error(label + ": rotation is not a unit quaternion");
    }
    if (!camera.cam_from_world.translation.allFinite()) throw Error(label + ": translation is not finite");
    if (!std::isfinite(camera.time_offset_s)) throw Error(label + ": time offset is not finite");
  }
  if (!(frame_rate_hz >= 0.0) || !std::isfinite(frame_rate_hz)) throw Error("rig frame rate must be finite and >= 0");
}

}  // namespace opticap::core

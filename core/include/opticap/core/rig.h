#pragma once
// A rig: the calibrated cameras that observe one capture volume, in the world
// frame (right-handed, Z up, metres).

#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/camera.h"

namespace opticap::core {

struct Rig {
  std::vector<Camera> cameras;  // cameras[i].id == CameraId(i)
  double frame_rate_hz = 0.0;

  const Camera* Find(std::string_view name) const;
  // Throws Error when ids are not 0..n-1 in order, names repeat, a focal
  // length or image size is not positive, or a rotation is not unit.
  void Check() const;
};

}  // namespace opticap::core

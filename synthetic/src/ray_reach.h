#pragma once
// How far off a camera's optical axis a ray can be and still be trusted to
// reach its image: marker imaging skips markers beyond it, visibility marks
// them out of view. Beyond it a distortion polynomial may fold back.

#include "opticap/core/camera.h"

namespace opticap::synthetic {

// The normalised undistorted radius (|x/z, y/z|) a ray may have: 1.25 × the
// largest over the image's border (corners and edge midpoints), plus 0.05,
// with room to spare.
double MaxRayReach(const core::Camera& camera);

}  // namespace opticap::synthetic

#pragma once
// Which markers a camera sees: not behind it, inside its image, not hidden
// by the body (capsules) and not covered by nearer markers. The renderer
// draws the visible ones (marker_imaging.h); the truth lists them.

#include <span>
#include <string_view>
#include <vector>

#include "opticap/core/camera.h"
#include "opticap/synthetic/capsule.h"
#include "opticap/synthetic/marker_imaging.h"

namespace opticap::synthetic {

enum class MarkerVisibility {
  kVisible,
  kBehindCamera,       // the centre is not in front of the camera (z <= 0 in its frame)
  kOutsideImage,       // the projected centre is not inside the image by image_margin_px
  kOccludedByBody,     // the line of sight passes through a capsule
  kOccludedByMarker,   // nearer markers cover more than marker_occlusion_fraction of its image
};

// "visible", "behind_camera", "outside_image", "occluded_by_body", "occluded_by_marker".
std::string_view ToString(MarkerVisibility visibility);

struct VisibilityOptions {
  bool body_occlusion = true;
  bool marker_occlusion = true;
  // The projected centre must be at least this far inside the image's edges.
  double image_margin_px = 1.0;
  // A marker is hidden when more than this fraction of its image is covered
  // by nearer markers.
  double marker_occlusion_fraction = 0.5;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

// For each marker, whether `camera` sees it. The tests run in the order of
// the enum, and the first that fails gives the result:
// - behind the camera: the centre's depth in the camera frame is <= 0;
// - outside the image: the projected centre is less than image_margin_px
//   inside the image (or the ray is so far off axis that the distortion
//   model no longer holds);
// - occluded by the body: the segment from the camera centre to the marker,
//   stopping one marker radius short of its centre, comes closer to a
//   capsule's axis than the capsule's radius;
// - occluded by a marker: nearer markers (any in front of the camera) cover
//   more than marker_occlusion_fraction of its image, both images taken as
//   discs of angular radius asin(r / d) about the directions to their
//   centres.
std::vector<MarkerVisibility> ComputeVisibility(const core::Camera& camera, std::span<const MarkerSphere> markers,
                                                std::span<const Capsule> capsules, const VisibilityOptions& options);

}  // namespace opticap::synthetic

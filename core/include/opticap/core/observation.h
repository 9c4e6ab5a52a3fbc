#pragma once
// 2D observations: what one camera saw in one frame. Centroids follow the
// OpenCV pixel convention ((0,0) is the centre of the top-left pixel).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/ids.h"

namespace opticap::core {

// One bright blob in an image.
struct Centroid {
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();
  double diameter_px = 0.0;  // equivalent diameter of the blob's area
  double intensity = 0.0;    // summed intensity above threshold, in grey levels
  double roundness = 1.0;    // minor/major axis ratio, 1 for a disc
  bool merged = false;       // looks like two touching markers
};

// Everything one camera reported for one frame.
struct CameraFrame {
  CameraId camera;
  std::int64_t frame = 0;         // frame index from 0
  std::int64_t timestamp_ns = -1; // camera clock; -1 when unknown
  bool dropped = false;           // the camera delivered nothing for this frame
  std::vector<Centroid> centroids;
};

}  // namespace opticap::core

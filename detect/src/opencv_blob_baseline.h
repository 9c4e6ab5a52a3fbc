#pragma once
// The OpenCV pipeline that DetectBlobs is measured against, both for speed
// (bench/blob_detect_bench.cc) and for equal centroids
// (blob_detector_opencv_test.cc): cv::threshold, then
// cv::connectedComponentsWithStats (8-connected), then cv::moments of each
// component's grey levels minus the dark level over its bounding box, with
// the pixels of other components zeroed. There is no ring and no roundness
// test, so it matches DetectBlobs run with ring_px = 0 and nothing rejected
// but by size.

#include <vector>

#include <Eigen/Core>

#include "opticap/core/image.h"
#include "opticap/detect/blob_detector.h"

namespace opticap::detect {

// Centroids (pixel centres at integers) of the Mono8 image's components of
// pixels at or above options.threshold whose area lies within the disc areas
// of options.min_diameter_px and options.max_diameter_px, weighted by
// grey level − options.background_level. `centroids_px` is cleared first and
// reused so that a timing loop does not allocate. Throws core::Error unless
// the image is Mono8, the threshold mode kFixed and the background level
// given (>= 0).
void OpenCvBlobCentroids(const core::Image& image, const BlobDetectorOptions& options,
                         std::vector<Eigen::Vector2d>& centroids_px);

}  // namespace opticap::detect

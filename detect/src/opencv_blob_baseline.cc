#include "opencv_blob_baseline.h"

#include <cmath>
#include <cstdint>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "opticap/core/error.h"

namespace opticap::detect {

void OpenCvBlobCentroids(const core::Image& image, const BlobDetectorOptions& options,
                         std::vector<Eigen::Vector2d>& centroids_px) {
  if (image.Format() != core::PixelFormat::kMono8) throw core::Error("OpenCV blob baseline: the image must be Mono8");
  if (options.threshold_mode != ThresholdMode::kFixed) {
    throw core::Error("OpenCV blob baseline: only a fixed threshold is supported");
  }
  if (options.background_level < 0.0) throw core::Error("OpenCV blob baseline: the background level must be given");
  // The smallest grey level at or above the threshold, as DetectBlobs rounds it.
  const int level = static_cast<int>(std::ceil(options.threshold * 255 - 1e-9));
  const double dark = options.background_level * 255;
  const double min_area = std::numbers::pi * 0.25 * options.min_diameter_px * options.min_diameter_px;
  const double max_area = std::numbers::pi * 0.25 * options.max_diameter_px * options.max_diameter_px;
  const cv::Mat mat(image.Height(), image.Width(), CV_8UC1, const_cast<std::uint8_t*>(image.Bytes().data()));
  cv::Mat binary, labels, stats, centroids, weights;
  cv::threshold(mat, binary, level - 1, 255, cv::THRESH_BINARY);
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  centroids_px.clear();
  for (int i = 1; i < count; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area) continue;
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    mat(box).convertTo(weights, CV_64F, 1.0, -dark);
    weights.setTo(0.0, labels(box) != i);
    const cv::Moments m = cv::moments(weights);
    centroids_px.emplace_back(box.x + m.m10 / m.m00, box.y + m.m01 / m.m00);
  }
}

}  // namespace opticap::detect

#include "aruco_marker_bits.h"

#include <string>

#include <opencv2/aruco/dictionary.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/error.h"

namespace opticap::synthetic::internal {

std::vector<std::uint8_t> ArucoMarkerModules(core::ArucoDictionary dictionary, int id) {
  // core's enum has OpenCV's values.
  const cv::Ptr<cv::aruco::Dictionary> opencv = cv::aruco::getPredefinedDictionary(static_cast<int>(dictionary));
  if (id < 0 || id >= opencv->bytesList.rows) {
    throw core::Error("ArUco marker " + std::to_string(id) + " is not in " +
                      std::string(core::ArucoDictionaryName(dictionary)));
  }
  const int bits = opencv->markerSize;
  const cv::Mat code = cv::aruco::Dictionary::getBitsFromByteList(opencv->bytesList.rowRange(id, id + 1), bits);
  const int width = bits + 2;
  std::vector<std::uint8_t> modules(static_cast<std::size_t>(width * width), 0);
  for (int y = 0; y < bits; ++y) {
    for (int x = 0; x < bits; ++x) {
      modules[static_cast<std::size_t>((y + 1) * width + x + 1)] = code.at<std::uint8_t>(y, x) != 0 ? 1 : 0;
    }
  }
  return modules;
}

}  // namespace opticap::synthetic::internal

#pragma once
// The bit image of an OpenCV ArUco marker (internal to synthetic), taken
// from OpenCV's own predefined dictionary, so that a rendered ChArUco board
// decodes to its ids bit for bit.

#include <cstdint>
#include <vector>

#include "opticap/core/calibration_board.h"

namespace opticap::synthetic::internal {

// (marker_bits + 2)² cells, row 0 at the top of the marker (towards the
// board's +y), 1 white and 0 black: a one-cell black border around the
// code's bits, as cv::aruco::Dictionary::drawMarker draws it with
// borderBits = 1. Throws core::Error for an id beyond the dictionary.
std::vector<std::uint8_t> ArucoMarkerModules(core::ArucoDictionary dictionary, int id);

}  // namespace opticap::synthetic::internal

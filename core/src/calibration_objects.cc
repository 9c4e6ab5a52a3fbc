#include "opticap/core/calibration_objects.h"

#include <cmath>
#include <set>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

void CheckNames(const std::vector<std::string>& names, std::size_t count, const char* what) {
  if (names.size() != count) {
    throw Error(std::string(what) + ": " + std::to_string(names.size()) + " marker names for " + std::to_string(count) +
                " markers");
  }
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (name.empty()) throw Error(std::string(what) + ": a marker name is empty");
    if (!seen.insert(name).second) throw Error(std::string(what) + ": marker name '" + name + "' repeats");
  }
}

}  // namespace

void CalibrationWand::Check() const {
  if (positions_m.size() < 3) {
    throw Error("wand: " + std::to_string(positions_m.size()) + " markers; a wand needs at least 3");
  }
  CheckNames(marker_names, positions_m.size(), "wand");
  if (positions_m.front() != 0.0) throw Error("wand: positions_m must start at 0 (the first marker)");
  for (std::size_t i = 1; i < positions_m.size(); ++i) {
    if (!std::isfinite(positions_m[i]) || positions_m[i] <= positions_m[i - 1]) {
      throw Error("wand: positions_m must be finite and strictly increasing (marker " + marker_names[i] + ")");
    }
  }
  if (!(collinearity_tolerance_px > 0.0) || !std::isfinite(collinearity_tolerance_px)) {
    throw Error("wand: collinearity_tolerance_px must be positive");
  }
  if (!(ratio_tolerance > 0.0) || !std::isfinite(ratio_tolerance)) throw Error("wand: ratio_tolerance must be positive");
}

void CalibrationLFrame::Check() const {
  if (p_in_lframe.size() < 3) {
    throw Error("L-frame: " + std::to_string(p_in_lframe.size()) + " markers; an L-frame needs at least 3");
  }
  CheckNames(marker_names, p_in_lframe.size(), "L-frame");
  for (std::size_t i = 0; i < p_in_lframe.size(); ++i) {
    if (!p_in_lframe[i].allFinite()) throw Error("L-frame: marker " + marker_names[i] + " has a non-finite position");
    for (std::size_t j = 0; j < i; ++j) {
      if ((p_in_lframe[i] - p_in_lframe[j]).norm() < 0.01) {
        throw Error("L-frame: markers " + marker_names[j] + " and " + marker_names[i] + " are closer than 1 cm");
      }
    }
  }
  double largest_area = 0.0;
  for (std::size_t i = 1; i < p_in_lframe.size(); ++i) {
    for (std::size_t j = i + 1; j < p_in_lframe.size(); ++j) {
      largest_area = std::max(
          largest_area, (p_in_lframe[i] - p_in_lframe[0]).cross(p_in_lframe[j] - p_in_lframe[0]).norm());
    }
  }
  if (largest_area < 1e-4) throw Error("L-frame: the markers lie on one line; they must span the floor plane");
}

}  // namespace opticap::core

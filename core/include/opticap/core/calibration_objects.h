#pragma once
// The marker objects a rig calibration uses, as the user describes them in
// wand.toml and lframe.toml (docs/formats.md):
// - a wand: markers on one straight rod at known distances, waved through
//   the volume; its known lengths give the rig its metric scale;
// - an L-frame: markers laid on the floor whose known layout defines the
//   world's origin and axes (origin at the corner, x along the long arm,
//   z up).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

struct CalibrationWand {
  std::vector<std::string> marker_names;
  // Each marker's centre along the wand's axis from the first marker,
  // metres, strictly increasing from 0.
  std::vector<double> positions_m;
  // How far, in the image, a blob may lie off the line through the wand's
  // end markers and still be one of its markers (pixels).
  double collinearity_tolerance_px = 2.0;
  // How far a ratio of two marker gaps, measured in an image, may differ
  // from the wand's (relative): perspective changes image ratios by a few
  // per cent over a wand held at an angle to a camera.
  double ratio_tolerance = 0.15;

  double Length_m() const { return positions_m.empty() ? 0.0 : positions_m.back() - positions_m.front(); }
  int MarkerCount() const { return static_cast<int>(positions_m.size()); }

  // Throws Error naming the first field out of range: fewer than 3 markers,
  // names and positions of different counts or repeated names, positions
  // not starting at 0 or not strictly increasing or not finite, tolerances
  // not positive.
  void Check() const;
};

struct CalibrationLFrame {
  std::vector<std::string> marker_names;
  // Marker centres in the L-frame's own frame, metres: the corner marker
  // at the origin's x and y, x along the long arm, y along the short arm,
  // z up (marker centres sit a marker radius above the floor).
  std::vector<Eigen::Vector3d> p_in_lframe;

  int MarkerCount() const { return static_cast<int>(p_in_lframe.size()); }

  // Throws Error naming the first field out of range: fewer than 3
  // markers, names and positions of different counts or repeated names,
  // non-finite positions, markers that do not span a plane (collinear), or
  // two markers closer than 1 cm.
  void Check() const;
};

}  // namespace opticap::core

#pragma once
// A reconstructed take scored against a synthetic capture's truth
// (truth.c3d, truth_2d.csv): how many samples visible in two cameras came
// back under their own name, their 3D error, swaps, ghosts and filled
// samples. Shared by the reconstruction and calibration accuracy tests.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "opticap/core/trajectories.h"

namespace opticap::tests {

// A measured sample farther than this from its own marker's truth is wrong:
// a swap when it lies this close to another marker's truth, a ghost when it
// lies near none.
inline constexpr double kWrongSampleM = 0.010;

struct TakeScore {
  int truth_markers = 0;
  int markers_found = 0;            // truth markers with at least one measured sample under their name
  std::int64_t expected = 0;        // truth samples visible in ≥ 2 cameras
  std::int64_t reconstructed = 0;   // of those, measured under the right name
  std::int64_t measured = 0;        // measured samples in the output
  double rms_error_m = 0.0;         // measured samples of the right marker
  double max_error_m = 0.0;
  std::int64_t swaps = 0;           // measured near another marker's truth
  std::int64_t ghosts = 0;          // measured near no marker's truth
  std::int64_t filled = 0;
  double max_filled_error_m = 0.0;
  std::vector<std::string> missing_names;

  double ReconstructedPercent() const { return expected > 0 ? 100.0 * reconstructed / expected : 0.0; }
  double GhostPercent() const { return measured > 0 ? 100.0 * ghosts / measured : 0.0; }
};

void PrintScore(const std::string& what, const TakeScore& score);

core::MarkerTrajectories ReadTake(const std::filesystem::path& path);

// Scores `take` against the capture folder's truth.c3d and truth_2d.csv.
// Truth markers whose names start with '*' (e.g. HDM05's unlabelled *0 *1
// *2) are left out, but still count as "near a marker" for ghosts.
TakeScore ScoreTake(const std::filesystem::path& folder, const core::MarkerTrajectories& take);

}  // namespace opticap::tests

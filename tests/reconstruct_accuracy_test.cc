// `opticap reconstruct` against the synthetic capture's exact truth: the
// default walk (8 cameras, noise, occlusion and ghosts on) and replays of
// real takes (CMU 85_02, HDM05's HDM_bd_05-01_01_120), each rendered with
// `opticap synth`, detected with `opticap detect` and reconstructed with the
// true rig. The goals of
// docs/ACCURACY.md ("Reconstruction"):
//   3D RMS error ≤ 0.3 mm, max ≤ 2 mm (measured samples);
//   ≥ 99.5 % of the samples visible in ≥ 2 cameras reconstructed;
//   ghost samples ≤ 0.1 % of the output; 0 label swaps; every marker found;
//   gap-filled samples within 5 mm of the truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "csv_table.h"
#include "opticap/core/marker_set.h"
#include "opticap/core/trajectories.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

// A measured sample farther than this from its own marker's truth is wrong:
// a swap when it lies this close to another marker's truth, a ghost when it
// lies near none.
constexpr double kWrongSampleM = 0.010;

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

void PrintScore(const std::string& what, const TakeScore& score) {
  std::printf("%s: %d/%d markers, %.3f %% of %lld visible samples reconstructed, RMS %.4f mm, max %.3f mm, "
              "%lld swaps, %lld ghost samples (%.4f %%), %lld filled (max error %.3f mm)\n",
              what.c_str(), score.markers_found, score.truth_markers, score.ReconstructedPercent(),
              static_cast<long long>(score.expected), score.rms_error_m * 1000.0, score.max_error_m * 1000.0,
              static_cast<long long>(score.swaps), static_cast<long long>(score.ghosts), score.GhostPercent(),
              static_cast<long long>(score.filled), score.max_filled_error_m * 1000.0);
}

core::MarkerTrajectories ReadTake(const fs::path& path) { return io::TrajectoriesFromC3d(io::ReadC3d(path)); }

// Scores `take` against the capture folder's truth.c3d and truth_2d.csv.
// Truth markers whose names are not in `scored` (e.g. HDM05's unlabelled
// *0 *1 *2) are left out, but still count as "near a marker" for ghosts.
TakeScore ScoreTake(const fs::path& folder, const core::MarkerTrajectories& take) {
  const core::MarkerTrajectories truth = ReadTake(folder / "truth.c3d");
  EXPECT_EQ(take.FrameCount(), truth.FrameCount());
  const int frames = std::min(take.FrameCount(), truth.FrameCount());

  // Cameras seeing each (frame, truth marker).
  std::map<std::string, int> truth_index;
  for (int m = 0; m < truth.MarkerCount(); ++m) truth_index[truth.Names()[static_cast<std::size_t>(m)]] = m;
  std::vector<int> seen_by(static_cast<std::size_t>(truth.FrameCount() * truth.MarkerCount()), 0);
  const CsvTable truth_2d = ReadCsv(folder / "truth_2d.csv");
  const int frame_column = truth_2d.Column("frame");
  const int marker_column = truth_2d.Column("marker");
  const int visible_column = truth_2d.Column("visible");
  for (const auto& row : truth_2d.rows) {
    if (row[static_cast<std::size_t>(visible_column)] != "1") continue;
    const int frame = std::stoi(row[static_cast<std::size_t>(frame_column)]);
    const auto found = truth_index.find(row[static_cast<std::size_t>(marker_column)]);
    if (found == truth_index.end() || frame >= truth.FrameCount()) continue;
    ++seen_by[static_cast<std::size_t>(frame * truth.MarkerCount() + found->second)];
  }

  // Output column of each truth marker (by name without a subject prefix).
  TakeScore score;
  std::vector<int> column_of_truth(static_cast<std::size_t>(truth.MarkerCount()), -1);
  for (int m = 0; m < truth.MarkerCount(); ++m) {
    const std::string_view name = core::WithoutSubjectPrefix(truth.Names()[static_cast<std::size_t>(m)]);
    if (name.starts_with('*')) continue;  // an unlabelled point of the original take
    ++score.truth_markers;
    for (int c = 0; c < take.MarkerCount(); ++c) {
      if (core::WithoutSubjectPrefix(take.Names()[static_cast<std::size_t>(c)]) == name) {
        column_of_truth[static_cast<std::size_t>(m)] = c;
      }
    }
  }
  std::vector<bool> found(static_cast<std::size_t>(truth.MarkerCount()), false);
  double sum_squared = 0.0;
  std::int64_t right = 0;
  for (int frame = 0; frame < frames; ++frame) {
    for (int m = 0; m < truth.MarkerCount(); ++m) {
      const int column = column_of_truth[static_cast<std::size_t>(m)];
      const core::MarkerSample& true_sample = truth.At(frame, m);
      if (column >= 0 && true_sample.Present() &&
          seen_by[static_cast<std::size_t>(frame * truth.MarkerCount() + m)] >= 2) {
        ++score.expected;
        const core::MarkerSample& sample = take.At(frame, column);
        if (sample.state == core::SampleState::kMeasured &&
            (sample.p_in_world - true_sample.p_in_world).norm() < kWrongSampleM) {
          ++score.reconstructed;
        }
      }
    }
    for (int c = 0; c < take.MarkerCount(); ++c) {
      const core::MarkerSample& sample = take.At(frame, c);
      if (!sample.Present()) continue;
      // The truth marker of this column, and the nearest truth marker.
      int own = -1;
      for (int m = 0; m < truth.MarkerCount(); ++m) {
        if (column_of_truth[static_cast<std::size_t>(m)] == c) own = m;
      }
      double nearest_m = 1e9;
      for (int m = 0; m < truth.MarkerCount(); ++m) {
        if (m == own || !truth.At(frame, m).Present()) continue;
        nearest_m = std::min(nearest_m, (sample.p_in_world - truth.At(frame, m).p_in_world).norm());
      }
      const bool own_present = own >= 0 && truth.At(frame, own).Present();
      const double own_error_m = own_present ? (sample.p_in_world - truth.At(frame, own).p_in_world).norm() : 1e9;
      if (sample.state == core::SampleState::kFilled) {
        ++score.filled;
        if (own_present) score.max_filled_error_m = std::max(score.max_filled_error_m, own_error_m);
        continue;
      }
      ++score.measured;
      if (own_error_m < kWrongSampleM) {
        found[static_cast<std::size_t>(own)] = true;
        sum_squared += own_error_m * own_error_m;
        score.max_error_m = std::max(score.max_error_m, own_error_m);
        ++right;
      } else if (nearest_m < kWrongSampleM) {
        ++score.swaps;
      } else {
        ++score.ghosts;
      }
    }
  }
  score.rms_error_m = right > 0 ? std::sqrt(sum_squared / static_cast<double>(right)) : 0.0;
  for (int m = 0; m < truth.MarkerCount(); ++m) {
    if (column_of_truth[static_cast<std::size_t>(m)] < 0 &&
        core::WithoutSubjectPrefix(truth.Names()[static_cast<std::size_t>(m)]).starts_with('*')) {
      continue;
    }
    if (found[static_cast<std::size_t>(m)]) {
      ++score.markers_found;
    } else {
      score.missing_names.push_back(truth.Names()[static_cast<std::size_t>(m)]);
    }
  }
  return score;
}

class ReconstructAccuracy : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = MakeTempFolder("opticap-reconstruct"); }
  void TearDown() override { fs::remove_all(folder_); }

  // synth (as a frame recording) → detect → reconstruct; the take and its report.
  core::MarkerTrajectories Run(const std::vector<std::string>& synth_args, const std::string& markerset,
                               nlohmann::json* report) {
    std::vector<std::string> synth = {"synth", "--recording", "--out", folder_.string()};
    synth.insert(synth.end(), synth_args.begin(), synth_args.end());
    const CommandResult synthesized = RunOpticap(synth);
    EXPECT_EQ(synthesized.exit_status, 0) << synthesized.err;
    const CommandResult detected =
        RunOpticap({"detect", (folder_ / "frames.ocfr").string(), "--out", (folder_ / "obs.ocob").string()});
    EXPECT_EQ(detected.exit_status, 0) << detected.err;
    const CommandResult reconstructed =
        RunOpticap({"reconstruct", "--rig", (folder_ / "rig.toml").string(), "--obs", (folder_ / "obs.ocob").string(),
                    "--out", (folder_ / "take.c3d").string(), "--markerset", markerset, "--report",
                    (folder_ / "report.json").string()});
    EXPECT_EQ(reconstructed.exit_status, 0) << reconstructed.err;
    std::printf("%s", reconstructed.out.c_str());
    if (report != nullptr) {
      std::ifstream stream(folder_ / "report.json");
      *report = nlohmann::json::parse(stream);
    }
    return ReadTake(folder_ / "take.c3d");
  }

  void ExpectGoals(const std::string& what, const TakeScore& score) {
    PrintScore(what, score);
    EXPECT_EQ(score.markers_found, score.truth_markers) << ::testing::PrintToString(score.missing_names);
    EXPECT_GE(score.ReconstructedPercent(), 99.5);
    EXPECT_LE(score.rms_error_m, 0.0003);
    EXPECT_LE(score.max_error_m, 0.002);
    EXPECT_EQ(score.swaps, 0);
    EXPECT_LE(score.GhostPercent(), 0.1);
    EXPECT_LE(score.max_filled_error_m, 0.005);
  }

  fs::path folder_;
};

TEST_F(ReconstructAccuracy, DefaultWalkMeetsTheGoals) {
  nlohmann::json report;
  const core::MarkerTrajectories take = Run({"--scene", "walk"}, "cmu41", &report);
  ASSERT_EQ(take.MarkerCount(), 41);
  ExpectGoals("walk", ScoreTake(folder_, take));
  EXPECT_EQ(report["labelled_markers"], 41);
}

// A real subject (CMU 85_02, the first 4 s: standing, then moving) replayed
// through the default rig.
TEST_F(ReconstructAccuracy, ReplayOfCmu85_02MeetsTheGoals) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const fs::path file = SharedDataDir() / "c3d" / "85_02.c3d";
  const core::MarkerTrajectories take = Run({"--replay", file.string(), "--frames", "480"}, "cmu41", nullptr);
  ExpectGoals("85_02 replay", ScoreTake(folder_, take));
}

// An HDM05 subject in the HDM05 suit (the first 4 s: a T-pose, then
// walking), labelled with the hdm05 marker set. The file's three unlabelled
// points (*0..*2, copies of LFWT, CLAV and LFHD) are not scored.
TEST_F(ReconstructAccuracy, ReplayOfHdm05MeetsTheGoals) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const fs::path file = SharedDataDir() / "c3d" / "HDM_bd_05-01_01_120.c3d";
  const core::MarkerTrajectories take = Run({"--replay", file.string(), "--frames", "480"}, "hdm05", nullptr);
  ExpectGoals("HDM_bd_05-01_01_120 replay", ScoreTake(folder_, take));
}

}  // namespace
}  // namespace opticap::tests

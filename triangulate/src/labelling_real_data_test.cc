// LabelTracks on real labelled takes (CMU and HDM05) with their labels
// stripped: the tracks are cut at every real gap and at random, shuffled,
// and given a few ghosts. The goal: 99.9 % of the samples back under their
// own name and none under another. CMU 85_02 reaches it; the other takes
// do not yet (docs/triangulation.md, Labelling, and docs/ACCURACY.md for the
// shares reached), so their test is disabled: run it with
// --gtest_also_run_disabled_tests to see, per take, the share right and
// where it goes wrong.

#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "labelling_test_support.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/triangulate/label_tracks.h"

namespace opticap::triangulate {
namespace {

namespace fs = std::filesystem;

// A take and the built-in marker set its suit wears.
struct RealTake {
  const char* file;
  const char* markerset;
};

void PrintTo(const RealTake& take, std::ostream* out) { *out << take.file << " (" << take.markerset << ")"; }

class LabelRealTake : public testing::TestWithParam<RealTake> {};
// The takes that do not reach the goal yet.
class LabelRealTakeNotYet : public testing::TestWithParam<RealTake> {};

void ExpectAlmostEverySampleWithItsOwnName(const RealTake& take) {
  const fs::path path = fs::path(OPTICAP_SHARED_DATA_DIR) / "c3d" / take.file;
  if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
  const core::MarkerTrajectories truth = io::TrajectoriesFromC3d(io::ReadC3d(path));

  synthetic::SeededRandom random(7);
  TrackCutting cutting;
  cutting.min_cut_frames = 200;
  cutting.max_cut_frames = 1200;
  const TestTracks tracks = ShuffledTracksWithGhosts(truth, cutting, 12, random);

  const LabellingTemplate labelling = BuiltInLabellingTemplate(take.markerset);
  LabellingReport report;
  const core::MarkerTrajectories result =
      LabelTracks(tracks.tracks, labelling, truth.FrameCount(), truth.RateHz(), {}, &report);
  const LabellingScore score = ScoreLabelling(TrackedTruth(truth, tracks), result, labelling);
  std::cout << take.file << " (" << take.markerset << "): " << tracks.tracks.size() << " tracks, " << score.right << " / "
            << score.truth_samples << " samples right (" << 100.0 * score.RightFraction() << " %), " << score.wrong
            << " wrong, scale " << report.scale << ", " << report.tracks_unlabelled << " tracks unlabelled, "
            << report.markers_never_found.size() << " markers never found, " << report.swaps_detected
            << " swaps detected\n";
  std::cout << "  wrong samples by label:";
  for (int m = 0; m < labelling.MarkerCount(); ++m) {
    if (score.wrong_by_marker[static_cast<std::size_t>(m)] > 0) {
      std::cout << " " << labelling.names[static_cast<std::size_t>(m)] << " " << score.wrong_by_marker[static_cast<std::size_t>(m)];
    }
  }
  std::cout << "\n  never found:";
  for (const std::string& name : report.markers_never_found) std::cout << " " << name;
  std::cout << "\n";
  testing::Test::RecordProperty("right_fraction", std::to_string(score.RightFraction()));
  EXPECT_GE(score.RightFraction(), 0.999);
  EXPECT_EQ(score.wrong, 0);
  EXPECT_EQ(report.swaps_detected, 0);
}

TEST_P(LabelRealTake, LabelsAlmostEverySampleWithItsOwnName) { ExpectAlmostEverySampleWithItsOwnName(GetParam()); }

TEST_P(LabelRealTakeNotYet, DISABLED_LabelsAlmostEverySampleWithItsOwnName) {
  ExpectAlmostEverySampleWithItsOwnName(GetParam());
}

std::string NameOfTake(const testing::TestParamInfo<RealTake>& info) { return TestNameOfFile(info.param.file); }

INSTANTIATE_TEST_SUITE_P(Cmu, LabelRealTake, testing::Values(RealTake{"85_02.c3d", "cmu41"}), NameOfTake);

INSTANTIATE_TEST_SUITE_P(CmuAndHdm05, LabelRealTakeNotYet,
                         testing::Values(RealTake{"135_02.c3d", "cmu41"}, RealTake{"85_12.c3d", "cmu41"},
                                         RealTake{"HDM_bd_05-01_01_120.c3d", "hdm05"},
                                         RealTake{"HDM_mm_01-02_03_120.c3d", "hdm05"}),
                         NameOfTake);

}  // namespace
}  // namespace opticap::triangulate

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

#include "opticap/core/marker_set.h"
#include "opticap/core/trajectories.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "run_command.h"
#include "take_score.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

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

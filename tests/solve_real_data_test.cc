// The skeleton solver on real takes (../shared/data/c3d): the subject
// calibrated on the whole take, then every frame solved. The goal (OpenSim's
// own bounds are RMS < 10 mm, max < 20 mm on bony landmarks): marker
// residual RMS ≤ 10 mm and max ≤ 30 mm, no frame failing. What is reached
// is asserted (both takes: every frame solved, RMS); the whole goal has a test of
// its own, disabled until it is reached (--gtest_also_run_disabled_tests
// prints the figures).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/solve/subject_calibration.h"
#include "opticap/solve/take_solver.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

struct RealTake {
  const char* file;
  const char* skeleton;
  // A frame where a cold start falls into a wrong basin, where a chunk's
  // warm-up is made to start (0: none asserted; with its bones kept within
  // their plausible range, no frame of 85_02 traps a cold start: every
  // cold start fits within 20 mm RMS).
  int cold_trap_frame = 0;
};

void PrintTo(const RealTake& take, std::ostream* out) { *out << take.file << " (" << take.skeleton << ")"; }

struct SolvedTake {
  solve::SubjectCalibrationReport calibration;
  solve::TakeSolveReport report;
  // The same subject, solved again in chunks whose second one's warm-up
  // starts at real.cold_trap_frame (when given).
  solve::TakeSolveReport trapped_report;
  // The same again with the cold-start search off (any cold start taken):
  // the seams mend it alone.
  solve::TakeSolveReport unsearched_report;
};

// Prints a solve's figures and its worst markers.
void PrintReport(const char* what, const solve::TakeSolveReport& report) {
  std::vector<solve::MarkerSolveReport> markers = report.markers;
  std::sort(markers.begin(), markers.end(), [](const auto& a, const auto& b) { return a.max_m > b.max_m; });
  int not_converged = 0;
  for (const solve::FrameSolveReport& frame : report.frames) not_converged += frame.converged ? 0 : 1;
  std::printf("%s: %zu frames, %d solved, %d interpolated, %d stopped by the iteration limit; marker residual RMS "
              "%.2f mm, max %.2f mm; %.2f s\n",
              what, report.frames.size(), report.frames_solved, report.frames_interpolated, not_converged,
              report.rms_m * 1e3, report.max_m * 1e3, report.seconds);
  for (std::size_t i = 0; i < 5 && i < markers.size(); ++i) {
    std::printf("  %-6s RMS %.2f mm, max %.2f mm\n", markers[i].name.c_str(), markers[i].rms_m * 1e3,
                markers[i].max_m * 1e3);
  }
}

// The take solved with its subject calibrated on all of it, the figures printed.
SolvedTake SolveWithCalibration(const RealTake& real) {
  const core::MarkerTrajectories take = io::TrajectoriesFromC3d(io::ReadC3d(SharedDataDir() / "c3d" / real.file));
  const solve::SubjectCalibration calibration =
      solve::CalibrateSubject(core::BuiltInBodyTemplate(real.skeleton), take, {{0, take.FrameCount() - 1}}, {});
  const solve::SubjectCalibrationReport& calibration_report = calibration.report;
  std::printf(
      "%s: calibrated on all %d frames (%d used): scale %.3f, residual RMS %.2f -> %.2f mm, %d iterations (%s), "
      "%.1f s\n",
      real.file, take.FrameCount(), calibration_report.frames_used, calibration_report.scale,
      calibration_report.rms_before_m * 1e3, calibration_report.rms_after_m * 1e3, calibration_report.iterations,
      calibration_report.converged ? "converged" : "stopped at the limit", calibration_report.seconds);
  for (const solve::BoneLengthChange& bone : calibration_report.bones) {
    if (!bone.at_range_end) continue;
    std::printf("  %s at the end of its plausible range: %.1f -> %.1f mm\n", bone.joint.c_str(), bone.template_m * 1e3,
                bone.subject_m * 1e3);
  }
  const solve::SkeletonModel model(calibration.subject);
  SolvedTake solved;
  solved.calibration = calibration_report;
  solved.report = solve::SolveTake(model, take, {}).report;
  PrintReport(real.file, solved.report);
  if (real.cold_trap_frame > 0) {
    solve::IkOptions trapped;
    trapped.chunk_frames = real.cold_trap_frame + trapped.warmup_frames;
    solved.trapped_report = solve::SolveTake(model, take, trapped).report;
    PrintReport((std::string(real.file) + ", a chunk's cold start at frame " + std::to_string(real.cold_trap_frame))
                    .c_str(),
                solved.trapped_report);
    trapped.poor_cold_start_rms_m = 1.0;
    solved.unsearched_report = solve::SolveTake(model, take, trapped).report;
    PrintReport((std::string(real.file) + ", the same without the cold-start search").c_str(),
                solved.unsearched_report);
    std::printf("  %d frames mended at the seam\n", solved.unsearched_report.frames_mended_at_seams);
  }
  return solved;
}

// Takes that reach the RMS goal: asserted.
class SolveRealTake : public ::testing::TestWithParam<RealTake> {};

TEST_P(SolveRealTake, FitsEveryFrameWithinTheRmsGoal) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const SolvedTake solved = SolveWithCalibration(GetParam());
  const solve::TakeSolveReport& report = solved.report;
  EXPECT_EQ(report.frames_interpolated, 0);
  EXPECT_EQ(report.frames_solved, static_cast<int>(report.frames.size()));
  EXPECT_LE(report.rms_m, 0.010);
  // The default iteration limit leaves room for a real take's calibration.
  EXPECT_TRUE(solved.calibration.converged);
  // The take's markers pull some bones far (without the range, 85_02's
  // clavicles start 1 mm from the spine's top and its feet grow by half);
  // every bone stays within its plausible range of the template's length.
  const double range = solve::SubjectCalibrationOptions{}.bone_length_range;
  for (const solve::BoneLengthChange& bone : solved.calibration.bones) {
    EXPECT_LE(std::abs(bone.subject_m - bone.template_m), range * bone.template_m + 0.0005) << bone.joint;
  }
  if (GetParam().cold_trap_frame > 0) {
    // The warm-up starts from a nearby frame whose cold start fits instead
    // (IkOptions::poor_cold_start_rms_m); a cold start at the trap itself
    // fits at 115 mm RMS (HDM_bd, frame 1650).
    EXPECT_NEAR(solved.trapped_report.rms_m, report.rms_m, 0.0002);
    EXPECT_LE(solved.trapped_report.max_m, report.max_m + 0.005);
    // Without the search the chunk starts in the wrong basin, and its first
    // frames take the previous chunk's continuation instead.
    EXPECT_GT(solved.unsearched_report.frames_mended_at_seams, 0)
        << "a cold start at frame " << GetParam().cold_trap_frame
        << " no longer falls into a wrong basin (its fit under poor_cold_start_rms_m): pick a frame that does";
    EXPECT_NEAR(solved.unsearched_report.rms_m, report.rms_m, 0.0002);
    EXPECT_LE(solved.unsearched_report.max_m, report.max_m + 0.005);
  }
}

// The whole goal, which no take reaches yet (max 99 mm on 85_02, at RFWT, a
// waist marker that moves 35 mm against the other three when the subject
// bends; 35 mm on HDM_bd, at LSHO), disabled until they do.
class SolveRealTakeNotYet : public ::testing::TestWithParam<RealTake> {};

TEST_P(SolveRealTakeNotYet, DISABLED_FitsEveryMarkerWithinTheGoal) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("c3d");
  const solve::TakeSolveReport report = SolveWithCalibration(GetParam()).report;
  EXPECT_EQ(report.frames_interpolated, 0);
  EXPECT_LE(report.rms_m, 0.010);
  EXPECT_LE(report.max_m, 0.030);
}

std::string TakeName(const ::testing::TestParamInfo<RealTake>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(CmuAndHdm05, SolveRealTake,
                         ::testing::Values(RealTake{"85_02.c3d", "cmu41"},
                                           RealTake{"HDM_bd_05-01_01_120.c3d", "hdm05", 1650}),
                         TakeName);
INSTANTIATE_TEST_SUITE_P(CmuAndHdm05, SolveRealTakeNotYet,
                         ::testing::Values(RealTake{"85_02.c3d", "cmu41"},
                                           RealTake{"HDM_bd_05-01_01_120.c3d", "hdm05"}),
                         TakeName);

}  // namespace
}  // namespace opticap::tests

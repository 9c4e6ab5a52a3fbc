// `opticap solve` on a synthetic take with exact truth: the cmu41 subject
// walking for 60 frames, its markers exactly where forward kinematics puts
// them, written as C3D in mm. The solved BVH, read back, puts every joint
// where the truth does; other BVH orders, units and axes give the same world
// positions; frames with too few markers are interpolated and counted; bad
// input is one line naming the file; and, where Blender is installed, its
// own BVH importer reads the solver's file as opticap does.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/body_template.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/motion.h"
#include "opticap/core/trajectories.h"
#include "opticap/io/bvh_file.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/subject_pose.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 60;

// World position of every joint by name, per frame (metres).
using JointTrack = std::vector<std::map<std::string, Eigen::Vector3d>>;

JointTrack JointTrackOf(const core::Skeleton& skeleton, const core::Motion& motion) {
  JointTrack track;
  for (const core::Pose& pose : motion.frames) {
    const core::WorldPose world = core::ForwardKinematics(skeleton, pose);
    auto& joints = track.emplace_back();
    for (int joint = 0; joint < skeleton.JointCount(); ++joint) {
      joints[skeleton.joint(joint).name] = world.joint_in_world[joint];
    }
  }
  return track;
}

// The joints of a solved BVH in opticap's world, metres.
JointTrack JointTrackOfBvh(const fs::path& bvh, const io::BvhImportOptions& options) {
  const io::BvhMotion motion = io::MotionFromBvh(io::ReadBvh(bvh), options);
  return JointTrackOf(motion.skeleton, motion.motion);
}

struct TrackDifference {
  double max_m = 0.0;
  std::string worst_joint;
  int compared = 0;  // joint positions
  int missing = 0;   // expected joints `actual` lacks
};

// `actual` against `expected` over the frames given (all when empty), every
// joint of `expected` but those in `skipped`.
TrackDifference Difference(const JointTrack& expected, const JointTrack& actual,
                           const std::vector<std::string>& skipped = {}, const std::vector<int>& frames = {}) {
  TrackDifference difference;
  std::vector<int> compared = frames;
  if (compared.empty()) {
    for (int frame = 0; frame < static_cast<int>(expected.size()); ++frame) compared.push_back(frame);
  }
  for (int frame : compared) {
    if (frame >= static_cast<int>(actual.size())) {
      difference.missing += static_cast<int>(expected[frame].size());
      continue;
    }
    for (const auto& [name, position] : expected[frame]) {
      if (std::find(skipped.begin(), skipped.end(), name) != skipped.end()) continue;
      const auto found = actual[frame].find(name);
      if (found == actual[frame].end()) {
        ++difference.missing;
        continue;
      }
      ++difference.compared;
      const double error = (found->second - position).norm();
      if (error > difference.max_m) {
        difference.max_m = error;
        difference.worst_joint = name;
      }
    }
  }
  return difference;
}

int LineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

bool Holds(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The subject, its true motion and its markers, and the take written once
// for the whole suite.
class CliSolveTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new fs::path(MakeTempFolder("opticap-cli-solve"));
    subject_ = new core::BodyTemplate(core::BuiltInBodyTemplate("cmu41"));
    synthetic::ProceduralMotionOptions options;
    options.kind = synthetic::MotionKind::kWalk;
    options.frame_count = kFrames;
    truth_ = new core::Motion(synthetic::MakeProceduralMotion(*subject_, options));
    markers_ = new core::MarkerTrajectories(synthetic::MarkerTrajectoriesFromMotion(*subject_, *truth_));
    WriteTake(*markers_, TakePath());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*folder_);
    delete folder_;
    delete subject_;
    delete truth_;
    delete markers_;
    delete default_run_;
    default_run_ = nullptr;
  }

  static fs::path TakePath() { return *folder_ / "take.c3d"; }
  // The solver's default run on the take, made when first asked for.
  static const CommandResult& DefaultRun() {
    if (default_run_ == nullptr) {
      default_run_ = new CommandResult(Solve(TakePath(), {"--report", DefaultReportPath().string()}, DefaultBvhPath()));
    }
    return *default_run_;
  }
  static fs::path DefaultBvhPath() { return *folder_ / "take.bvh"; }
  static fs::path DefaultReportPath() { return *folder_ / "report.json"; }

  static void WriteTake(const core::MarkerTrajectories& take, const fs::path& path,
                        const io::C3dWriteOptions& options = {}) {
    io::WriteC3d(io::C3dFromTrajectories(take, "mm"), path, options);
  }

  static CommandResult Solve(const fs::path& take, const std::vector<std::string>& extra, const fs::path& bvh) {
    std::vector<std::string> args = {"solve", take.string(), "--skeleton", "cmu41", "--out", bvh.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunOpticap(args);
  }

  static nlohmann::json ReadJson(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  }

  static JointTrack TruthTrack() { return JointTrackOf(subject_->skeleton, *truth_); }

  // `result` failed with `status` and one line "opticap solve: …" holding
  // every one of `parts`; no BVH was written at `bvh`.
  static void ExpectOneLineError(const CommandResult& result, int status, const std::vector<std::string>& parts,
                                 const fs::path& bvh) {
    EXPECT_EQ(result.exit_status, status) << result.err;
    EXPECT_EQ(LineCount(result.err), 1) << result.err;
    EXPECT_EQ(result.err.rfind("opticap solve: ", 0), 0u) << result.err;
    for (const std::string& part : parts) EXPECT_TRUE(Holds(result.err, part)) << "'" << part << "' in " << result.err;
    EXPECT_FALSE(fs::exists(bvh));
  }

  static fs::path* folder_;
  static core::BodyTemplate* subject_;
  static core::Motion* truth_;
  static core::MarkerTrajectories* markers_;
  static CommandResult* default_run_;
};

fs::path* CliSolveTest::folder_ = nullptr;
core::BodyTemplate* CliSolveTest::subject_ = nullptr;
core::Motion* CliSolveTest::truth_ = nullptr;
core::MarkerTrajectories* CliSolveTest::markers_ = nullptr;
CommandResult* CliSolveTest::default_run_ = nullptr;

// Perfect markers: every joint within 1 mm of the truth in every frame but
// Neck1, which no marker fixes (the head's rotation may be shared between
// Neck, Neck1 and Head, moving Neck1 on a circle; the marker set fixes the
// Head's position and orientation).
TEST_F(CliSolveTest, ExactTakeSolvesToTheTrueJointPositions) {
  const CommandResult& result = DefaultRun();
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_FALSE(Holds(result.err, "warning")) << result.err;
  EXPECT_TRUE(Holds(result.out, "60 solved, 0 interpolated")) << result.out;
  EXPECT_TRUE(Holds(result.out, "written to:     " + DefaultBvhPath().string())) << result.out;

  const JointTrack solved = JointTrackOfBvh(DefaultBvhPath(), {0.01, io::BvhUpAxis::kY});
  ASSERT_EQ(solved.size(), static_cast<std::size_t>(kFrames));
  const TrackDifference difference = Difference(TruthTrack(), solved, {"Neck1"});
  EXPECT_EQ(difference.missing, 0);
  EXPECT_EQ(difference.compared, kFrames * (subject_->skeleton.JointCount() - 1));
  EXPECT_LT(difference.max_m, 1e-3) << "worst joint " << difference.worst_joint;
  std::printf("joints against the truth: %d positions, max error %.4f mm (%s)\n", difference.compared,
              difference.max_m * 1000.0, difference.worst_joint.c_str());

  const nlohmann::json report = ReadJson(DefaultReportPath());
  EXPECT_EQ(report["skeleton"], "cmu41");
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["frames_solved"], kFrames);
  EXPECT_EQ(report["frames_interpolated"], 0);
  // Each chunk starts cold in warm-up frames of its own, the first one after
  // frame 1, solving back to it: no frame of the take starts cold.
  EXPECT_EQ(report["cold_starts"], 0);
  EXPECT_GE(report["threads"].get<int>(), 1);
  EXPECT_GE(report["time_s"].get<double>(), 0.0);
  EXPECT_LT(report["rms_mm"].get<double>(), 0.1);
  EXPECT_LE(report["rms_mm"].get<double>(), report["max_mm"].get<double>());
  EXPECT_TRUE(report["missing_markers"].empty());
  EXPECT_TRUE(report["unused_labels"].empty());
  ASSERT_EQ(report["per_marker"].size(), subject_->marker_set.markers.size());
  for (std::size_t m = 0; m < subject_->marker_set.markers.size(); ++m) {
    const nlohmann::json& marker = report["per_marker"][m];
    EXPECT_EQ(marker["name"], subject_->marker_set.markers[m].name);
    EXPECT_EQ(marker["samples"], kFrames);
    EXPECT_LT(marker["rms_mm"].get<double>(), 0.1) << marker;
    EXPECT_LE(marker["rms_mm"].get<double>(), marker["max_mm"].get<double>());
  }
  ASSERT_EQ(report["per_frame"].size(), static_cast<std::size_t>(kFrames));
  for (int frame = 0; frame < kFrames; ++frame) {
    const nlohmann::json& entry = report["per_frame"][frame];
    EXPECT_EQ(entry["frame"], frame + 1);  // C3D numbering
    EXPECT_EQ(entry["outcome"], "solved");
    EXPECT_EQ(entry["markers_seen"], static_cast<int>(subject_->marker_set.markers.size()));
    EXPECT_GE(entry["iterations"].get<int>(), 0);
    EXPECT_LT(entry["max_mm"].get<double>(), 1.0);
  }
  EXPECT_EQ(report["per_frame"][0]["cold_start"], false);
  EXPECT_TRUE(report["warnings"].empty());
}

// Another Euler order, unit and up axis are only another way of writing
// the same motion: the world joint positions agree to print precision.
TEST_F(CliSolveTest, EulerUnitsAndUpAxisKeepTheWorldJointPositions) {
  ASSERT_EQ(DefaultRun().exit_status, 0) << DefaultRun().err;
  const fs::path bvh = *folder_ / "xyz_mm_z.bvh";
  const CommandResult result = Solve(TakePath(), {"--euler", "XYZ", "--units", "mm", "--up", "z"}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(Slurp(bvh), "CHANNELS 3 Xrotation Yrotation Zrotation"));
  const JointTrack reference = JointTrackOfBvh(DefaultBvhPath(), {0.01, io::BvhUpAxis::kY});
  const JointTrack other = JointTrackOfBvh(bvh, {0.001, io::BvhUpAxis::kZ});
  const TrackDifference difference = Difference(reference, other);
  EXPECT_EQ(difference.missing, 0);
  EXPECT_EQ(difference.compared, kFrames * subject_->skeleton.JointCount());
  EXPECT_LT(difference.max_m, 1e-9) << "worst joint " << difference.worst_joint;
}

// Frames 21..23 (C3D numbering) keep only 4 of the 41 markers: they are not
// solved but interpolated, flagged in the report, counted in the summary and
// warned about; their joints stay near the truth.
TEST_F(CliSolveTest, FramesWithTooFewMarkersAreInterpolatedAndCounted) {
  core::MarkerTrajectories take = *markers_;
  const std::vector<int> blanked = {20, 21, 22};
  for (int frame : blanked) {
    for (int marker = 4; marker < take.MarkerCount(); ++marker) take.At(frame, marker).state = core::SampleState::kMissing;
  }
  const fs::path c3d = *folder_ / "sparse.c3d";
  const fs::path bvh = *folder_ / "sparse.bvh";
  const fs::path report_path = *folder_ / "sparse.json";
  WriteTake(take, c3d);
  const CommandResult result = Solve(c3d, {"--report", report_path.string()}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.out, "57 solved, 3 interpolated")) << result.out;
  EXPECT_TRUE(Holds(result.err, "warning: " + c3d.string() +
                                    ": 3 frames had too few markers and were interpolated between solved frames: 21-23"))
      << result.err;

  const nlohmann::json report = ReadJson(report_path);
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["frames_solved"], kFrames - 3);
  EXPECT_EQ(report["frames_interpolated"], 3);
  for (int frame = 0; frame < kFrames; ++frame) {
    const bool blank = std::find(blanked.begin(), blanked.end(), frame) != blanked.end();
    const nlohmann::json& entry = report["per_frame"][frame];
    EXPECT_EQ(entry["outcome"], blank ? "interpolated" : "solved") << entry;
    EXPECT_EQ(entry["markers_seen"], blank ? 4 : take.MarkerCount()) << entry;
  }
  // Samples count in solved frames only.
  for (const nlohmann::json& marker : report["per_marker"]) EXPECT_EQ(marker["samples"], kFrames - 3) << marker;
  const JointTrack solved = JointTrackOfBvh(bvh, {0.01, io::BvhUpAxis::kY});
  const TrackDifference solved_frames = Difference(TruthTrack(), solved, {"Neck1"});
  const TrackDifference between = Difference(TruthTrack(), solved, {"Neck1"}, blanked);
  EXPECT_EQ(solved_frames.missing, 0);
  EXPECT_LT(between.max_m, 0.01) << "worst joint " << between.worst_joint;
  std::printf("interpolated frames against the truth: max error %.2f mm (%s)\n", between.max_m * 1000.0,
              between.worst_joint.c_str());
}

// A template marker the take lacks is a warning naming it, and in the
// report; a label the template does not know is listed as unused.
TEST_F(CliSolveTest, MissingMarkersAreAWarningAndUnknownLabelsAreListed) {
  std::vector<std::string> names = markers_->Names();
  const std::string renamed = names[7];
  names[7] = "Extra1";
  core::MarkerTrajectories take(names, kFrames, markers_->RateHz(), markers_->FirstFrame());
  for (int frame = 0; frame < kFrames; ++frame) {
    for (int marker = 0; marker < take.MarkerCount(); ++marker) take.At(frame, marker) = markers_->At(frame, marker);
  }
  const fs::path c3d = *folder_ / "renamed.c3d";
  const fs::path bvh = *folder_ / "renamed.bvh";
  const fs::path report_path = *folder_ / "renamed.json";
  WriteTake(take, c3d);
  const CommandResult result = Solve(c3d, {"--report", report_path.string(), "--threads", "2"}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.err, "warning: " + c3d.string() + ": 1 markers of cmu41 are not in the take: " + renamed))
      << result.err;
  EXPECT_TRUE(Holds(result.out, "not in the take: " + renamed)) << result.out;
  const nlohmann::json report = ReadJson(report_path);
  EXPECT_EQ(report["missing_markers"], nlohmann::json::array({renamed}));
  EXPECT_EQ(report["unused_labels"], nlohmann::json::array({"Extra1"}));
  EXPECT_EQ(report["frames_solved"], kFrames);
  EXPECT_EQ(report["warnings"].size(), 1u);
}

TEST_F(CliSolveTest, MissingAndCorruptTakesAreErrorsNamingTheFile) {
  const fs::path bvh = *folder_ / "never.bvh";
  const fs::path absent = *folder_ / "absent.c3d";
  ExpectOneLineError(Solve(absent, {}, bvh), 1, {absent.string() + ": "}, bvh);
  const fs::path corrupt = *folder_ / "corrupt.c3d";
  std::ofstream(corrupt, std::ios::binary) << std::string(700, 'x');
  ExpectOneLineError(Solve(corrupt, {}, bvh), 1, {corrupt.string() + ": "}, bvh);
}

// An unlabelled take (as `opticap reconstruct` writes without --markerset)
// names the file, the labels on both sides and how to label it.
TEST_F(CliSolveTest, UnlabelledTakeIsAnErrorWithTheHintToLabelIt) {
  std::vector<std::string> names;
  for (int marker = 0; marker < markers_->MarkerCount(); ++marker) names.push_back("*" + std::to_string(marker));
  core::MarkerTrajectories take(names, kFrames, markers_->RateHz(), markers_->FirstFrame());
  for (int frame = 0; frame < kFrames; ++frame) {
    for (int marker = 0; marker < take.MarkerCount(); ++marker) take.At(frame, marker) = markers_->At(frame, marker);
  }
  const fs::path c3d = *folder_ / "unlabelled.c3d";
  const fs::path bvh = *folder_ / "unlabelled.bvh";
  WriteTake(take, c3d);
  ExpectOneLineError(Solve(c3d, {}, bvh), 1,
                     {c3d.string() + ": no trajectory of the take is labelled", "*0, *1",
                      "label it first: opticap reconstruct ... --markerset cmu41"},
                     bvh);
}

// A sample position that is not finite: an integer C3D whose scale times a
// stored coordinate leaves float's range reads as infinite. The error names
// the file, the marker and the frame.
TEST_F(CliSolveTest, NonFiniteSampleIsAnErrorNamingFileMarkerAndFrame) {
  io::C3dWriteOptions options;
  options.storage = io::C3dStorage::kInteger;
  options.point_scale = 1.1e34;  // every coordinate of the take rounds to 0
  const fs::path c3d = *folder_ / "overflow.c3d";
  const fs::path bvh = *folder_ / "overflow.bvh";
  WriteTake(*markers_, c3d, options);
  // Frame 1, point 3's x word := 32767: 32767 × 1.1e34 is beyond float's range (3.4e38).
  std::string bytes = Slurp(c3d);
  ASSERT_GT(bytes.size(), 18u);
  const int data_start_block = static_cast<unsigned char>(bytes[16]) | static_cast<unsigned char>(bytes[17]) << 8;
  const std::size_t at = static_cast<std::size_t>(data_start_block - 1) * 512 + 3 * 8;
  ASSERT_LT(at + 2, bytes.size());
  const std::int16_t big = 32767;
  bytes[at] = static_cast<char>(big & 0xFF);
  bytes[at + 1] = static_cast<char>(big >> 8);
  std::ofstream(c3d, std::ios::binary) << bytes;
  ExpectOneLineError(Solve(c3d, {}, bvh), 1,
                     {c3d.string() + ": marker " + markers_->Names()[3] + " at frame 1 has a position that is not finite"},
                     bvh);
}

TEST_F(CliSolveTest, UnknownSkeletonAndBadTemplateFilesAreErrors) {
  const fs::path bvh = *folder_ / "never.bvh";
  ExpectOneLineError(RunOpticap({"solve", TakePath().string(), "--skeleton", "cmu99", "--out", bvh.string()}), 1,
                     {"'cmu99' is neither a built-in body template (cmu41, hdm05, generic) nor a file"}, bvh);

  const std::string head = "[template]\nname = \"bad\"\nheight_m = 1.7\nmarker_radius_m = 0.007\n"
                           "\n[[joints]]\nname = \"Root\"\nparent = \"\"\noffset_m = [0, 0, 1]\ntype = \"free\"\n";
  const auto joint = [](const std::string& name, const std::string& parent) {
    return "\n[[joints]]\nname = \"" + name + "\"\nparent = \"" + parent + "\"\noffset_m = [0, 0, 0.1]\ntype = \"ball\"\n";
  };
  struct Case {
    std::string name;
    std::string text;
    std::string problem;
  };
  const std::vector<Case> cases = {
      {"cycle.toml", head + joint("A", "B") + joint("B", "A"),
       "joints[1] (A) parent: 'B' comes after its child (joints[2]); list parents first"},
      {"duplicate.toml", head + joint("A", "Root") + joint("A", "Root"),
       "joints[2] name: 'A' (line 19) is the name of joints[1] (line 13) too"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path file = *folder_ / c.name;
    std::ofstream(file) << c.text;
    ExpectOneLineError(RunOpticap({"solve", TakePath().string(), "--skeleton", file.string(), "--out", bvh.string()}),
                       1, {file.string() + ": " + c.problem}, bvh);
  }
}

TEST_F(CliSolveTest, BadOptionValuesAreUsageErrors) {
  const fs::path bvh = *folder_ / "never.bvh";
  const fs::path file = *folder_ / "cmu41.toml";
  std::ofstream(file) << "[template]\n";  // never read: --height is refused first
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--euler", "XYX"}, "--euler must be one of XYZ XZY YXZ YZX ZXY ZYX, got 'XYX'"},
      {{"--units", "furlong"}, "--units must be m, cm, mm, in or a positive number, got 'furlong'"},
      {{"--units", "-2"}, "--units must be m, cm, mm, in or a positive number, got '-2'"},
      {{"--up", "x"}, "--up must be y or z, got 'x'"},
      {{"--threads", "-1"}, "--threads must be in 0..1024"},
      {{"--threads", "two"}, "option '--threads' needs an integer, got 'two'"},
      {{"--height", "0.5"}, "--height: body template: height_m must be between 1.0 and 2.3 m"},
      {{"--height", "tall"}, "option '--height' needs a number, got 'tall'"},
      {{"--fill-gaps", "-1"}, "--fill-gaps must be in 0..100000"},
      {{"--filter-hz", "-3"}, "--filter-hz must be 0 (off) or a positive frequency"},
      {{"--filter-hz", "nan"}, "option '--filter-hz' needs a number, got 'nan'"},
      {{"--smooth", "-0.5"}, "--smooth must be 0 (off) to 1000 mm per degree"},
      {{"--smooth", "inf"}, "option '--smooth' needs a number, got 'inf'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::PrintToString(c.args));
    ExpectOneLineError(Solve(TakePath(), c.args, bvh), 2, {c.message}, bvh);
  }
  ExpectOneLineError(RunOpticap({"solve", TakePath().string(), "--skeleton", file.string(), "--height", "1.8",
                                 "--out", bvh.string()}),
                     2, {"--height applies to built-in skeletons only"}, bvh);
  ExpectOneLineError(RunOpticap({"solve", TakePath().string(), "--out", bvh.string()}), 2,
                     {"--skeleton NAME|FILE and --out TAKE.bvh are required"}, bvh);
}

// A cut-off the take's rate cannot carry fails once the take is read,
// naming it.
TEST_F(CliSolveTest, FilterAboveWhatTheTakesRateAllowsIsAnErrorNamingTheTake) {
  const fs::path bvh = *folder_ / "never.bvh";
  ExpectOneLineError(Solve(TakePath(), {"--filter-hz", "55"}, bvh), 1,
                     {TakePath().string(), "--filter-hz", "55", "too high for a take at 120"}, bvh);
}

// --fill-gaps fills a marker's gap from its segment's markers, --filter-hz
// low-passes every trajectory; both are counted on stdout and in the report.
TEST_F(CliSolveTest, GapsAreFilledAndTheTakeFilteredWhenAsked) {
  core::MarkerTrajectories take = *markers_;
  const int marker = take.FindMarker("LFWT");
  ASSERT_GE(marker, 0);
  for (int frame = 30; frame < 33; ++frame) take.At(frame, marker).state = core::SampleState::kMissing;
  const fs::path c3d = *folder_ / "gap.c3d";
  const fs::path bvh = *folder_ / "gap.bvh";
  const fs::path report_path = *folder_ / "gap.json";
  WriteTake(take, c3d);
  const CommandResult result =
      Solve(c3d, {"--fill-gaps", "10", "--filter-hz", "12", "--report", report_path.string()}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.out, "gaps filled:    1 of 1 (1 rigid, 0 spline; 3 samples)")) << result.out;
  EXPECT_TRUE(Holds(result.out, "filtered:       at 12 Hz, " + std::to_string(kFrames * take.MarkerCount()) +
                                    " samples in " + std::to_string(take.MarkerCount()) + " runs"))
      << result.out;

  const nlohmann::json report = ReadJson(report_path);
  EXPECT_EQ(report["gap_filling"]["samples_filled"], 3);
  EXPECT_EQ(report["gap_filling"]["max_gap_frames"], 10);
  EXPECT_EQ(report["filter"]["cutoff_hz"], 12.0);
  EXPECT_EQ(report["filter"]["runs_filtered"], take.MarkerCount());
  for (const nlohmann::json& entry : report["per_marker"]) EXPECT_EQ(entry["samples"], kFrames) << entry;
  // The filter takes a little of the motion's quickest parts (the feet).
  const TrackDifference difference = Difference(TruthTrack(), JointTrackOfBvh(bvh, {0.01, io::BvhUpAxis::kY}), {"Neck1"});
  EXPECT_LT(difference.max_m, 0.004) << "worst joint " << difference.worst_joint;
  std::printf("filled and filtered at 12 Hz, against the truth: max error %.2f mm (%s)\n", difference.max_m * 1000.0,
              difference.worst_joint.c_str());
}

// --smooth sweeps the solved motion; the summary and the report say so,
// and the motion stays on the truth.
TEST_F(CliSolveTest, TheMotionIsSmoothedWhenAsked) {
  const fs::path bvh = *folder_ / "smooth.bvh";
  const fs::path report_path = *folder_ / "smooth.json";
  const CommandResult result = Solve(TakePath(), {"--smooth", "0.6", "--report", report_path.string()}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.out, "smoothing:      0.60 mm per degree, 10 sweeps")) << result.out;
  EXPECT_EQ(ReadJson(report_path)["smoothing_sweeps"], 10);
  const TrackDifference difference = Difference(TruthTrack(), JointTrackOfBvh(bvh, {0.01, io::BvhUpAxis::kY}), {"Neck1"});
  EXPECT_LT(difference.max_m, 0.004) << "worst joint " << difference.worst_joint;
  std::printf("smoothed at 0.6 mm per degree, against the truth: max error %.2f mm (%s)\n",
              difference.max_m * 1000.0, difference.worst_joint.c_str());
}

// A taller built-in subject than the take's: still solved, with the larger
// residual of a skeleton that does not fit, and --height is taken.
TEST_F(CliSolveTest, HeightSizesTheBuiltInSkeleton) {
  const fs::path bvh = *folder_ / "tall.bvh";
  const fs::path report_path = *folder_ / "tall.json";
  const CommandResult result = Solve(TakePath(), {"--height", "1.9", "--report", report_path.string()}, bvh);
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_GT(ReadJson(report_path)["rms_mm"].get<double>(), 1.0);
}

// A static trial: one frame calibrates the subject (its joint centres stay
// where the scaled template has them, its markers move to fit).
TEST_F(CliSolveTest, CalibratesTheSubjectOnOneFrame) {
  const fs::path report_path = *folder_ / "static.json";
  const CommandResult result =
      Solve(TakePath(), {"--height", "1.9", "--calibrate-frames", "1:1", "--report", report_path.string()},
            *folder_ / "static.bvh");
  ASSERT_EQ(result.exit_status, 0) << result.err;
  EXPECT_TRUE(Holds(result.out, "subject:        calibrated on 1 frame,")) << result.out;
  // The summary reads in the order the work is done.
  std::size_t previous = 0;
  for (const char* line : {"take:", "skeleton:", "subject:", "frames:", "residual:", "written to:", "report:"}) {
    const std::size_t at = result.out.find(line);
    ASSERT_NE(at, std::string::npos) << line << " in " << result.out;
    EXPECT_GE(at, previous) << line << " in " << result.out;
    previous = at;
  }
  const nlohmann::json report = ReadJson(report_path);
  EXPECT_EQ(report["calibration"]["frames_used"].get<int>(), 1);
  EXPECT_EQ(report["calibration"]["frames"], nlohmann::json::array({1}));
  EXPECT_LT(report["calibration"]["rms_after_mm"].get<double>(), report["calibration"]["rms_before_mm"].get<double>());

  // With a range of motion besides: the static frame and frames of the range.
  const CommandResult both = Solve(
      TakePath(), {"--height", "1.9", "--calibrate-frames", "1:1,30:60", "--report", report_path.string()},
      *folder_ / "both.bvh");
  ASSERT_EQ(both.exit_status, 0) << both.err;
  const nlohmann::json frames = ReadJson(report_path)["calibration"]["frames"];
  ASSERT_GT(frames.size(), 1u);
  EXPECT_EQ(frames[0].get<int>(), 1);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].get<int>(), 30);
    EXPECT_LE(frames[i].get<int>(), 60);
  }

  // Cut short by --calibrate-iterations: said on stderr and in the report.
  const CommandResult cut_short =
      Solve(TakePath(),
            {"--height", "1.9", "--calibrate-frames", "1:1", "--calibrate-iterations", "1", "--report",
             report_path.string()},
            *folder_ / "short.bvh");
  ASSERT_EQ(cut_short.exit_status, 0) << cut_short.err;
  const std::string stopped = "the subject calibration stopped at its limit of 1 iteration before converging";
  EXPECT_TRUE(Holds(cut_short.err, stopped)) << cut_short.err;
  EXPECT_TRUE(Holds(cut_short.out, "mm, 1 iteration (")) << cut_short.out;
  const nlohmann::json short_report = ReadJson(report_path);
  EXPECT_FALSE(short_report["calibration"]["converged"].get<bool>());
  EXPECT_EQ(short_report["calibration"]["iterations"].get<int>(), 1);
  EXPECT_TRUE(Holds(short_report["warnings"].dump(), stopped)) << short_report["warnings"];
}

// A skeleton of the wrong height calibrated on the take: the subject file it
// saves solves the take as closely as the calibration did, and is refused
// for another template.
TEST_F(CliSolveTest, CalibratesTheSubjectAndSavesItForLaterTakes) {
  const fs::path subject_path = *folder_ / "subject.toml";
  const fs::path report_path = *folder_ / "calibrated.json";
  const CommandResult calibrated =
      Solve(TakePath(),
            {"--height", "1.9", "--calibrate-frames", "all", "--save-subject", subject_path.string(), "--report",
             report_path.string()},
            *folder_ / "calibrated.bvh");
  ASSERT_EQ(calibrated.exit_status, 0) << calibrated.err;
  EXPECT_TRUE(Holds(calibrated.out, "subject:        calibrated on")) << calibrated.out;
  const nlohmann::json report = ReadJson(report_path);
  ASSERT_TRUE(report.contains("calibration"));
  EXPECT_NEAR(report["calibration"]["scale"].get<double>(), 1.75 / 1.9, 0.01);
  EXPECT_LT(report["calibration"]["rms_after_mm"].get<double>(), 0.5);
  // The take is the template's own body: no bone is pulled to an end of its
  // plausible range, and nothing is said of one.
  ASSERT_FALSE(report["calibration"]["bones"].empty());
  for (const nlohmann::json& bone : report["calibration"]["bones"]) {
    EXPECT_FALSE(bone["at_range_end"].get<bool>()) << bone["joint"];
  }
  EXPECT_FALSE(Holds(calibrated.err, "plausible range")) << calibrated.err;
  EXPECT_TRUE(report["calibration"]["converged"].get<bool>());
  EXPECT_FALSE(Holds(calibrated.err, "before converging")) << calibrated.err;
  EXPECT_LT(report["rms_mm"].get<double>(), 0.5);
  ASSERT_TRUE(fs::exists(subject_path));

  const fs::path again_report = *folder_ / "again.json";
  const CommandResult again = Solve(TakePath(), {"--subject", subject_path.string(), "--report", again_report.string()},
                                    *folder_ / "again.bvh");
  ASSERT_EQ(again.exit_status, 0) << again.err;
  EXPECT_LT(ReadJson(again_report)["rms_mm"].get<double>(), 0.5);
  EXPECT_FALSE(ReadJson(again_report).contains("calibration"));

  const fs::path bvh = *folder_ / "never.bvh";
  ExpectOneLineError(RunOpticap({"solve", TakePath().string(), "--skeleton", "hdm05", "--subject",
                                 subject_path.string(), "--out", bvh.string()}),
                     1, {subject_path.string(), "is a subject of 'cmu41', not of --skeleton hdm05"}, bvh);
  ExpectOneLineError(Solve(TakePath(), {"--subject", subject_path.string(), "--calibrate-frames", "all"}, bvh), 2,
                     {"--subject and --calibrate-frames exclude each other"}, bvh);
  for (const char* bad : {"9:2", "1:1,", "1:1,9:2", ",1:5", "1:5;7:9", "3", "1:5,x"}) {
    ExpectOneLineError(Solve(TakePath(), {"--calibrate-frames", bad}, bvh), 2,
                       {"--calibrate-frames must be A:B (frame numbers from 1, A <= B; A:A for a static frame), "
                        "several of them joined by commas, or all, got '" +
                        std::string(bad) + "'"},
                       bvh);
  }
  ExpectOneLineError(Solve(TakePath(), {"--save-subject", subject_path.string()}, bvh), 2,
                     {"--save-subject needs --calibrate-frames"}, bvh);
  ExpectOneLineError(Solve(TakePath(), {"--calibrate-iterations", "50"}, bvh), 2,
                     {"--calibrate-iterations needs --calibrate-frames"}, bvh);
  for (const char* bad : {"0", "-3", "100001"}) {
    ExpectOneLineError(Solve(TakePath(), {"--calibrate-frames", "all", "--calibrate-iterations", bad}, bvh), 2,
                       {"--calibrate-iterations must be in 1..100000"}, bvh);
  }
  ExpectOneLineError(Solve(TakePath(), {"--calibrate-frames", "1:100000"}, bvh), 1,
                     {TakePath().string(), "--calibrate-frames asks for 1:100000"}, bvh);
  ExpectOneLineError(Solve(TakePath(), {"--calibrate-frames", "1:1,50:100000"}, bvh), 1,
                     {TakePath().string(), "--calibrate-frames asks for 50:100000"}, bvh);
}

// Blender's own BVH importer (Debian's 3.4) on the solver's file: the head
// of every pose bone, and the tail of every bone without children (its End
// Site), in every frame, against opticap's reading of the same file, within
// 1e-4 of the skeleton's height. Blender's importer opens the file with mode
// 'rU', which Python 3.11 refuses: the expression wraps open() to drop the U.
TEST_F(CliSolveTest, BlenderImportsTheSolvedBvhAsOpticapReadsIt) {
  if (std::system("command -v blender > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "blender is not on PATH: the comparison with Blender's BVH importer is skipped";
  }
  ASSERT_EQ(DefaultRun().exit_status, 0) << DefaultRun().err;
  const fs::path json_path = *folder_ / "blender.json";
  const fs::path log_path = *folder_ / "blender.log";
  const std::string expression =
      "import builtins, json, sys\n"
      "plain_open = builtins.open\n"
      "def open_without_u(file, mode=\"r\", *args, **kwargs):\n"
      "    return plain_open(file, mode.replace(\"U\", \"\") if isinstance(mode, str) else mode, *args, **kwargs)\n"
      "builtins.open = open_without_u\n"
      "import bpy\n"
      "bvh, out, frames = sys.argv[sys.argv.index(\"--\") + 1:]\n"
      "bpy.ops.import_anim.bvh(filepath=bvh, axis_forward=\"Y\", axis_up=\"Z\", global_scale=1.0,\n"
      "                        rotate_mode=\"NATIVE\", frame_start=1, use_fps_scale=False,\n"
      "                        update_scene_duration=True)\n"
      "armature = bpy.context.object\n"
      "positions = []\n"
      "for frame in range(int(frames)):\n"
      "    bpy.context.scene.frame_set(frame + 1)\n"
      "    joints = {}\n"
      "    for bone in armature.pose.bones:\n"
      "        joints[bone.name] = list(armature.matrix_world @ bone.head)\n"
      "        if not bone.children:\n"
      "            joints[bone.name + \"/EndSite\"] = list(armature.matrix_world @ bone.tail)\n"
      "    positions.append(joints)\n"
      "with open(out, \"w\") as stream:\n"
      "    json.dump(positions, stream)\n";
  const std::string command = "blender --background --factory-startup --python-exit-code 1 --python-expr '" +
                              expression + "' -- '" + DefaultBvhPath().string() + "' '" + json_path.string() +
                              "' " + std::to_string(kFrames) + " > '" + log_path.string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << Slurp(log_path);

  // Both in the file's own units (cm) and axes (Y up).
  const io::BvhFile file = io::ReadBvh(DefaultBvhPath());
  JointTrack opticap_track;
  for (int frame = 0; frame < file.frame_count; ++frame) {
    const std::vector<Eigen::Vector3d> positions = io::BvhJointPositions(file, frame);
    auto& joints = opticap_track.emplace_back();
    for (std::size_t joint = 0; joint < file.joints.size(); ++joint) joints[file.joints[joint].name] = positions[joint];
  }
  JointTrack blender_track;
  for (const nlohmann::json& frame : ReadJson(json_path)) {
    auto& joints = blender_track.emplace_back();
    for (const auto& [name, xyz] : frame.items()) joints[name] = Eigen::Vector3d(xyz[0].get<double>(), xyz[1].get<double>(), xyz[2].get<double>());
  }
  ASSERT_EQ(blender_track.size(), opticap_track.size());
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& [name, position] : opticap_track[0]) {
    low = std::min(low, position.y());
    high = std::max(high, position.y());
  }
  const double height = high - low;
  ASSERT_GT(height, 100.0);  // cm
  const TrackDifference difference = Difference(opticap_track, blender_track);
  EXPECT_EQ(difference.missing, 0);
  EXPECT_EQ(blender_track[0].size(), opticap_track[0].size());
  EXPECT_LE(difference.max_m, 1e-4 * height) << "worst joint " << difference.worst_joint;
  std::printf("Blender's importer: %d positions, height %.4g cm, max error %.3g cm (%.2e of height, %s)\n",
              difference.compared, height, difference.max_m, difference.max_m / height,
              difference.worst_joint.c_str());
}

}  // namespace
}  // namespace opticap::tests

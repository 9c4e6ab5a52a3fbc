// `opticap calibrate`: a small synthetic session (4 cameras, 800 x 640)
// calibrated from its images gives a rig close to the true one, with the
// quality fields and report a user reads; --intrinsics-only and
// --intrinsics; bad sessions give one line naming the camera or the file.

#include <cmath>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/rig.h"
#include "opticap/io/rig_file.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

// A session small enough for a quick test: 4 cameras of 800 x 640 px, a
// larger board so that its tags stay readable, 10 board views per camera
// and 4 shared, 300 wand frames, 20 L-frame frames.
constexpr const char* kSmallSession = R"([scene]
base = "calibration"
seed = 3
[rig]
camera_count = 4
image_size = [800, 640]
[calibration]
wand_frame_count = 300
lframe_frame_count = 20
[calibration.board]
kind = "aprilgrid"
family = "tag36h11"
rows = 5
cols = 6
tag_size_m = 0.12
tag_spacing = 0.25
first_tag_id = 0
[calibration.board_poses]
views_per_camera = 10
shared_views = 4
)";

class CliCalibrate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new fs::path(MakeTempFolder("opticap-calibrate"));
    std::ofstream(*folder_ / "scene.toml") << kSmallSession;
    const CommandResult synth =
        RunOpticap({"synth", "--scene", (*folder_ / "scene.toml").string(), "--out", Session().string()});
    ASSERT_EQ(synth.exit_status, 0) << synth.err;
    // The true rig is kept aside, and what stands in the session folder is
    // not a rig: calibrate must never read it.
    fs::rename(Session() / "rig.toml", *folder_ / "true_rig.toml");
    std::ofstream(Session() / "rig.toml") << "not a rig\n";
  }
  static void TearDownTestSuite() {
    fs::remove_all(*folder_);
    delete folder_;
  }
  static fs::path Session() { return *folder_ / "session"; }
  static fs::path* folder_;
};

fs::path* CliCalibrate::folder_ = nullptr;

TEST_F(CliCalibrate, CalibratesTheRigFromTheSessionAlone) {
  const fs::path rig_path = *folder_ / "rig.toml";
  const fs::path report_path = *folder_ / "report.json";
  const CommandResult result = RunOpticap({"calibrate", "--from", Session().string(), "--out", rig_path.string(),
                                           "--report", report_path.string(), "--threads", "2"});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  for (const char* name : {"cam00", "cam01", "cam02", "cam03", "wand:", "floor:"}) {
    EXPECT_NE(result.out.find(name), std::string::npos) << name << "\n" << result.out;
  }
  const core::Rig truth = io::ReadRigFile(*folder_ / "true_rig.toml");
  const core::Rig rig = io::ReadRigFile(rig_path);
  ASSERT_EQ(rig.cameras.size(), truth.cameras.size());
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const core::Camera& camera = rig.cameras[c];
    const core::Camera& true_camera = truth.cameras[c];
    SCOPED_TRACE(camera.name);
    EXPECT_EQ(camera.name, true_camera.name);
    // A small session of small images with 20 L-frame frames: far looser
    // than the goals of the default scene (tests/calibration_accuracy_test.cc,
    // where the L-frame's error is measured apart), but a wrong frame,
    // scale or floor is metres or degrees off.
    EXPECT_LT((camera.CentreInWorld() - true_camera.CentreInWorld()).norm(), 20e-3);
    EXPECT_LT(camera.cam_from_world.rotation.angularDistance(true_camera.cam_from_world.rotation), 0.2 * M_PI / 180);
    // The rig's own shape: the distances between camera centres.
    for (std::size_t other = 0; other < c; ++other) {
      const double distance = (camera.CentreInWorld() - rig.cameras[other].CentreInWorld()).norm();
      const double true_distance = (true_camera.CentreInWorld() - truth.cameras[other].CentreInWorld()).norm();
      EXPECT_NEAR(distance, true_distance, 2e-3) << "from " << rig.cameras[other].name;
    }
    EXPECT_NEAR(camera.intrinsics.fx_px, true_camera.intrinsics.fx_px, 0.005 * true_camera.intrinsics.fx_px);
    ASSERT_TRUE(camera.calibration.has_value());
    EXPECT_GT(camera.calibration->observations, 0);
    EXPECT_GT(camera.calibration->image_rms_px, 0.0);
    EXPECT_LT(camera.calibration->image_rms_px, 0.5);
    // Sigmas are relative to the first camera (the gauge): its are 0.
    if (c > 0) {
      EXPECT_GT(camera.calibration->position_sigma_mm.norm(), 0.0);
    }
  }
  // The same session on one thread: the same rig, byte for byte.
  const fs::path one_thread = *folder_ / "rig_one_thread.toml";
  const CommandResult again =
      RunOpticap({"calibrate", "--from", Session().string(), "--out", one_thread.string(), "--threads", "1"});
  ASSERT_EQ(again.exit_status, 0) << again.err;
  std::ifstream first(rig_path), second(one_thread);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(first), {}),
            std::string(std::istreambuf_iterator<char>(second), {}));

  const nlohmann::json report = nlohmann::json::parse(std::ifstream(report_path));
  EXPECT_EQ(report.at("format"), "opticap-calibration-report");
  ASSERT_EQ(report.at("cameras").size(), 4u);
  EXPECT_GT(report.at("cameras")[0].at("board_views").get<int>(), 5);
  EXPECT_TRUE(report.at("cameras")[0].at("intrinsics").contains("parameters"));
  // Per view: the image it came from and its RMS.
  const nlohmann::json& views = report.at("cameras")[0].at("views");
  ASSERT_EQ(views.size(), report.at("cameras")[0].at("board_views").get<std::size_t>());
  EXPECT_NE(views[0].at("source").get<std::string>().find("cam00"), std::string::npos) << views[0];
  EXPECT_GT(views[0].at("rms_px").get<double>(), 0.0);
  EXPECT_LT(std::abs(report.at("wand").at("length_error_mm").at("mean").get<double>()), 1.0);
  EXPECT_LT(report.at("floor").at("fit_rms_mm").get<double>(), 2.0);
}

TEST_F(CliCalibrate, IntrinsicsOnlyAndGivenIntrinsics) {
  const fs::path intrinsics_path = *folder_ / "intrinsics.toml";
  const CommandResult intrinsics = RunOpticap(
      {"calibrate", "--from", Session().string(), "--out", intrinsics_path.string(), "--intrinsics-only"});
  ASSERT_EQ(intrinsics.exit_status, 0) << intrinsics.err;
  EXPECT_NE(intrinsics.err.find("no extrinsics"), std::string::npos) << intrinsics.err;
  const core::Rig truth = io::ReadRigFile(*folder_ / "true_rig.toml");
  const core::Rig rig = io::ReadRigFile(intrinsics_path);
  ASSERT_EQ(rig.cameras.size(), 4u);
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_NEAR(rig.cameras[c].intrinsics.fx_px, truth.cameras[c].intrinsics.fx_px,
                0.005 * truth.cameras[c].intrinsics.fx_px);
    EXPECT_TRUE(rig.cameras[c].cam_from_world.rotation.isApprox(Eigen::Quaterniond::Identity()));
  }

  // A wand alone, with the intrinsics given: the board part taken away.
  const fs::path wand_only = *folder_ / "wand_only";
  fs::create_directories(wand_only);
  for (const char* part : {"wand", "lframe", "wand.toml", "lframe.toml"}) {
    fs::copy(Session() / part, wand_only / part, fs::copy_options::recursive);
  }
  const CommandResult without = RunOpticap({"calibrate", "--from", wand_only.string(), "--out",
                                            (*folder_ / "x.toml").string()});
  EXPECT_EQ(without.exit_status, 1);
  EXPECT_NE(without.err.find("--intrinsics"), std::string::npos) << without.err;
  const CommandResult with = RunOpticap({"calibrate", "--from", wand_only.string(), "--out",
                                         (*folder_ / "wand_rig.toml").string(), "--intrinsics",
                                         intrinsics_path.string()});
  ASSERT_EQ(with.exit_status, 0) << with.err;
  const core::Rig wand_rig = io::ReadRigFile(*folder_ / "wand_rig.toml");
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_LT((wand_rig.cameras[c].CentreInWorld() - truth.cameras[c].CentreInWorld()).norm(), 20e-3) << c;
  }
}

TEST_F(CliCalibrate, BadSessionsAreOneLineErrors) {
  const auto expect_error = [](const CommandResult& result, int status, const std::string& expected) {
    EXPECT_EQ(result.exit_status, status) << result.out << result.err;
    EXPECT_NE(result.err.find(expected), std::string::npos) << "expected '" << expected << "' in: " << result.err;
    EXPECT_LE(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  };
  expect_error(RunOpticap({"calibrate", "--out", "x.toml"}), 2, "--from");
  expect_error(RunOpticap({"calibrate", "--from", Session().string()}), 2, "--out");
  expect_error(RunOpticap({"calibrate", "--from", (*folder_ / "absent").string(), "--out", "x.toml"}), 1, "absent");
  expect_error(RunOpticap({"calibrate", "--from", Session().string(), "--out", "x.toml", "--intrinsics-only",
                           "--intrinsics", "y.toml"}),
               2, "exclude");

  // One camera with only three board views: the error names it and says
  // what it needs.
  const fs::path few = *folder_ / "few_views";
  fs::copy(Session(), few, fs::copy_options::recursive);
  int kept = 0;
  for (const fs::directory_entry& image : fs::directory_iterator(few / "board" / "images" / "cam02")) {
    if (++kept > 3) fs::remove(image.path());
  }
  const fs::path out = *folder_ / "few.toml";
  expect_error(RunOpticap({"calibrate", "--from", few.string(), "--out", out.string()}), 1, "cam02: ");
  EXPECT_FALSE(fs::exists(out));

  // A board file that does not describe the board in the images: its
  // tags' ids start where the printed board's end.
  const fs::path wrong_board = *folder_ / "wrong_board";
  fs::copy(Session(), wrong_board, fs::copy_options::recursive);
  std::ofstream(wrong_board / "board.toml")
      << "kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 5\ncols = 6\ntag_size_m = 0.12\n"
         "tag_spacing = 0.25\nfirst_tag_id = 100\n[metadata]\nformat = \"opticap-board\"\nversion = 1\n";
  expect_error(RunOpticap({"calibrate", "--from", wrong_board.string(), "--out", out.string()}), 1, "cam00: ");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace opticap::tests

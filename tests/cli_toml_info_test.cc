// `opticap info` on the TOML files that are not rig files: a body template,
// a calibration board and a scene are told apart by their tables and
// summarised; a broken body template gives exit status 1 and one line naming
// the file and the key.

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/body_template.h"
#include "opticap/core/calibration_board.h"
#include "opticap/io/body_template_file.h"
#include "opticap/io/board_file.h"
#include "run_command.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

class CliTomlInfoTest : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = MakeTempFolder("opticap-cli-toml-info"); }
  void TearDown() override { fs::remove_all(folder_); }

  nlohmann::json InfoJson(const fs::path& path) {
    const CommandResult result = RunOpticap({"info", "--json", path.string()});
    EXPECT_EQ(result.exit_status, 0) << result.err;
    return result.exit_status == 0 ? nlohmann::json::parse(result.out) : nlohmann::json();
  }

  fs::path folder_;
};

TEST_F(CliTomlInfoTest, BodyTemplateFilesAreSummarised) {
  const fs::path path = folder_ / "hdm05.toml";
  io::WriteBodyTemplateFile(core::BuiltInBodyTemplate("hdm05", {1.8}), path);
  const nlohmann::json info = InfoJson(path);
  EXPECT_EQ(info["format"], "body template");
  EXPECT_EQ(info["name"], "hdm05");
  EXPECT_EQ(info["height_m"].get<double>(), 1.8);
  EXPECT_EQ(info["joint_count"], 28);
  EXPECT_EQ(info["marker_count"], 41);
  EXPECT_EQ(info["capsule_count"], 22);
  ASSERT_EQ(info["markers"].size(), 41u);
  EXPECT_EQ(info["markers"][0]["name"], "LFHD");
  EXPECT_EQ(info["markers"][0]["joint"], "Head");
  EXPECT_EQ(info["joints"][0]["type"], "free");

  const CommandResult text = RunOpticap({"info", path.string()});
  ASSERT_EQ(text.exit_status, 0) << text.err;
  EXPECT_NE(text.out.find("format:           body template (TOML)\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("markers:          41\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  Head:           LFHD RFHD LBHD RBHD\n"), std::string::npos) << text.out;
}

TEST_F(CliTomlInfoTest, BoardAndSceneFilesAreToldApartFromRigs) {
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kChessboard;
  board.rows = 7;
  board.cols = 10;
  board.tag_size_m = 0.03;
  const fs::path board_path = folder_ / "board.toml";
  io::WriteBoardFile(board, board_path);
  const nlohmann::json board_info = InfoJson(board_path);
  EXPECT_EQ(board_info["format"], "calibration board");
  EXPECT_EQ(board_info["kind"], "chessboard");
  EXPECT_EQ(board_info["rows"], 7);
  EXPECT_EQ(board_info["corners"], 6 * 9);

  core::CalibrationBoard charuco;
  charuco.kind = core::BoardKind::kCharuco;
  charuco.rows = 5;
  charuco.cols = 7;
  charuco.tag_size_m = 0.04;
  charuco.marker_size_m = 0.03;
  charuco.aruco_dictionary = core::ArucoDictionary::k5x5_100;
  const fs::path charuco_path = folder_ / "charuco.toml";
  io::WriteBoardFile(charuco, charuco_path);
  const nlohmann::json charuco_info = InfoJson(charuco_path);
  EXPECT_EQ(charuco_info["kind"], "charuco");
  EXPECT_EQ(charuco_info["dictionary"], "DICT_5X5_100");
  EXPECT_EQ(charuco_info["marker_size_m"], 0.03);
  EXPECT_EQ(charuco_info["corners"], 4 * 6);
  EXPECT_FALSE(charuco_info.contains("family"));

  const fs::path scene_path = folder_ / "scene.toml";
  std::ofstream(scene_path) << "[scene]\nbase = \"jog\"\nname = \"my-jog\"\nseed = 5\n[rig]\ncamera_count = 12\n";
  const nlohmann::json scene_info = InfoJson(scene_path);
  EXPECT_EQ(scene_info["format"], "scene");
  EXPECT_EQ(scene_info["name"], "my-jog");
  EXPECT_EQ(scene_info["seed"], 5);
  EXPECT_EQ(scene_info["motion"], "jog");
  EXPECT_EQ(scene_info["cameras"], "12 (generated)");

  // Anything else (here: no table at all) is still read as a rig.
  const fs::path other = folder_ / "other.toml";
  std::ofstream(other) << "answer = 42\n";
  const CommandResult result = RunOpticap({"info", other.string()});
  EXPECT_EQ(result.exit_status, 1);
  EXPECT_NE(result.err.find("no camera tables"), std::string::npos) << result.err;
}

TEST_F(CliTomlInfoTest, ABrokenBodyTemplateIsOneLineNamingTheKey) {
  const fs::path path = folder_ / "broken.toml";
  std::ofstream(path) << "[template]\nname = \"t\"\nheight_m = 1.7\nmarker_radius_m = 0.007\n"
                         "[[joints]]\nname = \"Root\"\nparent = \"Pelvis\"\noffset_m = [0, 0, 1]\ntype = \"free\"\n";
  const CommandResult result = RunOpticap({"info", path.string()});
  EXPECT_EQ(result.exit_status, 1);
  EXPECT_TRUE(result.out.empty()) << result.out;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_EQ(result.err, "opticap info: " + path.string() +
                            ": joints[0] (Root) parent: 'Pelvis' is no joint of the template\n");
}

}  // namespace
}  // namespace opticap::tests

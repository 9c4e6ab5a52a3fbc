#include "opticap/core/calibration_board.h"

#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

TEST(CalibrationBoardTest, DefaultAprilGridIsValidAndKalibrLike) {
  const CalibrationBoard board;
  EXPECT_NO_THROW(board.Check());
  EXPECT_EQ(board.CornerCount(), 4 * 6 * 8);
  EXPECT_DOUBLE_EQ(board.ModuleSize_m(), 0.01);
  EXPECT_DOUBLE_EQ(board.Pitch_m(), 0.1);
  EXPECT_DOUBLE_EQ(board.Margin_m(), 0.02);
  EXPECT_NEAR(board.Extent_m().x(), 8 * 0.08 + 7 * 0.02 + 2 * 0.02, 1e-12);
  EXPECT_NEAR(board.Extent_m().y(), 6 * 0.08 + 5 * 0.02 + 2 * 0.02, 1e-12);
  EXPECT_NEAR(board.SheetMin_m().x(), -0.02, 1e-12);
  EXPECT_NEAR(board.SheetMax_m().y(), 0.6 - 0.02 + 0.02, 1e-12);
}

TEST(CalibrationBoardTest, AprilGridCornersFollowTagIdsAndLibapriltagOrder) {
  CalibrationBoard board;
  board.rows = 2;
  board.cols = 3;
  board.first_tag_id = 10;
  const std::vector<BoardCorner> corners = board.Corners();
  ASSERT_EQ(corners.size(), 24u);
  // Tag 10 is the lower-left tag, corners counter-clockwise from lower left.
  EXPECT_EQ(corners[0].tag_id, 10);
  EXPECT_EQ(corners[0].corner, 0);
  EXPECT_TRUE(corners[0].p_in_board.isApprox(Eigen::Vector3d(0.0, 0.0, 0.0)));
  EXPECT_TRUE(corners[1].p_in_board.isApprox(Eigen::Vector3d(0.08, 0.0, 0.0)));
  EXPECT_TRUE(corners[2].p_in_board.isApprox(Eigen::Vector3d(0.08, 0.08, 0.0)));
  EXPECT_TRUE(corners[3].p_in_board.isApprox(Eigen::Vector3d(0.0, 0.08, 0.0)));
  // Tag 11 is to its right (+x), tag 13 above it (+y).
  EXPECT_EQ(corners[4].tag_id, 11);
  EXPECT_NEAR(corners[4].p_in_board.x(), 0.1, 1e-12);
  EXPECT_NEAR(corners[4].p_in_board.y(), 0.0, 1e-12);
  EXPECT_EQ(corners[12].tag_id, 13);
  EXPECT_NEAR(corners[12].p_in_board.x(), 0.0, 1e-12);
  EXPECT_NEAR(corners[12].p_in_board.y(), 0.1, 1e-12);
  std::set<std::pair<int, int>> keys;
  for (const BoardCorner& corner : corners) {
    keys.insert({corner.tag_id, corner.corner});
    EXPECT_EQ(corner.p_in_board.z(), 0.0);
  }
  EXPECT_EQ(keys.size(), corners.size());
}

TEST(CalibrationBoardTest, ChessboardCornersAreInnerCornersRowByRow) {
  CalibrationBoard board;
  board.kind = BoardKind::kChessboard;
  board.rows = 4;
  board.cols = 5;
  board.tag_size_m = 0.05;
  EXPECT_NO_THROW(board.Check());
  const std::vector<BoardCorner> corners = board.Corners();
  ASSERT_EQ(corners.size(), 12u);
  EXPECT_EQ(corners[0].tag_id, -1);
  EXPECT_TRUE(corners[0].p_in_board.isApprox(Eigen::Vector3d(0.05, 0.05, 0.0)));
  EXPECT_EQ(corners[5].corner, 5);
  EXPECT_TRUE(corners[5].p_in_board.isApprox(Eigen::Vector3d(0.10, 0.10, 0.0)));
  EXPECT_TRUE(corners[11].p_in_board.isApprox(Eigen::Vector3d(0.20, 0.15, 0.0)));
  EXPECT_DOUBLE_EQ(board.Margin_m(), 0.05);
  EXPECT_NEAR(board.Extent_m().x(), 0.35, 1e-12);
  EXPECT_NEAR(board.Extent_m().y(), 0.30, 1e-12);
}

TEST(CalibrationBoardTest, CheckNamesTheBadField) {
  auto message = [](const CalibrationBoard& board) {
    try {
      board.Check();
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CalibrationBoard board;
  board.rows = 0;
  EXPECT_NE(message(board).find("rows"), std::string::npos);
  board = {};
  board.tag_size_m = -1.0;
  EXPECT_NE(message(board).find("tag_size_m"), std::string::npos);
  board = {};
  board.tag_family = "tag99h1";
  EXPECT_NE(message(board).find("tag99h1"), std::string::npos);
  board = {};
  board.tag_spacing = 0.0;
  EXPECT_NE(message(board).find("tag_spacing"), std::string::npos);
  board = {};
  board.first_tag_id = 587 - 47;  // 48 tags need ids up to 587
  EXPECT_NE(message(board).find("first_tag_id"), std::string::npos);
  board.first_tag_id = 587 - 48;
  EXPECT_NO_THROW(board.Check());
  board = {};
  board.tag_family = "tagStandard41h12";
  board.tag_spacing = 0.5;  // its outer data ring needs 4 / 5
  EXPECT_NE(message(board).find("tag_spacing"), std::string::npos);
  board.tag_spacing = 0.8;
  EXPECT_NO_THROW(board.Check());
  board = {};
  board.kind = BoardKind::kChessboard;
  board.cols = 1;
  EXPECT_NE(message(board).find("cols"), std::string::npos);
}

TEST(CalibrationBoardTest, KindNamesRoundTrip) {
  for (BoardKind kind : {BoardKind::kAprilGrid, BoardKind::kChessboard}) {
    EXPECT_EQ(ParseBoardKind(BoardKindName(kind)), kind);
  }
  EXPECT_FALSE(ParseBoardKind("AprilGrid").has_value());
  EXPECT_EQ(FindAprilTagFamily("tag36h11")->code_count, 587);
  EXPECT_EQ(FindAprilTagFamily("nope"), nullptr);
}

}  // namespace
}  // namespace opticap::core

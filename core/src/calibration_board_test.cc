#include "opticap/core/calibration_board.h"

#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

bool SameCorners(const std::vector<BoardCorner>& a, const std::vector<BoardCorner>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].tag_id != b[i].tag_id || a[i].corner != b[i].corner || a[i].p_in_board != b[i].p_in_board) return false;
  }
  return true;
}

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

// Expected values written out from OpenCV 4.6's CharucoBoard::create(3, 4,
// 1, 0.5, DICT_4X4_50): chessboardCorners (1,1) (2,1) (1,2) ... and marker
// 0 in the square x = 1, y = 0 of its y-down frame, markers 1, 2 in the
// next row at x = 0, 2, and so on.
TEST(CalibrationBoardTest, CharucoCornersAndMarkersFollowOpenCv) {
  CalibrationBoard board;
  board.kind = BoardKind::kCharuco;
  board.rows = 4;
  board.cols = 3;
  board.tag_size_m = 1.0;
  board.marker_size_m = 0.5;
  board.first_tag_id = 0;
  EXPECT_NO_THROW(board.Check());
  const std::vector<BoardCorner> corners = board.Corners();
  ASSERT_EQ(corners.size(), 6u);
  ASSERT_EQ(board.CornerCount(), 6);
  // OpenCV (x, y_down) -> (x, rows - y_down).
  const double expected[6][2] = {{1, 3}, {2, 3}, {1, 2}, {2, 2}, {1, 1}, {2, 1}};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(corners[static_cast<std::size_t>(k)].corner, k);
    EXPECT_EQ(corners[static_cast<std::size_t>(k)].tag_id, -1);
    EXPECT_TRUE(corners[static_cast<std::size_t>(k)].p_in_board.isApprox(
        Eigen::Vector3d(expected[k][0], expected[k][1], 0.0)))
        << k;
  }
  EXPECT_EQ(board.CharucoMarkerCount(), 6);
  // Rows from the bottom: row 3 is OpenCV's y = 0.
  const int ids[4][3] = {{4, -1, 5}, {-1, 3, -1}, {1, -1, 2}, {-1, 0, -1}};
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 3; ++col) EXPECT_EQ(board.CharucoMarkerId(col, row), ids[row][col]) << col << "," << row;
  }
  EXPECT_EQ(board.CharucoMarkerId(3, 0), -1);
  board.first_tag_id = 7;
  EXPECT_EQ(board.CharucoMarkerId(1, 3), 7);
  EXPECT_EQ(board.CharucoMarkerId(2, 0), 12);

  // The legacy layout of an even number of rows: the upper-left square
  // holds marker 0.
  board.first_tag_id = 0;
  board.legacy_layout = true;
  const int legacy_ids[4][3] = {{-1, 5, -1}, {3, -1, 4}, {-1, 2, -1}, {0, -1, 1}};
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 3; ++col) {
      EXPECT_EQ(board.CharucoMarkerId(col, row), legacy_ids[row][col]) << col << "," << row;
    }
  }
  EXPECT_TRUE(SameCorners(board.Corners(), corners));  // the corners do not move
  // Odd rows: both layouts are the same board.
  board.rows = 5;
  CalibrationBoard current = board;
  current.legacy_layout = false;
  EXPECT_EQ(board.CharucoMarkerCount(), 7);
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 3; ++col) EXPECT_EQ(board.CharucoMarkerId(col, row), current.CharucoMarkerId(col, row));
  }
  EXPECT_EQ(current.CharucoMarkerId(0, 4), -1);  // upper left black
  EXPECT_EQ(current.CharucoMarkerId(0, 0), -1);  // lower left black too
  EXPECT_EQ(current.CharucoMarkerId(1, 0), 6);

  // Sizes: one square of margin, a module of marker bits plus border.
  board.rows = 4;
  board.tag_size_m = 0.04;
  board.marker_size_m = 0.03;
  board.aruco_dictionary = ArucoDictionary::k5x5_100;
  EXPECT_DOUBLE_EQ(board.Pitch_m(), 0.04);
  EXPECT_DOUBLE_EQ(board.Margin_m(), 0.04);
  EXPECT_DOUBLE_EQ(board.ModuleSize_m(), 0.03 / 7);
  EXPECT_NEAR(board.Extent_m().x(), 5 * 0.04, 1e-12);
  EXPECT_NEAR(board.Extent_m().y(), 6 * 0.04, 1e-12);
}

TEST(CalibrationBoardTest, KalibrCornerSquaresKeepTheCorners) {
  CalibrationBoard plain;
  CalibrationBoard kalibr = plain;
  kalibr.corner_squares = true;
  EXPECT_NO_THROW(kalibr.Check());
  EXPECT_TRUE(SameCorners(kalibr.Corners(), plain.Corners()));
  EXPECT_DOUBLE_EQ(kalibr.ModuleSize_m(), 0.008);  // 10 modules across the tag
  EXPECT_DOUBLE_EQ(kalibr.Margin_m(), 0.04);       // the outer squares and one gap of paper
  EXPECT_NEAR(kalibr.Extent_m().x(), 8 * 0.08 + 7 * 0.02 + 2 * 0.04, 1e-12);
  kalibr.tag_family = "tagStandard41h12";
  kalibr.tag_spacing = 1.0;
  EXPECT_THROW(kalibr.Check(), Error);
}

TEST(CalibrationBoardTest, ArucoDictionariesParse) {
  EXPECT_EQ(ArucoDictionaries().size(), 21u);
  for (std::size_t i = 0; i < ArucoDictionaries().size(); ++i) {
    const ArucoDictionaryLayout& layout = ArucoDictionaries()[i];
    EXPECT_EQ(static_cast<std::size_t>(layout.dictionary), i);
    EXPECT_EQ(ParseArucoDictionary(layout.name), layout.dictionary);
    EXPECT_EQ(ArucoDictionaryName(layout.dictionary), layout.name);
  }
  EXPECT_EQ(ParseArucoDictionary("DICT_6X6_250"), ArucoDictionary::k6x6_250);
  EXPECT_EQ(ArucoDictionaryInfo(ArucoDictionary::kAprilTag36h11).code_count, 587);
  EXPECT_FALSE(ParseArucoDictionary("dict_6x6_250").has_value());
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
  board = {};
  board.kind = BoardKind::kCharuco;
  EXPECT_NO_THROW(board.Check());
  board.marker_size_m = board.tag_size_m;
  EXPECT_NE(message(board).find("marker_size_m"), std::string::npos);
  board.marker_size_m = 0.05;
  board.rows = 1;
  EXPECT_NE(message(board).find("rows"), std::string::npos);
  board.rows = 10;
  board.cols = 11;  // 55 markers; DICT_4X4_50 has 50
  EXPECT_NE(message(board).find("first_tag_id"), std::string::npos);
  board.aruco_dictionary = ArucoDictionary::k4x4_100;
  board.first_tag_id = 45;
  EXPECT_NO_THROW(board.Check());
  board.first_tag_id = 46;
  EXPECT_NE(message(board).find("first_tag_id"), std::string::npos);
}

TEST(CalibrationBoardTest, KindNamesRoundTrip) {
  for (BoardKind kind : {BoardKind::kAprilGrid, BoardKind::kChessboard, BoardKind::kCharuco}) {
    EXPECT_EQ(ParseBoardKind(BoardKindName(kind)), kind);
  }
  EXPECT_FALSE(ParseBoardKind("AprilGrid").has_value());
  EXPECT_EQ(FindAprilTagFamily("tag36h11")->code_count, 587);
  EXPECT_EQ(FindAprilTagFamily("nope"), nullptr);
}

}  // namespace
}  // namespace opticap::core

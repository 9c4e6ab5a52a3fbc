#include "opticap/io/board_file.h"

#include <string>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

using testing::FileText;
using testing::FreshTestFolder;
using testing::WriteFileText;

constexpr const char* kMetadata = "\n[metadata]\nformat = \"opticap-board\"\nversion = 1\n";

std::string AprilGridText(const std::string& extra = "") {
  return "kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\n"
         "tag_spacing = 0.25\nfirst_tag_id = 0\n" +
         extra + kMetadata;
}

// The FileError ReadBoardFile throws for `text`, or "" when it reads.
std::string ReadError(const std::filesystem::path& folder, const std::string& text) {
  const std::filesystem::path path = folder / "board.toml";
  WriteFileText(path, text);
  try {
    ReadBoardFile(path);
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), path);
    EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
    return error.problem();
  }
  return "";
}

TEST(BoardFileTest, AprilGridRoundTripsExactly) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "AprilGridRoundTripsExactly");
  core::CalibrationBoard board;
  board.tag_family = "tag25h9";
  board.rows = 4;
  board.cols = 5;
  board.tag_size_m = 0.0835;
  board.tag_spacing = 0.3;
  board.first_tag_id = 7;
  const std::filesystem::path path = folder / "board.toml";
  WriteBoardFile(board, path);
  EXPECT_EQ(ReadBoardFile(path), board);
  const std::string text = FileText(path);
  EXPECT_NE(text.find("kind = \"aprilgrid\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("family = \"tag25h9\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("tag_size_m = 0.0835\n"), std::string::npos) << text;
  EXPECT_NE(text.find("format = \"opticap-board\"\n"), std::string::npos) << text;

  // Values that need all 17 digits survive too.
  board.tag_size_m = 0.1 + 0.2;
  board.tag_spacing = 1.0 / 3.0;
  WriteBoardFile(board, path);
  EXPECT_EQ(ReadBoardFile(path), board);
}

TEST(BoardFileTest, ChessboardRoundTripsWithoutAprilGridKeys) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "ChessboardRoundTrips");
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kChessboard;
  board.rows = 7;
  board.cols = 10;
  board.tag_size_m = 0.03;
  const std::filesystem::path path = folder / "board.toml";
  WriteBoardFile(board, path);
  const std::string text = FileText(path);
  EXPECT_EQ(text.find("family"), std::string::npos) << text;
  EXPECT_EQ(text.find("tag_spacing"), std::string::npos) << text;
  const core::CalibrationBoard read = ReadBoardFile(path);
  EXPECT_EQ(read.kind, core::BoardKind::kChessboard);
  EXPECT_EQ(read.rows, 7);
  EXPECT_EQ(read.cols, 10);
  EXPECT_EQ(read.tag_size_m, 0.03);
}

TEST(BoardFileTest, CharucoRoundTripsWithItsKeys) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "CharucoRoundTrips");
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kCharuco;
  board.rows = 6;
  board.cols = 9;
  board.tag_size_m = 0.04;
  board.marker_size_m = 0.031;
  board.aruco_dictionary = core::ArucoDictionary::kAprilTag36h11;
  board.first_tag_id = 100;
  const std::filesystem::path path = folder / "board.toml";
  WriteBoardFile(board, path);
  std::string text = FileText(path);
  EXPECT_NE(text.find("kind = \"charuco\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("dictionary = \"DICT_APRILTAG_36h11\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("marker_size_m = 0.031\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("family"), std::string::npos) << text;
  EXPECT_EQ(text.find("tag_spacing"), std::string::npos) << text;
  EXPECT_EQ(text.find("legacy_layout"), std::string::npos) << text;
  EXPECT_EQ(ReadBoardFile(path), board);
  board.legacy_layout = true;
  WriteBoardFile(board, path);
  text = FileText(path);
  EXPECT_NE(text.find("legacy_layout = true\n"), std::string::npos) << text;
  EXPECT_EQ(ReadBoardFile(path), board);
}

TEST(BoardFileTest, KalibrAprilGridRoundTrips) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "KalibrAprilGridRoundTrips");
  core::CalibrationBoard board;
  board.corner_squares = true;
  board.tag_spacing = 0.3;
  const std::filesystem::path path = folder / "board.toml";
  WriteBoardFile(board, path);
  EXPECT_NE(FileText(path).find("corner_squares = true\n"), std::string::npos) << FileText(path);
  EXPECT_EQ(ReadBoardFile(path), board);
  EXPECT_EQ(ReadError(folder, AprilGridText("corner_squares = false\n")), "");
  EXPECT_FALSE(ReadBoardFile(folder / "board.toml").corner_squares);
}

TEST(BoardFileTest, ReadsHandWrittenFiles) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "ReadsHandWrittenFiles");
  EXPECT_EQ(ReadError(folder, AprilGridText()), "");
  // first_tag_id may be left out; an integer size is a number too.
  EXPECT_EQ(ReadError(folder, "kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 2\ncols = 2\ntag_size_m = 1\n"
                              "tag_spacing = 0.25\n" + std::string(kMetadata)),
            "");
  const core::CalibrationBoard board = ReadBoardFile(folder / "board.toml");
  EXPECT_EQ(board.first_tag_id, 0);
  EXPECT_EQ(board.tag_size_m, 1.0);
}

TEST(BoardFileTest, EveryBadInputNamesTheKey) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "EveryBadInputNamesTheKey");
  struct Case {
    std::string text;
    std::string expected;  // in the problem
  };
  const std::string chess = "kind = \"chessboard\"\nrows = 6\ncols = 8\ntag_size_m = 0.04\n";
  const std::string charuco =
      "kind = \"charuco\"\nrows = 5\ncols = 7\ntag_size_m = 0.04\ndictionary = \"DICT_5X5_100\"\n"
      "marker_size_m = 0.03\n";
  const Case cases[] = {
      {"kind = \n", "TOML syntax error at line 1"},
      {AprilGridText("colour = \"red\"\n"), "colour: unknown key"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n",
       "metadata: missing"},
      {AprilGridText() + "author = \"me\"\n", "metadata.author: unknown key"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n"
       "\n[metadata]\nformat = \"opticap-rig\"\nversion = 1\n",
       "metadata.format"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n"
       "\n[metadata]\nformat = \"opticap-board\"\nversion = 2\n",
       "metadata.version: 2 is not supported"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n"
       "metadata = 3\n",
       "metadata: expected a table"},
      {"kind = \"circles\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\n" + std::string(kMetadata), "kind: 'circles'"},
      {"rows = 6\ncols = 8\ntag_size_m = 0.08\n" + std::string(kMetadata), "kind: missing"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = \"6\"\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "rows: expected an integer, found a string"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 0\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "rows: 0 is outside"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8.5\ntag_size_m = 0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "cols: expected an integer, found a float"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = -0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "tag_size_m: must be positive"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = nan\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "tag_size_m: is not finite"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\n" + std::string(kMetadata),
       "tag_spacing: missing"},
      {"kind = \"aprilgrid\"\nfamily = \"tag99h9\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "family: 'tag99h9' is not a libapriltag family"},
      {"kind = \"aprilgrid\"\nfamily = \"tag16h5\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n" +
           std::string(kMetadata),
       "first_tag_id: tags 0..47 exceed the 30 codes of tag16h5"},
      {"kind = \"aprilgrid\"\nfamily = \"tag36h11\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\ntag_spacing = 0.25\n"
       "first_tag_id = -1\n" +
           std::string(kMetadata),
       "first_tag_id: -1 is outside"},
      {"kind = \"aprilgrid\"\nfamily = \"tagStandard41h12\"\nrows = 6\ncols = 8\ntag_size_m = 0.08\n"
       "tag_spacing = 0.25\n" +
           std::string(kMetadata),
       "tag_spacing: 0.25 is below 0.8"},
      {chess + "family = \"tag36h11\"\n" + std::string(kMetadata), "family: does not apply to a chessboard"},
      {"kind = \"chessboard\"\nrows = 1\ncols = 8\ntag_size_m = 0.04\n" + std::string(kMetadata), "rows: 1 is outside"},
      {chess + "marker_size_m = 0.03\n" + std::string(kMetadata), "marker_size_m: does not apply to a chessboard"},
      {chess + "corner_squares = true\n" + std::string(kMetadata), "corner_squares: does not apply"},
      {AprilGridText("dictionary = \"DICT_4X4_50\"\n"), "dictionary: does not apply to an AprilGrid"},
      {AprilGridText("corner_squares = 1\n"), "corner_squares: expected true or false"},
      {charuco + "family = \"tag36h11\"\n" + std::string(kMetadata), "family: does not apply to a ChArUco board"},
      {charuco + "tag_spacing = 0.2\n" + std::string(kMetadata), "tag_spacing: does not apply to a ChArUco board"},
      {"kind = \"charuco\"\nrows = 5\ncols = 7\ntag_size_m = 0.04\nmarker_size_m = 0.03\n" +
           std::string(kMetadata),
       "dictionary: missing"},
      {"kind = \"charuco\"\nrows = 5\ncols = 7\ntag_size_m = 0.04\ndictionary = \"DICT_5X5_100\"\n" +
           std::string(kMetadata),
       "marker_size_m: missing"},
      {"kind = \"charuco\"\nrows = 5\ncols = 7\ntag_size_m = 0.04\ndictionary = \"DICT_5x5_100\"\n"
       "marker_size_m = 0.03\n" +
           std::string(kMetadata),
       "dictionary: 'DICT_5x5_100' is not one of OpenCV's DICT_ names"},
      {"kind = \"charuco\"\nrows = 5\ncols = 7\ntag_size_m = 0.04\ndictionary = \"DICT_5X5_100\"\n"
       "marker_size_m = 0.04\n" +
           std::string(kMetadata),
       "marker_size_m: 0.04 is not a positive size below tag_size_m"},
      {"kind = \"charuco\"\nrows = 10\ncols = 11\ntag_size_m = 0.04\ndictionary = \"DICT_4X4_50\"\n"
       "marker_size_m = 0.03\n" +
           std::string(kMetadata),
       "first_tag_id: markers 0..54 exceed the 50 codes of DICT_4X4_50"},
      {charuco + "legacy_layout = \"yes\"\n" + std::string(kMetadata), "legacy_layout: expected true or false"},
  };
  for (const Case& c : cases) {
    const std::string problem = ReadError(folder, c.text);
    EXPECT_NE(problem.find(c.expected), std::string::npos) << "problem: '" << problem << "'\nfor:\n" << c.text;
  }
  EXPECT_EQ(ReadError(folder, chess + std::string(kMetadata)), "");
  EXPECT_EQ(ReadError(folder, charuco + std::string(kMetadata)), "");
  const core::CalibrationBoard board = ReadBoardFile(folder / "board.toml");
  EXPECT_EQ(board.kind, core::BoardKind::kCharuco);
  EXPECT_EQ(board.aruco_dictionary, core::ArucoDictionary::k5x5_100);
  EXPECT_EQ(board.marker_size_m, 0.03);
  EXPECT_EQ(board.first_tag_id, 0);
  EXPECT_FALSE(board.legacy_layout);
}

TEST(BoardFileTest, MissingFileAndBadBoardAreFileErrors) {
  const std::filesystem::path folder = FreshTestFolder("BoardFileTest", "MissingFile");
  try {
    ReadBoardFile(folder / "absent.toml");
    FAIL() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.problem(), "no such file");
  }
  core::CalibrationBoard board;
  board.rows = -3;
  EXPECT_THROW(WriteBoardFile(board, folder / "bad.toml"), core::FileError);
  EXPECT_FALSE(std::filesystem::exists(folder / "bad.toml"));
}

}  // namespace
}  // namespace opticap::io

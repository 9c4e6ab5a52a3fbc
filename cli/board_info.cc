// `opticap info` for a calibration board file (.toml with a top-level `kind`).

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/core/calibration_board.h"
#include "opticap/io/board_file.h"

namespace opticap::cli {

void PrintBoardInfo(const std::filesystem::path& path, bool json) {
  const core::CalibrationBoard board = io::ReadBoardFile(path);
  const bool april_grid = board.kind == core::BoardKind::kAprilGrid;
  const bool charuco = board.kind == core::BoardKind::kCharuco;

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "calibration board";
    out["kind"] = core::BoardKindName(board.kind);
    out["rows"] = board.rows;
    out["cols"] = board.cols;
    out["tag_size_m"] = board.tag_size_m;
    if (april_grid) {
      out["family"] = board.tag_family;
      out["tag_spacing"] = board.tag_spacing;
      out["first_tag_id"] = board.first_tag_id;
      out["corner_squares"] = board.corner_squares;
    }
    if (charuco) {
      out["dictionary"] = core::ArucoDictionaryName(board.aruco_dictionary);
      out["marker_size_m"] = board.marker_size_m;
      out["first_tag_id"] = board.first_tag_id;
      out["legacy_layout"] = board.legacy_layout;
    }
    out["corners"] = board.CornerCount();
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           calibration board (TOML; opticap calibrate reads it)\n");
  std::printf("kind:             %s\n", std::string(core::BoardKindName(board.kind)).c_str());
  std::printf("%s         %d x %d\n", april_grid ? "tags:    " : "squares: ", board.rows, board.cols);
  std::printf("%s    %.4g m\n", april_grid ? "tag size:     " : "square size:  ", board.tag_size_m);
  if (april_grid) {
    std::printf("family:           %s\n", board.tag_family.c_str());
    std::printf("tag spacing:      %.4g of the tag size\n", board.tag_spacing);
    std::printf("tag ids:          %d to %d\n", board.first_tag_id, board.first_tag_id + board.rows * board.cols - 1);
    if (board.corner_squares) std::printf("print:            Kalibr's, black squares at the tags' corners\n");
  }
  if (charuco) {
    std::printf("dictionary:       %s\n", std::string(core::ArucoDictionaryName(board.aruco_dictionary)).c_str());
    std::printf("marker size:      %.4g m\n", board.marker_size_m);
    std::printf("first marker id:  %d\n", board.first_tag_id);
    if (board.legacy_layout) std::printf("layout:           OpenCV 4.5 and older (legacy)\n");
  }
  std::printf("corners:          %d\n", board.CornerCount());
}

}  // namespace opticap::cli

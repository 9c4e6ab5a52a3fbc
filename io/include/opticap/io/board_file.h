#pragma once
// The calibration board file (board.toml): one core::CalibrationBoard as
// TOML, described in docs/formats.md ("Calibration board file").
//
//   kind = "aprilgrid"          # or "chessboard" or "charuco"
//   family = "tag36h11"         # AprilGrid only
//   rows = 6                    # tags (AprilGrid) or squares
//   cols = 8
//   tag_size_m = 0.08           # a tag's or a square's edge
//   tag_spacing = 0.25          # AprilGrid only
//   first_tag_id = 0            # AprilGrid, ChArUco; optional, 0 when absent
//   corner_squares = false      # AprilGrid only, optional: Kalibr's print
//   dictionary = "DICT_4X4_50"  # ChArUco only: OpenCV's dictionary name
//   marker_size_m = 0.06        # ChArUco only
//   legacy_layout = false       # ChArUco only, optional: OpenCV <= 4.5's layout
//
//   [metadata]
//   format = "opticap-board"
//   version = 1
//
// Unknown keys, and the keys of another kind of board, are rejected: a
// misspelt key would otherwise silently leave a default in place.

#include <filesystem>

#include "opticap/core/calibration_board.h"

namespace opticap::io {

// Throws core::FileError "<path>: <problem>" when the file cannot be read,
// is not TOML, lacks or misspells a key, holds a value of the wrong type, or
// describes a board that fails CalibrationBoard::Check. The problem names
// the key ("rows: ...", "metadata.version: ...").
core::CalibrationBoard ReadBoardFile(const std::filesystem::path& path);

// Writes through WriteFileAtomically; numbers are written so that they read
// back to the same doubles. Throws core::FileError naming `path` when the
// board fails Check or the file cannot be written.
void WriteBoardFile(const core::CalibrationBoard& board, const std::filesystem::path& path);

}  // namespace opticap::io

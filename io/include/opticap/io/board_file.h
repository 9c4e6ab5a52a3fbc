#pragma once
// The calibration board file (board.toml): one core::CalibrationBoard as
// TOML, described in docs/formats.md ("Calibration board file").
//
//   kind = "aprilgrid"          # or "chessboard"
//   family = "tag36h11"         # AprilGrid only
//   rows = 6                    # tags (AprilGrid) or squares (chessboard)
//   cols = 8
//   tag_size_m = 0.08
//   tag_spacing = 0.25          # AprilGrid only
//   first_tag_id = 0            # AprilGrid only; optional, 0 when absent
//
//   [metadata]
//   format = "opticap-board"
//   version = 1
//
// Unknown keys, and AprilGrid keys in a chessboard file, are rejected: a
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

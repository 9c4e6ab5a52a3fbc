#pragma once
// The calibration session folder that `opticap calibrate --from DIR` reads
// and `opticap synth --scene calibration` writes (docs/formats.md,
// "Calibration session"):
//
//   DIR/board.toml                 the board (io/board_file.h)
//   DIR/board/images/<camera>/*    board images (png, jpg, jpeg, pgm), or
//   DIR/board/frames.ocfr          one frame recording
//   DIR/wand/, DIR/lframe/         images/<camera>/*, frames.ocfr or obs.ocob
//   DIR/wand.toml, DIR/lframe.toml the wand's and the L-frame's markers
//
// Any part may be absent. A rig.toml in DIR is never read: a rig is what a
// calibration makes.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace opticap::calib {

// The frame an image's file name stands for: its last run of digits
// ("left07.jpg" -> 7, "cam02_05_int.jpg" -> 5, "000012.png" -> 12), the
// extension left out. std::nullopt when the stem holds no digit or the run
// does not fit an int64.
std::optional<std::int64_t> FrameNumberFromFileName(std::string_view file_name);

// Whether a file name has an image extension the session reader takes (png,
// jpg, jpeg, pgm; any case).
bool IsSessionImage(const std::filesystem::path& path);

// One camera's images in a session part, ordered by frame.
struct CameraImages {
  std::string camera;  // the folder's name
  struct Frame {
    std::int64_t frame = 0;
    std::filesystem::path path;
  };
  std::vector<Frame> frames;
};

// The cameras under `images_dir` (one folder each, in name order, digit runs
// compared as numbers) and their images. Throws core::FileError naming the
// file when two images of one camera stand for the same frame or an image's
// name holds no frame number; a camera folder with no image is an error
// naming the folder.
std::vector<CameraImages> ListCameraImages(const std::filesystem::path& images_dir);

}  // namespace opticap::calib

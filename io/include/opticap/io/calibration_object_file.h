#pragma once
// The wand file (wand.toml) and the L-frame file (lframe.toml) of a
// calibration session: the markers of the objects a rig calibration uses
// (core/calibration_objects.h), as the user types them in. docs/formats.md
// ("Wand and L-frame files") has the layout:
//
//   # wand.toml
//   collinearity_tolerance_px = 2.0   # optional
//   ratio_tolerance = 0.15            # optional
//   [[markers]]
//   name = "wand1"
//   position_m = 0.0                  # along the wand from its first marker
//   [[markers]] ...
//   [metadata]
//   format = "opticap-wand"
//   version = 1
//
//   # lframe.toml
//   [[markers]]
//   name = "lframe_origin"
//   position_m = [0.0, 0.0, 0.007]    # x along the long arm, y the short one, z up
//   [[markers]] ...
//   [metadata]
//   format = "opticap-lframe"
//   version = 1
//
// Unknown keys are rejected: a misspelt key would otherwise leave a default
// in place unnoticed.

#include <filesystem>

#include "opticap/core/calibration_objects.h"

namespace opticap::io {

// Throw core::FileError "<path>: <problem>" when the file cannot be read, is
// not TOML, lacks or misspells a key, holds a value of the wrong type, or
// describes an object that fails its Check. The problem names the key
// ("markers[2].position_m: ...").
core::CalibrationWand ReadWandFile(const std::filesystem::path& path);
core::CalibrationLFrame ReadLFrameFile(const std::filesystem::path& path);

// Write through a temporary file renamed into place; numbers read back to
// the same doubles. Throw core::FileError naming `path` when the object
// fails its Check or the file cannot be written.
void WriteWandFile(const core::CalibrationWand& wand, const std::filesystem::path& path);
void WriteLFrameFile(const core::CalibrationLFrame& lframe, const std::filesystem::path& path);

}  // namespace opticap::io

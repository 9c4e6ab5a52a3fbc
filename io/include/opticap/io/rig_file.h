#pragma once
// The rig calibration file: TOML, one table per camera, in the layout anipose
// and Pose2Sim read, plus opticap's own fields (which those readers ignore).
// The layout, keys, units and conventions are in docs/formats.md ("Rig
// file"). An OpenCV FileStorage YAML export serves OpenCV users.

#include <filesystem>
#include <string>
#include <string_view>

#include "opticap/core/rig.h"

namespace opticap::io {

// Reads a rig file: opticap's own, or one anipose or Pose2Sim wrote. Every
// table holding a `matrix` is a camera; cameras are ordered by table name,
// digit runs compared as numbers (cam_2 before cam_10), and get ids 0..n-1.
// Unknown keys and tables are ignored. Errors: core::FileError naming the
// file, the table and the key (a missing or unreadable file, a folder, a
// TOML syntax error, a missing key, a wrong type or array length, a value
// that is not finite or out of range, two cameras of one name, …).
core::Rig ReadRigFile(const std::filesystem::path& path);

// ReadRigFile on text in memory; `path` only names the source in errors.
core::Rig ParseRigToml(std::string_view text, const std::filesystem::path& path);

// The TOML text WriteRigFile writes. Numbers are in the shortest form that
// reads back to the same double, so writing and reading gives the rig back
// bit for bit. Throws core::Error when the rig has no camera, rig.Check()
// fails or a value is not finite.
std::string FormatRigToml(const core::Rig& rig);

// Writes FormatRigToml(rig) to `path` through a temporary file renamed into
// place. Errors: core::FileError naming `path`.
void WriteRigFile(const core::Rig& rig, const std::filesystem::path& path);

// The rig as OpenCV FileStorage YAML (see docs/formats.md), written
// atomically: for reading with cv::FileStorage. Errors: core::FileError.
void WriteRigOpenCvYaml(const core::Rig& rig, const std::filesystem::path& path);

}  // namespace opticap::io

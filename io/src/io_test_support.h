#pragma once
// What the io tests share: a fresh folder per test, whole-file reads and
// writes, random images, line and field splitting, the real C3D data
// folder, C3D parameter and group builders, and point-sample comparisons.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/image.h"
#include "opticap/io/c3d_file.h"

namespace opticap::io::testing {

// An empty folder opticap_<suite>_<name>_<process id> under GoogleTest's
// temporary folder; what was there before is removed. The process id keeps
// concurrent runs (several build folders) apart.
std::filesystem::path FreshTestFolder(std::string_view suite, std::string_view name);

// The whole file, byte for byte (empty when it cannot be opened).
std::string FileText(const std::filesystem::path& path);
std::vector<std::uint8_t> FileBytes(const std::filesystem::path& path);
// Writes `bytes` to `path`, replacing what was there.
void WriteFileBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);
void WriteFileText(const std::filesystem::path& path, std::string_view text);

// An image of `size` and `format` with every pixel random over the whole
// range (no zero runs to compress), the same for the same `seed`.
core::Image RandomImage(core::ImageSize size, core::PixelFormat format, std::uint64_t seed);

// The lines of `text` as std::getline gives them: split at '\n', no empty
// line after a final '\n'.
std::vector<std::string> TextLines(const std::string& text);
// The fields of `line` between `separator`s as std::getline gives them (no
// quoting; no empty field after a final separator).
std::vector<std::string> SplitFields(const std::string& line, char separator);

// `text` without its trailing blanks and NULs.
std::string TrimRight(std::string text);

// OPTICAP_SHARED_DATA_DIR/c3d: the real C3D files and their reference
// summaries (<file>.json).
std::filesystem::path RealC3dFolder();

// A kChar parameter of `strings`, each padded with blanks (or cut) to
// `width`: dimensions {width, strings.size()}.
C3dParameter TextColumns(std::string name, const std::vector<std::string>& strings, int width);

// An unlocked group.
C3dGroup MakeGroup(int id, std::string name, std::string description, std::vector<C3dParameter> parameters);

// Every float of two samples the same bits (NaN matches the same NaN), and
// the same validity and camera mask.
bool SameBits(float a, float b);
bool IdenticalSamples(const C3dPointSample& a, const C3dPointSample& b);

// Every field of two samples equal, floats compared with == (so a NaN
// matches nothing); the failure names each field that differs.
::testing::AssertionResult EqualSamples(const C3dPointSample& a, const C3dPointSample& b);

}  // namespace opticap::io::testing

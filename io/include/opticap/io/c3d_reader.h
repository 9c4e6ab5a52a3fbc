#pragma once
// Reading a whole C3D file: header, parameter section, every point and analog
// sample, events. Intel, DEC and SGI/MIPS files, integer and float storage.
// Files that break the standard in known ways are read the way the better
// readers read them, with a C3dWarning for each recovery; a file that cannot
// be read gives a core::FileError whose what() is one line,
// "<path>: <problem>". For frame-by-frame reading see c3d_stream.h.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "opticap/io/c3d_file.h"

namespace opticap::io {

struct C3dReadOptions {
  // The C3D rule marks a sample missing when its fourth word is negative
  // (and a float file's x, y, z are not finite). Some writers mark missing
  // samples otherwise: float files storing -1 as 65535.0 (any fourth word
  // whose low 16 bits, as an integer, are 0x8000 or more), and samples left
  // at exactly (0, 0, 0). When true, those count as missing too.
  bool lenient_missing = false;
};

// Reads `path`. Throws core::FileError.
C3dFile ReadC3d(const std::filesystem::path& path, const C3dReadOptions& options = {});

// Reads a C3D file held in memory; `display_name` stands for the path in
// error messages. Throws core::FileError.
C3dFile ReadC3dFromBytes(std::span<const std::uint8_t> bytes, std::string_view display_name,
                         const C3dReadOptions& options = {});

}  // namespace opticap::io

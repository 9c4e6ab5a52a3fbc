#pragma once
// Monochrome image files: PNG (8- or 16-bit grey) and PGM (binary P5 or
// ASCII P2, maxval up to 65535), read into core::Image; PNG written. Images
// of any other kind (colour, grey with alpha) are rejected, not converted:
// opticap measures grey levels as the camera delivered them.

#include <filesystem>

#include "opticap/core/image.h"

namespace opticap::io {

// Reads a PNG or PGM file (recognised by its content, not its name): Mono8
// for 8-bit (and 1-, 2-, 4-bit) files, Mono16 for 16-bit ones (PGM maxval
// above 255), grey levels as stored. Errors: core::FileError naming the file
// (missing, a folder, not a PNG or PGM, truncated or corrupt, a colour image,
// sides beyond 32768 or more than 2^28 pixels).
core::Image ReadImageFile(const std::filesystem::path& path);

// Writes `image` as a grey PNG of its bit depth (8 or 16) through a
// temporary file renamed into place. compression_level is zlib's, 0 (none,
// fastest) to 9 (smallest). Errors: core::FileError naming `path` (also for
// an empty image or a level outside 0..9).
void WritePng(const core::Image& image, const std::filesystem::path& path, int compression_level = 1);

}  // namespace opticap::io

#pragma once
// Monochrome image files: PNG (8- or 16-bit grey), PGM (binary P5 or ASCII
// P2, maxval up to 65535) and JPEG (8-bit grey, baseline or progressive),
// read into core::Image; PNG written. ReadImageFile rejects images of any
// other kind (colour, grey with alpha) rather than converting them: opticap
// measures marker grey levels as the camera delivered them.
// ReadGreyImageFile converts colour to grey, for photographs of calibration
// boards, which cameras and phones often save in colour.

#include <cstdint>
#include <filesystem>
#include <span>

#include "opticap/core/image.h"

namespace opticap::io {

// Reads a PNG, PGM or JPEG file (recognised by its content, not its name):
// Mono8 for 8-bit (and 1-, 2-, 4-bit) files and JPEGs, Mono16 for 16-bit
// ones (PGM maxval above 255), grey levels as stored (JPEG: as decoded).
// Errors: core::FileError naming the file (missing, a folder, not a PNG, PGM
// or JPEG, truncated or corrupt, a colour image, sides beyond 32768 or more
// than 2^28 pixels). A JPEG counts as corrupt when libjpeg warns about its
// data (a premature end, a damaged entropy-coded segment), not only when it
// gives up: libjpeg would fill the missing part with grey.
core::Image ReadImageFile(const std::filesystem::path& path);

// As ReadImageFile, but a colour image becomes grey, at the file's bit
// depth: the luminance Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601) of the
// stored (gamma-encoded) values, rounded to the nearest level. A YCbCr JPEG
// (nearly every colour JPEG) gives its Y channel, which is that luminance as
// the encoder computed it; an RGB JPEG is converted here. Alpha channels and
// PNG transparency are ignored. Grey files read as ReadImageFile reads them.
// Errors as ReadImageFile's, and a CMYK JPEG or a colour PPM file, which it
// does not convert.
core::Image ReadGreyImageFile(const std::filesystem::path& path);

// Writes `image` as a grey PNG of its bit depth (8 or 16) through a
// temporary file renamed into place. compression_level is zlib's, 0 (none,
// fastest) to 9 (smallest). Errors: core::FileError naming `path` (also for
// an empty image or a level outside 0..9).
void WritePng(const core::Image& image, const std::filesystem::path& path, int compression_level = 1);

// Writes an 8-bit RGB picture (a report's figure, not a camera image) as a
// colour PNG through a temporary file renamed into place: `rgb` holds
// width x height pixels, rows top first, each pixel R, G, B. No time or
// other chunk that varies between runs: the same pixels give the same bytes.
// Errors: core::FileError naming `path` (also for sides not positive or
// beyond 32768, `rgb` not of 3 x width x height bytes, a level outside 0..9).
void WriteRgbPng(int width, int height, std::span<const std::uint8_t> rgb, const std::filesystem::path& path,
                 int compression_level = 6);

}  // namespace opticap::io

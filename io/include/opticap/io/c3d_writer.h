#pragma once
// Writing a C3dFile (c3d_file.h) as a standard C3D file: Intel byte order
// (processor byte 84), float or scaled 16-bit integer storage.
//
// What is written:
//   - the 512-byte header: parameter block 2 and key 0x50, point count, analog
//     words per frame, first frame (C3dFile::FirstFrame()) and last frame
//     (both capped at 65535), maximum interpolation gap, scale factor, data
//     start block, analog samples per frame, frame rate, header events (the
//     header's own, else the C3dFile's events when it has no EVENT group; at
//     most 18, 4-character labels, key 12345); no label/range section;
//   - every group and parameter of the C3dFile in its order (group ids kept
//     when they are 1..127 and unique, else a free one), with the
//     parameters that describe the data made to agree with what is written:
//     POINT:USED, FRAMES (int16 up to 32767 frames, float beyond), SCALE,
//     DATA_START, RATE; POINT:LABELS, LABELS2, ... (255 per parameter) and
//     POINT:DESCRIPTIONS, ... rebuilt from PointLabels() / PointDescriptions()
//     only when the present ones do not give one string per point or have
//     more than 255 of them in one parameter (likewise ANALOG:LABELS and
//     ANALOG:DESCRIPTIONS per channel); ANALOG:USED, ANALOG:RATE (added when
//     absent); TRIAL:ACTUAL_START_FIELD and ACTUAL_END_FIELD (two 16-bit
//     words, low first) whenever they exist or the last frame number exceeds
//     65535;
//   - frames of points and analog samples, the data padded to whole blocks.
//
// Point samples: a valid sample stores x, y, z as they are (float) or as
// round(value / scale) (integer), and a fourth word camera_mask << 8 |
// residual byte, with residual byte = round(residual / |scale|) clamped to
// 1..255 for a positive residual and 0 for a zero residual (a positive
// residual is never rounded to 0, which C3D reads as "interpolated"; a
// residual the file did not state counts as 0). Float files store that
// fourth word as the float of the integer, except that a stored fourth word
// saying the same (same residual byte and camera mask, or no stated
// residual) is kept as it is, so that words like 65535.0 (which some writers
// store for -1, and which the C3D rule reads as valid) survive a rewrite.
// Camera masks keep 7 bits (cameras 1 to 7). An invalid sample stores its
// own negative fourth word, else -1 (a sample made invalid by non-finite
// coordinates keeps its word); its x, y, z are kept as stored in float files
// and written as 0 in integer files. Reading a float file written from a
// C3dFile that was read gives back every sample bit for bit.
//
// Analog samples: the inverse of the reader's conversion physical = (raw -
// OFFSET) × SCALE × GEN_SCALE: raw = physical / (SCALE × GEN_SCALE) + OFFSET,
// stored as float or as rounded 16-bit integers (unsigned when ANALOG:FORMAT
// is "UNSIGNED"). Float raw values are chosen so that the reader's conversion
// gives back exactly the float physical value (-0 included: a channel with
// SCALE 0 gets a raw value just beside OFFSET for a -0). In integer files a
// channel whose raw values do not fit 16 bits gets a new SCALE (and OFFSET 0,
// or 32768 when unsigned) that fits them.
//
// Writing goes through WriteFileAtomically (atomic_file.h): on any error the
// file at `path` is left as it was.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/io/c3d_file.h"

namespace opticap::io {

struct C3dWriteOptions {
  C3dStorage storage = C3dStorage::kFloat;
  // |POINT:SCALE| in the file's units: the step of integer coordinates and of
  // the residual byte. Unset: for integer storage the largest |coordinate| of
  // any valid sample / 32000; for float storage the file's own |POINT:SCALE|
  // (else header scale) when it is non-zero, else the integer rule.
  std::optional<double> point_scale;

  // Throws core::Error when point_scale is set and not a finite positive number.
  void Check() const;
};

// Writes `file` to `path` atomically. Errors: core::FileError (cannot write,
// or the C3dFile cannot be written as C3D: inconsistent data sizes, a
// coordinate that does not fit the chosen integer scale, a parameter that
// breaks the format's limits).
void WriteC3d(const C3dFile& file, const std::filesystem::path& path,
              const C3dWriteOptions& options = {});

// The same onto a binary stream. Errors: core::Error.
void WriteC3d(const C3dFile& file, std::ostream& stream, const C3dWriteOptions& options = {});

// A family of char parameters NAME, NAME2, NAME3, ... holding `strings`, 255
// per parameter, each as a [width, count] array padded with blanks, width the
// longest string (at least 1). At least one parameter, even for no strings.
std::vector<C3dParameter> MakeC3dStringParameters(std::string_view name,
                                                  std::span<const std::string> strings,
                                                  std::string_view description);

}  // namespace opticap::io

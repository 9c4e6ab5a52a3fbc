#pragma once
// Reading BVH files into a BvhFile (bvh_file.h).
//
// Tolerant of layout: blanks, tabs, CRLF or CR line ends, a UTF-8 byte order
// mark, keywords and channel names in any case, "Frames:" / "Frames :" /
// "Frame Time:" / "Frame time:" / "FrameTime:", numbers like ".0083333",
// "5." or "1e-3", and a "{" on the ROOT/JOINT line.
//
// Strict on structure; each of these is a core::FileError whose what() reads
// "<path>: line <n>: <problem>":
//   - no HIERARCHY, no ROOT, no MOTION, a missing or extra brace, a file that
//     ends inside the hierarchy or the frames;
//   - a ROOT/JOINT without a name, or without an OFFSET and a CHANNELS line
//     before its first child; an OFFSET or CHANNELS line given twice; an End
//     Site with channels or children; a CHANNELS count that does not match the
//     names that follow; an unknown channel name; a name used twice;
//   - nesting deeper than kMaxBvhNestingDepth (the parser does not recurse,
//     the limit protects callers that do);
//   - a frame count that is not a non-negative integer, a frame time that is
//     not a finite number > 0;
//   - frame data: any token that is not a finite number (NaN, Inf, text,
//     numbers out of a double's range), and a total count of numbers other
//     than Frames × (total channels).
//
// Frame data is read as one stream of numbers: a frame may be split over
// lines or several frames share a line, as long as the total is exactly
// Frames × channels. When the total is wrong the message names the first line
// whose count of numbers differs from the channel count, which is usually
// the damaged frame. Nothing is allocated from the declared frame count
// before checking that the rest of the file is long enough to hold that many
// numbers (each needs at least two bytes), so "Frames: 2000000000" in a small
// file fails at once.

#include <filesystem>
#include <string_view>

#include "opticap/io/bvh_file.h"

namespace opticap::io {

inline constexpr int kMaxBvhNestingDepth = 1000;

// Throws core::FileError naming `path` when the file cannot be read or is
// not a valid BVH file.
BvhFile ReadBvh(const std::filesystem::path& path);

// The same from text in memory; `display_name` stands for the path in error
// messages.
BvhFile ReadBvhFromString(std::string_view text, const std::filesystem::path& display_name);

}  // namespace opticap::io

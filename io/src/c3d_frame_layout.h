#pragma once
// How the data block of a C3D file is laid out, decided from header,
// parameters and file size (internal to io).
//
// The data block starts at the header's data start block and holds frames
// back to back. Each frame: for each point x, y, z and a fourth word, then
// for each analog sample of the frame (analog samples per channel per point
// frame) one word per channel. Words are int16 (integer storage; x, y, z are
// multiplied by POINT:SCALE) or float32 (float storage, POINT:SCALE < 0), in
// the file's processor format.
//
// Which counts to believe: the header gives the point count (word 2), the
// analog words per frame (word 3) and the frame range (words 4-5); the
// parameters give POINT:USED, ANALOG:USED, ANALOG:RATE, POINT:FRAMES,
// TRIAL:ACTUAL_START_FIELD/END_FIELD. Where they disagree, the combination
// whose data block fills the file up to its last 512-byte block is used,
// the header's when none does. Frame counts beyond 65535 come from the
// parameters (the header word saturates at 65535 or wraps). A file holding
// fewer complete frames than claimed is read up to its last complete frame.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

struct C3dFrameLayout {
  C3dStorage storage = C3dStorage::kFloat;
  std::uint64_t data_start = 0;  // byte offset of the first frame
  int point_count = 0;
  int analog_channel_count = 0;
  int analog_samples_per_frame = 0;  // per channel per point frame
  int frame_count = 0;               // frames to read (all complete in the file)
  float point_scale = -1.0f;         // POINT:SCALE as float32

  // Analog conversion per channel: (raw - offset) * scale * gen_scale.
  std::vector<double> analog_offset;
  std::vector<double> analog_scale;
  double analog_gen_scale = 1.0;
  bool analog_unsigned = false;  // ANALOG:FORMAT "UNSIGNED": int16 words read as uint16

  std::uint64_t WordBytes() const { return storage == C3dStorage::kFloat ? 4 : 2; }
  std::uint64_t AnalogWordsPerFrame() const {
    return static_cast<std::uint64_t>(analog_channel_count) *
           static_cast<std::uint64_t>(analog_samples_per_frame);
  }
  std::uint64_t FrameBytes() const {
    return (4 * static_cast<std::uint64_t>(point_count) + AnalogWordsPerFrame()) * WordBytes();
  }
};

// `file` holds processor, header and groups. Throws core::FileError when no
// consistent layout exists (no usable scale or rate, data start outside the
// file, not one complete frame).
C3dFrameLayout ResolveC3dFrameLayout(const C3dFile& file, std::uint64_t file_size,
                                     const std::filesystem::path& name,
                                     std::vector<C3dWarning>& warnings);

}  // namespace opticap::io::internal

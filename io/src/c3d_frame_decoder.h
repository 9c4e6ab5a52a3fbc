#pragma once
// Decoding of one C3D data frame (internal to io): the only place where
// stored point and analog words become C3dPointSample and analog values.
// ReadC3d and C3dStreamReader both decode through it.
//
// Point sample: x, y, z and a fourth word, each int16 (integer storage:
// coordinate = int16 * POINT:SCALE) or float32 (float storage: as stored).
// The fourth word: negative marks the sample invalid; otherwise, as an
// integer w, (w & 0xFF) * |POINT:SCALE| is the residual and (w >> 8) & 0x7F
// the mask of cameras that saw the point (bit n: camera n + 1). Float files
// store w as a float; when it is not an integer in -32768..65535 the
// residual and mask are unknown (the sample stays valid when w >= 0).
//
// Analog sample: (raw - ANALOG:OFFSET) * ANALOG:SCALE * ANALOG:GEN_SCALE per
// channel; raw is int16 (uint16 when ANALOG:FORMAT is UNSIGNED) or float32.

#include <cstddef>
#include <cstdint>
#include <span>

#include "c3d_byte_order.h"
#include "c3d_frame_layout.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io::internal {

// Counts of samples whose fourth word reads oddly, for warnings.
struct C3dWord4Tally {
  std::uint64_t unsigned_minus_one = 0;  // float word4 with low 16 bits >= 0x8000 (-1 stored as 65535.0)
  std::uint64_t not_integral = 0;        // valid float samples whose word4 is no integer in range
  std::uint64_t lenient_missing = 0;     // valid by the C3D rule, missing by the lenient one
};

class C3dFrameDecoder {
 public:
  C3dFrameDecoder(const C3dFrameLayout& layout, C3dProcessor processor,
                  const C3dReadOptions& options);

  std::size_t FrameBytes() const { return frame_bytes_; }
  std::size_t PointCount() const { return point_count_; }
  std::size_t AnalogValueCount() const { return analog_values_; }

  // Decodes one frame: `frame` holds FrameBytes() bytes, `points` receives
  // PointCount() samples, `analog` AnalogValueCount() values (samples outer,
  // channels inner). `tally` (optional) counts odd fourth words.
  void Decode(std::span<const std::uint8_t> frame, std::span<C3dPointSample> points,
              std::span<float> analog, C3dWord4Tally* tally = nullptr) const;

 private:
  C3dPointSample DecodeIntegerPoint(const std::uint8_t* bytes) const;
  C3dPointSample DecodeFloatPoint(const std::uint8_t* bytes, C3dWord4Tally* tally) const;

  C3dNumberFormat format_;
  C3dStorage storage_;
  bool lenient_;
  float scale_;
  float residual_scale_;  // |POINT:SCALE|
  std::size_t point_count_;
  std::size_t channel_count_;
  std::size_t samples_per_frame_;
  std::size_t analog_values_;
  std::size_t frame_bytes_;
  std::vector<double> analog_offset_;
  std::vector<double> analog_scale_;
  double analog_gen_scale_;
  bool analog_unsigned_;
};

}  // namespace opticap::io::internal

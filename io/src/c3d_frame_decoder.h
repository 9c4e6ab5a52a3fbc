#pragma once
// Decoding of C3D data frames (internal to io): the only place where stored
// point and analog words become C3dPointSample and analog values. ReadC3d
// and C3dStreamReader both decode through it.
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
//
// The processor type and storage are chosen once per Decode call; each
// combination has its own loop over frames and samples. On x86-64 CPUs with
// AVX2, float samples are decoded eight at a time (the usual ones; any
// other goes through the one-sample decoding that is used everywhere else).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "c3d_frame_layout.h"
#include "opticap/io/c3d_reader.h"

namespace opticap::io::internal {

// Counts of samples whose fourth word reads oddly, for warnings.
struct C3dWord4Tally {
  std::uint64_t unsigned_minus_one = 0;  // float word4 with low 16 bits >= 0x8000 (-1 stored as 65535.0)
  std::uint64_t not_integral = 0;        // valid float samples whose word4 is no integer in range
  std::uint64_t lenient_missing = 0;     // valid by the C3D rule, missing by the lenient one
};

// How float samples are decoded: kFastest uses AVX2 where the CPU has it;
// kScalar one sample at a time everywhere (tests compare the two).
enum class C3dDecodeKernel { kFastest, kScalar };

class C3dFrameDecoder {
 public:
  C3dFrameDecoder(const C3dFrameLayout& layout, C3dProcessor processor,
                  const C3dReadOptions& options,
                  C3dDecodeKernel kernel = C3dDecodeKernel::kFastest);

  std::size_t FrameBytes() const { return frame_bytes_; }
  std::size_t PointCount() const { return point_count_; }
  std::size_t AnalogValueCount() const { return analog_values_; }

  // Decodes whole frames: `frames` holds n * FrameBytes() bytes (n >= 0),
  // `points` receives n * PointCount() samples, `analog` n *
  // AnalogValueCount() values (frames outer, then samples, channels inner).
  // The spans must have those sizes (checked: a mismatch throws
  // std::logic_error). `tally` (optional) counts odd fourth words.
  void Decode(std::span<const std::uint8_t> frames, std::span<C3dPointSample> points,
              std::span<float> analog, C3dWord4Tally* tally = nullptr) const;

 private:
  template <class Words, C3dStorage kStorage>
  void DecodeFrames(const std::uint8_t* bytes, std::size_t frame_count, C3dPointSample* points,
                    float* analog, C3dWord4Tally& tally) const;
  // `count` samples from `bytes` on (within a frame, or across frames that
  // hold no analog words).
  template <class Words, bool kMayOverflow>
  void DecodeIntegerPoints(const std::uint8_t* bytes, std::size_t count, C3dPointSample* points,
                           C3dWord4Tally& tally) const;
  template <class Words, bool kLenient>
  void DecodeFloatPoints(const std::uint8_t* bytes, std::size_t count, C3dPointSample* points,
                         C3dWord4Tally& tally) const;
  // Any float sample, by the rules above. DecodeFloatPoints decodes the
  // usual ones (nearly all) itself and calls this for the others.
  [[gnu::noinline]] C3dPointSample DecodeFloatPoint(float x, float y, float z, float word4,
                                                    C3dWord4Tally& tally) const;
  template <class Words, C3dStorage kStorage>
  void DecodeAnalog(const std::uint8_t* bytes, float* analog) const;

  C3dProcessor processor_;
  C3dStorage storage_;
  bool lenient_;
  double scale_;
  float residual_scale_;  // |POINT:SCALE|
  // (w & 0xFF) * |POINT:SCALE| for each low byte of the fourth word; when
  // no product exceeds float's range, a float multiplication gives the same.
  bool residual_by_multiply_;
  bool integer_may_overflow_;  // some int16 * POINT:SCALE exceeds float's range
  std::array<float, 256> residual_by_low_byte_;
  std::size_t point_count_;
  std::size_t channel_count_;
  std::size_t samples_per_frame_;
  std::size_t analog_values_;
  std::size_t frame_bytes_;
  std::size_t point_bytes_;  // bytes of a frame's points
  std::vector<double> analog_offset_;
  std::vector<double> analog_scale_;
  double analog_gen_scale_;
  bool analog_unsigned_;
  bool avx2_ = false;  // float samples decoded eight at a time with AVX2
};

}  // namespace opticap::io::internal

#include "c3d_frame_decoder.h"

#include <cmath>
#include <limits>

namespace opticap::io::internal {
namespace {

// The low 16 bits of trunc(word4) for a finite word4 >= 0, computed without
// converting a possibly huge float to an integer type.
std::uint32_t Low16Bits(float word4) {
  return static_cast<std::uint32_t>(std::fmod(std::trunc(static_cast<double>(word4)), 65536.0));
}

// A double as the nearest float; values beyond float's range become
// infinities (a plain conversion would be undefined for them).
float ToFloat(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (value > kMax) return std::numeric_limits<float>::infinity();
  if (value < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(value);
}

}  // namespace

C3dFrameDecoder::C3dFrameDecoder(const C3dFrameLayout& layout, C3dProcessor processor,
                                 const C3dReadOptions& options)
    : format_(processor),
      storage_(layout.storage),
      lenient_(options.lenient_missing),
      scale_(layout.point_scale),
      residual_scale_(std::fabs(layout.point_scale)),
      point_count_(static_cast<std::size_t>(layout.point_count)),
      channel_count_(static_cast<std::size_t>(layout.analog_channel_count)),
      samples_per_frame_(static_cast<std::size_t>(layout.analog_samples_per_frame)),
      analog_values_(channel_count_ * samples_per_frame_),
      frame_bytes_(static_cast<std::size_t>(layout.FrameBytes())),
      analog_offset_(layout.analog_offset),
      analog_scale_(layout.analog_scale),
      analog_gen_scale_(layout.analog_gen_scale),
      analog_unsigned_(layout.analog_unsigned) {
  analog_offset_.resize(channel_count_, 0.0);
  analog_scale_.resize(channel_count_, 1.0);
}

C3dPointSample C3dFrameDecoder::DecodeIntegerPoint(const std::uint8_t* bytes) const {
  const double scale = scale_;
  const std::int16_t x = format_.I16(bytes);
  const std::int16_t y = format_.I16(bytes + 2);
  const std::int16_t z = format_.I16(bytes + 4);
  const std::int16_t word4 = format_.I16(bytes + 6);
  C3dPointSample sample;
  sample.x = ToFloat(x * scale);
  sample.y = ToFloat(y * scale);
  sample.z = ToFloat(z * scale);
  sample.word4 = word4;
  sample.valid = word4 >= 0;
  if (sample.valid && lenient_ && x == 0 && y == 0 && z == 0) sample.valid = false;
  if (sample.valid) {
    sample.residual = ToFloat((word4 & 0xFF) * static_cast<double>(residual_scale_));
    sample.camera_mask = static_cast<std::uint8_t>((word4 >> 8) & 0x7F);
  }
  return sample;
}

C3dPointSample C3dFrameDecoder::DecodeFloatPoint(const std::uint8_t* bytes,
                                                 C3dWord4Tally* tally) const {
  C3dPointSample sample;
  sample.x = format_.F32(bytes);
  sample.y = format_.F32(bytes + 4);
  sample.z = format_.F32(bytes + 8);
  sample.word4 = format_.F32(bytes + 12);
  const float word4 = sample.word4;
  sample.valid = word4 >= 0.0f && std::isfinite(sample.x) && std::isfinite(sample.y) &&
                 std::isfinite(sample.z);
  if (!sample.valid) return sample;

  const bool minus_one_as_unsigned = std::isfinite(word4) && Low16Bits(word4) >= 0x8000;
  if (tally != nullptr && minus_one_as_unsigned) ++tally->unsigned_minus_one;
  if (lenient_ && (minus_one_as_unsigned ||
                   (sample.x == 0.0f && sample.y == 0.0f && sample.z == 0.0f))) {
    if (tally != nullptr) ++tally->lenient_missing;
    sample.valid = false;
    return sample;
  }
  if (word4 <= 65535.0f && std::trunc(word4) == word4) {
    const int bits = static_cast<int>(word4);
    sample.residual = ToFloat((bits & 0xFF) * static_cast<double>(residual_scale_));
    sample.camera_mask = static_cast<std::uint8_t>((bits >> 8) & 0x7F);
  } else if (tally != nullptr) {
    ++tally->not_integral;
  }
  return sample;
}

void C3dFrameDecoder::Decode(std::span<const std::uint8_t> frame, std::span<C3dPointSample> points,
                             std::span<float> analog, C3dWord4Tally* tally) const {
  const std::uint8_t* cursor = frame.data();
  if (storage_ == C3dStorage::kInteger) {
    for (std::size_t p = 0; p < point_count_; ++p, cursor += 8) {
      points[p] = DecodeIntegerPoint(cursor);
      if (tally != nullptr && lenient_ && !points[p].valid && format_.I16(cursor + 6) >= 0) {
        ++tally->lenient_missing;
      }
    }
  } else {
    for (std::size_t p = 0; p < point_count_; ++p, cursor += 16) {
      points[p] = DecodeFloatPoint(cursor, tally);
    }
  }

  std::size_t index = 0;
  for (std::size_t s = 0; s < samples_per_frame_; ++s) {
    for (std::size_t c = 0; c < channel_count_; ++c, ++index) {
      double raw;
      if (storage_ == C3dStorage::kInteger) {
        raw = analog_unsigned_ ? static_cast<double>(format_.U16(cursor))
                               : static_cast<double>(format_.I16(cursor));
        cursor += 2;
      } else {
        raw = format_.F32(cursor);
        cursor += 4;
      }
      analog[index] = ToFloat((raw - analog_offset_[c]) * analog_scale_[c] * analog_gen_scale_);
    }
  }
}

}  // namespace opticap::io::internal

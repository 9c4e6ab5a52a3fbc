#include "c3d_byte_order.h"

#include <bit>
#include <cmath>
#include <limits>

namespace opticap::io::internal {

float DecodeVaxFloat(std::span<const std::uint8_t, 4> bytes) {
  const std::uint32_t bits = (std::uint32_t{bytes[1]} << 24) | (std::uint32_t{bytes[0]} << 16) |
                             (std::uint32_t{bytes[3]} << 8) | std::uint32_t{bytes[2]};
  const bool negative = (bits >> 31) != 0;
  const int exponent = static_cast<int>((bits >> 23) & 0xFF);
  const std::uint32_t fraction = bits & 0x7FFFFF;
  if (exponent == 0) {
    return negative ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
  }
  // 1.f * 2^(e - 129), with 1.f = (2^23 + f) / 2^23: exact in double, then
  // rounded once to the nearest float (only e = 1, 2 lose bits, as denormals).
  const double magnitude =
      std::ldexp(static_cast<double>(fraction | 0x800000u), exponent - 129 - 23);
  return static_cast<float>(negative ? -magnitude : magnitude);
}

float C3dNumberFormat::F32(const std::uint8_t* bytes) const {
  switch (processor_) {
    case C3dProcessor::kDec:
      return DecodeVaxFloat(std::span<const std::uint8_t, 4>(bytes, 4));
    case C3dProcessor::kSgiMips:
      return std::bit_cast<float>((std::uint32_t{bytes[0]} << 24) | (std::uint32_t{bytes[1]} << 16) |
                                  (std::uint32_t{bytes[2]} << 8) | std::uint32_t{bytes[3]});
    case C3dProcessor::kIntel:
      break;
  }
  return std::bit_cast<float>((std::uint32_t{bytes[3]} << 24) | (std::uint32_t{bytes[2]} << 16) |
                              (std::uint32_t{bytes[1]} << 8) | std::uint32_t{bytes[0]});
}

}  // namespace opticap::io::internal

#include "c3d_byte_order.h"

#include <cmath>
#include <limits>

namespace opticap::io::internal {

float DecodeVaxFloatRare(std::uint32_t bits) {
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

}  // namespace opticap::io::internal

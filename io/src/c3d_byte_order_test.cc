// VAX F_floating and byte-order decoding, against values worked out by hand
// from the format (see c3d_byte_order.h).

#include "c3d_byte_order.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace opticap::io::internal {
namespace {

float Vax(std::uint8_t b0, std::uint8_t b1, std::uint8_t b2, std::uint8_t b3) {
  const std::array<std::uint8_t, 4> bytes = {b0, b1, b2, b3};
  return DecodeVaxFloat(std::span<const std::uint8_t, 4>(bytes));
}

TEST(C3dByteOrder, VaxFloatKnownValues) {
  // 1.0 = 0.1b * 2^1: exponent 129 (0x81), fraction 0; word 0x4080 stored
  // little-endian first.
  EXPECT_EQ(Vax(0x80, 0x40, 0x00, 0x00), 1.0f);
  EXPECT_EQ(Vax(0x80, 0xC0, 0x00, 0x00), -1.0f);
  // 0.5 = 0.1b * 2^0: exponent 128.
  EXPECT_EQ(Vax(0x00, 0x40, 0x00, 0x00), 0.5f);
  // 50.0 = 0.110010b * 2^6: exponent 134 (0x86), fraction bits 1001 0...:
  // bits 0x43480000.
  EXPECT_EQ(Vax(0x48, 0x43, 0x00, 0x00), 50.0f);
  // 3.0 = 0.11b * 2^2: exponent 130, fraction 0x400000: bits 0x41400000.
  EXPECT_EQ(Vax(0x40, 0x41, 0x00, 0x00), 3.0f);
  // The second word holds the low 16 fraction bits: fraction 1 with
  // exponent 129 is 1.f * 2^0 = 1 + 2^-23.
  EXPECT_EQ(Vax(0x80, 0x40, 0x01, 0x00), 1.0f + std::ldexp(1.0f, -23));
  // Bit 8 of the low word: fraction 0x100 -> 1 + 2^-15.
  EXPECT_EQ(Vax(0x80, 0x40, 0x00, 0x01), 1.0f + std::ldexp(1.0f, -15));
  // -0.1 is not exact: VAX bits 0xBECCCCCD (IEEE -0.1f is 0xBDCCCCCD).
  EXPECT_EQ(Vax(0xCC, 0xBE, 0xCD, 0xCC), -0.1f);
}

TEST(C3dByteOrder, VaxFloatEdges) {
  // Exponent 0 with sign 0 is zero whatever the fraction.
  EXPECT_EQ(Vax(0x00, 0x00, 0x00, 0x00), 0.0f);
  EXPECT_EQ(Vax(0x7F, 0x00, 0xFF, 0xFF), 0.0f);
  // Exponent 0 with sign 1: the reserved operand, no number.
  EXPECT_TRUE(std::isnan(Vax(0x00, 0x80, 0x00, 0x00)));
  // Largest VAX number (exponent 255, fraction all ones) is finite in IEEE:
  // (1 - 2^-24) * 2^127.
  const float largest = Vax(0xFF, 0x7F, 0xFF, 0xFF);
  EXPECT_TRUE(std::isfinite(largest));
  EXPECT_EQ(largest, std::ldexp(static_cast<float>(1.0 - std::ldexp(1.0, -24)), 127));
  // Smallest (exponent 1): 0.5 * 2^-127 = 2^-128, an IEEE denormal.
  EXPECT_EQ(Vax(0x80, 0x00, 0x00, 0x00), std::ldexp(1.0f, -128));
}

TEST(C3dByteOrder, IntegersAndIeeeFloats) {
  const std::uint8_t little[] = {0x34, 0x12, 0x00, 0x00, 0x80, 0x3F};
  const std::uint8_t big[] = {0x12, 0x34, 0x3F, 0x80, 0x00, 0x00};
  const C3dNumberFormat intel(C3dProcessor::kIntel);
  const C3dNumberFormat dec(C3dProcessor::kDec);
  const C3dNumberFormat sgi(C3dProcessor::kSgiMips);
  EXPECT_EQ(intel.U16(little), 0x1234);
  EXPECT_EQ(dec.U16(little), 0x1234);
  EXPECT_EQ(sgi.U16(big), 0x1234);
  EXPECT_EQ(intel.F32(little + 2), 1.0f);
  EXPECT_EQ(sgi.F32(big + 2), 1.0f);
  const std::uint8_t minus_one[] = {0xFF, 0xFF};
  EXPECT_EQ(intel.I16(minus_one), -1);
  EXPECT_EQ(sgi.I16(minus_one), -1);
  EXPECT_EQ(intel.U16(minus_one), 65535);
  // DEC floats go through the VAX decoding: 1.0 as VAX bytes.
  const std::uint8_t vax_one[] = {0x80, 0x40, 0x00, 0x00};
  EXPECT_EQ(dec.F32(vax_one), 1.0f);
}

}  // namespace
}  // namespace opticap::io::internal

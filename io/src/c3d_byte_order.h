#pragma once
// Processor-dependent number decoding for C3D files (internal to io).
//
// The fourth byte of the parameter section is 83 + n, n naming the machine
// that wrote the file; every number in header, parameters and data follows it:
//   84 Intel     integers little-endian, floats IEEE-754 single little-endian;
//   85 DEC       integers little-endian, floats VAX F_floating (below);
//   86 SGI/MIPS  integers big-endian, floats IEEE-754 single big-endian.
//
// VAX F_floating, 4 bytes b0 b1 b2 b3 as they lie in the file: two
// little-endian 16-bit words, the more significant word first. Reassembled as
// bits = b1 b0 b3 b2 (most significant byte first), the layout is that of
// IEEE single: bit 31 sign s, bits 30..23 exponent e, bits 22..0 fraction f.
// The value differs: (-1)^s * 0.1f (binary, hidden leading 1 after the point)
// * 2^(e - 128) = (-1)^s * 1.f * 2^(e - 129), two powers of two below the
// IEEE reading of the same bits (1.f * 2^(e - 127)). e == 0 with s == 0 is
// zero whatever f holds; e == 0 with s == 1 is the "reserved operand" (no
// number: decoded as NaN). VAX has no infinities, NaNs or denormals; its
// largest numbers (e = 255) are still finite in IEEE single, its smallest
// (e = 1, 2) become IEEE denormals.

#include <cstdint>
#include <span>

#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

// A VAX F_floating number (bytes as stored) as an IEEE single.
float DecodeVaxFloat(std::span<const std::uint8_t, 4> bytes);

// Reads the numbers of one processor type from raw bytes. Callers check bounds.
class C3dNumberFormat {
 public:
  explicit C3dNumberFormat(C3dProcessor processor) : processor_(processor) {}

  C3dProcessor processor() const { return processor_; }

  std::uint16_t U16(const std::uint8_t* bytes) const {
    if (processor_ == C3dProcessor::kSgiMips) {
      return static_cast<std::uint16_t>((bytes[0] << 8) | bytes[1]);
    }
    return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
  }
  std::int16_t I16(const std::uint8_t* bytes) const {
    return static_cast<std::int16_t>(U16(bytes));
  }
  float F32(const std::uint8_t* bytes) const;

 private:
  C3dProcessor processor_;
};

// Whether a parameter section's fourth byte names a processor type (84..86).
inline bool IsC3dProcessorByte(std::uint8_t byte) { return byte >= 84 && byte <= 86; }

}  // namespace opticap::io::internal

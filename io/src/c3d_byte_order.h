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
//
// The word readers (C3dIntelWords, C3dDecWords, C3dSgiWords) let a loop over
// many words pick the processor once, as a template argument;
// C3dNumberFormat picks it per call, for the header and parameters.

#include <bit>
#include <cstdint>
#include <span>

#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

// VAX F_floating bits (b1 b0 b3 b2, as above) as an IEEE single: e >= 3 is
// the same sign and fraction with the exponent 2 lower, exactly; e = 1, 2
// (denormals) and e = 0 go through DecodeVaxFloatRare.
float DecodeVaxFloatRare(std::uint32_t bits);
inline float DecodeVaxFloatBits(std::uint32_t bits) {
  constexpr std::uint32_t kExponentMask = 0x7F800000u;
  constexpr std::uint32_t kTwoInExponent = 2u << 23;
  if ((bits & kExponentMask) > kTwoInExponent) return std::bit_cast<float>(bits - kTwoInExponent);
  return DecodeVaxFloatRare(bits);
}

// A VAX F_floating number (bytes as stored) as an IEEE single.
inline float DecodeVaxFloat(std::span<const std::uint8_t, 4> bytes) {
  return DecodeVaxFloatBits((std::uint32_t{bytes[1]} << 24) | (std::uint32_t{bytes[0]} << 16) |
                            (std::uint32_t{bytes[3]} << 8) | std::uint32_t{bytes[2]});
}

// The bytes at `bytes` as an unsigned integer, first byte least (Little) or
// most (Big) significant. Callers check bounds.
inline std::uint16_t LittleU16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
}
inline std::uint16_t BigU16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>((bytes[0] << 8) | bytes[1]);
}
inline std::uint32_t LittleU32(const std::uint8_t* bytes) {
  return (std::uint32_t{bytes[3]} << 24) | (std::uint32_t{bytes[2]} << 16) |
         (std::uint32_t{bytes[1]} << 8) | std::uint32_t{bytes[0]};
}
inline std::uint32_t BigU32(const std::uint8_t* bytes) {
  return (std::uint32_t{bytes[0]} << 24) | (std::uint32_t{bytes[1]} << 16) |
         (std::uint32_t{bytes[2]} << 8) | std::uint32_t{bytes[3]};
}

// Word readers of one processor type. Callers check bounds.
struct C3dIntelWords {
  static constexpr C3dProcessor kProcessor = C3dProcessor::kIntel;
  static std::uint16_t U16(const std::uint8_t* bytes) { return LittleU16(bytes); }
  static float F32(const std::uint8_t* bytes) { return std::bit_cast<float>(LittleU32(bytes)); }
};
struct C3dDecWords {
  static constexpr C3dProcessor kProcessor = C3dProcessor::kDec;
  static std::uint16_t U16(const std::uint8_t* bytes) { return LittleU16(bytes); }
  // The two little-endian 16-bit words, more significant first.
  static float F32(const std::uint8_t* bytes) {
    const std::uint32_t words = LittleU32(bytes);
    return DecodeVaxFloatBits((words << 16) | (words >> 16));
  }
};
struct C3dSgiWords {
  static constexpr C3dProcessor kProcessor = C3dProcessor::kSgiMips;
  static std::uint16_t U16(const std::uint8_t* bytes) { return BigU16(bytes); }
  static float F32(const std::uint8_t* bytes) { return std::bit_cast<float>(BigU32(bytes)); }
};

// Reads the numbers of one processor type from raw bytes. Callers check bounds.
class C3dNumberFormat {
 public:
  explicit C3dNumberFormat(C3dProcessor processor) : processor_(processor) {}

  C3dProcessor processor() const { return processor_; }

  std::uint16_t U16(const std::uint8_t* bytes) const {
    return processor_ == C3dProcessor::kSgiMips ? BigU16(bytes) : LittleU16(bytes);
  }
  std::int16_t I16(const std::uint8_t* bytes) const {
    return static_cast<std::int16_t>(U16(bytes));
  }
  float F32(const std::uint8_t* bytes) const {
    switch (processor_) {
      case C3dProcessor::kDec:
        return C3dDecWords::F32(bytes);
      case C3dProcessor::kSgiMips:
        return C3dSgiWords::F32(bytes);
      case C3dProcessor::kIntel:
        break;
    }
    return C3dIntelWords::F32(bytes);
  }

 private:
  C3dProcessor processor_;
};

// Whether a parameter section's fourth byte names a processor type (84..86).
inline bool IsC3dProcessorByte(std::uint8_t byte) { return byte >= 84 && byte <= 86; }

}  // namespace opticap::io::internal

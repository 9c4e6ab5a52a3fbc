#pragma once
// Little-endian integers and IEEE 754 doubles in byte buffers, for the
// binary formats opticap writes itself.

#include <bit>
#include <cstdint>
#include <vector>

namespace opticap::io {

inline void PutLe8(std::vector<std::uint8_t>& out, std::uint8_t value) { out.push_back(value); }
inline void PutLe16(std::vector<std::uint8_t>& out, std::uint16_t value) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
inline void PutLe32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
inline void PutLe64(std::vector<std::uint8_t>& out, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
inline void PutLeDouble(std::vector<std::uint8_t>& out, double value) {
  PutLe64(out, std::bit_cast<std::uint64_t>(value));
}

inline std::uint16_t GetLe16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
}
inline std::uint32_t GetLe32(const std::uint8_t* bytes) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}
inline std::uint64_t GetLe64(const std::uint8_t* bytes) {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}
inline double GetLeDouble(const std::uint8_t* bytes) { return std::bit_cast<double>(GetLe64(bytes)); }

}  // namespace opticap::io

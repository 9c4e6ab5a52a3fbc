#pragma once
// CRC-32 as zlib, PNG and Ethernet compute it (polynomial 0x04C11DB7,
// reflected, initial value and final xor 0xFFFFFFFF): the check value of
// "123456789" is 0xCBF43926.

#include <cstdint>
#include <span>

namespace opticap::io {

class Crc32 {
 public:
  void Update(std::span<const std::uint8_t> bytes);
  std::uint32_t Value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

std::uint32_t ComputeCrc32(std::span<const std::uint8_t> bytes);

}  // namespace opticap::io

#pragma once
// SHA-256 (FIPS 180-4) for the C3D reference tests: the reference
// summaries identify all samples of a file by a digest of their text.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace opticap::io::testing {

class Sha256 {
 public:
  Sha256();
  void Update(std::string_view bytes);
  // Lower-case hex digest; the object is spent afterwards.
  std::string HexDigest();

 private:
  void Compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_bytes_ = 0;
};

}  // namespace opticap::io::testing

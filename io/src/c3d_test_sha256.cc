#include "c3d_test_sha256.h"

#include <cstdio>

namespace opticap::io::testing {
namespace {

using Wide = unsigned __int128;

// The first 64 primes.
std::array<std::uint32_t, 64> Primes() {
  std::array<std::uint32_t, 64> primes{};
  std::size_t count = 0;
  for (std::uint32_t n = 2; count < primes.size(); ++n) {
    bool prime = true;
    for (std::uint32_t d = 2; d * d <= n; ++d) {
      if (n % d == 0) {
        prime = false;
        break;
      }
    }
    if (prime) primes[count++] = n;
  }
  return primes;
}

// floor(value^(1/k)) for k = 2 or 3, exactly, by bisection.
Wide IntegerRoot(Wide value, int k) {
  Wide low = 0;
  Wide high = Wide{1} << 40;  // above every root needed here; 2^120 still fits
  while (low < high) {
    const Wide mid = (low + high + 1) / 2;
    const Wide power = k == 2 ? mid * mid : mid * mid * mid;
    if (power <= value) {
      low = mid;
    } else {
      high = mid - 1;
    }
  }
  return low;
}

// The first 32 bits of the fractional part of p^(1/k): floor(root(p *
// 2^(32k))) mod 2^32, the constants FIPS 180-4 defines.
std::uint32_t FractionBits(std::uint32_t p, int k) {
  const Wide scaled = Wide{p} << (32 * k);
  return static_cast<std::uint32_t>(IntegerRoot(scaled, k));
}

const std::array<std::uint32_t, 64>& RoundConstants() {
  static const std::array<std::uint32_t, 64> constants = [] {
    std::array<std::uint32_t, 64> k{};
    const std::array<std::uint32_t, 64> primes = Primes();
    for (std::size_t i = 0; i < 64; ++i) k[i] = FractionBits(primes[i], 3);
    return k;
  }();
  return constants;
}

std::uint32_t RotateRight(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

}  // namespace

Sha256::Sha256() {
  const std::array<std::uint32_t, 64> primes = Primes();
  for (std::size_t i = 0; i < 8; ++i) state_[i] = FractionBits(primes[i], 2);
}

void Sha256::Compress(const std::uint8_t* block) {
  const std::array<std::uint32_t, 64>& k = RoundConstants();
  std::array<std::uint32_t, 64> w{};
  for (int i = 0; i < 16; ++i) {
    w[i] = (std::uint32_t{block[4 * i]} << 24) | (std::uint32_t{block[4 * i + 1]} << 16) |
           (std::uint32_t{block[4 * i + 2]} << 8) | std::uint32_t{block[4 * i + 3]};
  }
  for (int i = 16; i < 64; ++i) {
    const std::uint32_t s0 = RotateRight(w[i - 15], 7) ^ RotateRight(w[i - 15], 18) ^ (w[i - 15] >> 3);
    const std::uint32_t s1 = RotateRight(w[i - 2], 17) ^ RotateRight(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
  std::uint32_t e = state_[4], f = state_[5], g = state_[6], h = state_[7];
  for (int i = 0; i < 64; ++i) {
    const std::uint32_t s1 = RotateRight(e, 6) ^ RotateRight(e, 11) ^ RotateRight(e, 25);
    const std::uint32_t choose = (e & f) ^ (~e & g);
    const std::uint32_t t1 = h + s1 + choose + k[i] + w[i];
    const std::uint32_t s0 = RotateRight(a, 2) ^ RotateRight(a, 13) ^ RotateRight(a, 22);
    const std::uint32_t majority = (a & b) ^ (a & c) ^ (b & c);
    const std::uint32_t t2 = s0 + majority;
    h = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  state_[0] += a;
  state_[1] += b;
  state_[2] += c;
  state_[3] += d;
  state_[4] += e;
  state_[5] += f;
  state_[6] += g;
  state_[7] += h;
}

void Sha256::Update(std::string_view bytes) {
  length_bytes_ += bytes.size();
  for (char c : bytes) {
    buffer_[buffered_++] = static_cast<std::uint8_t>(c);
    if (buffered_ == 64) {
      Compress(buffer_.data());
      buffered_ = 0;
    }
  }
}

std::string Sha256::HexDigest() {
  const std::uint64_t length_bits = length_bytes_ * 8;
  // Padding: 0x80, zeros to 56 bytes mod 64, then the bit length big-endian.
  std::string padding(1, static_cast<char>(0x80));
  const std::size_t used = (buffered_ + 1) % 64;
  padding.append(used <= 56 ? 56 - used : 120 - used, '\0');
  for (int i = 7; i >= 0; --i) padding.push_back(static_cast<char>((length_bits >> (8 * i)) & 0xFF));
  const std::uint64_t length = length_bytes_;
  Update(padding);
  length_bytes_ = length;
  std::string hex;
  char digits[9];
  for (std::uint32_t word : state_) {
    std::snprintf(digits, sizeof(digits), "%08x", word);
    hex += digits;
  }
  return hex;
}

}  // namespace opticap::io::testing

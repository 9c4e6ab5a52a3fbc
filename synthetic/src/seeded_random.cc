#include "opticap/synthetic/seeded_random.h"

#include <cmath>

namespace opticap::synthetic {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014), used to spread a seed over the
// generator's 256-bit state.
std::uint64_t SplitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t RotateLeft(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

SeededRandom::SeededRandom(std::uint64_t seed) : seed_(seed) {
  std::uint64_t x = seed;
  for (std::uint64_t& word : state_) word = SplitMix64(x);
}

SeededRandom SeededRandom::Fork(std::uint64_t stream) const {
  std::uint64_t x = seed_ ^ (0xD1B54A32D192ED03ull * (stream + 1));
  return SeededRandom(SplitMix64(x));
}

// xoshiro256** (Blackman, Vigna 2018).
std::uint64_t SeededRandom::NextU64() {
  const std::uint64_t result = RotateLeft(state_[1] * 5, 7) * 9;
  const std::uint64_t t = state_[1] << 17;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = RotateLeft(state_[3], 45);
  return result;
}

double SeededRandom::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double SeededRandom::Uniform(double low, double high) { return low + (high - low) * Uniform(); }

int SeededRandom::UniformInt(int low, int high) {
  const std::uint64_t span = static_cast<std::uint64_t>(static_cast<std::int64_t>(high) - low) + 1;
  // Rejection keeps every value equally likely.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  std::uint64_t x = NextU64();
  while (x >= limit) x = NextU64();
  return static_cast<int>(static_cast<std::int64_t>(low) + static_cast<std::int64_t>(x % span));
}

double SeededRandom::Normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * 3.14159265358979323846 * u2;
  spare_normal_ = radius * std::sin(angle);
  has_spare_normal_ = true;
  return radius * std::cos(angle);
}

}  // namespace opticap::synthetic

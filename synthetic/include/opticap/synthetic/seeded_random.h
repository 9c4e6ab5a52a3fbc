#pragma once
// The synthetic module's random numbers: a seeded generator passed by
// reference to whatever needs randomness (no global generator). Its output
// is fixed by the seed on every platform and standard library, so a scene
// with a given seed renders the same bytes everywhere (std:: distributions
// differ between library implementations, so they are not used).

#include <cstdint>

namespace opticap::synthetic {

class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed);

  // A generator of its own for a named part of a scene (e.g. one camera's
  // noise), independent of how many numbers this one has drawn.
  SeededRandom Fork(std::uint64_t stream) const;

  std::uint64_t NextU64();            // xoshiro256**
  double Uniform();                   // [0, 1), 53 random bits
  double Uniform(double low, double high);
  int UniformInt(int low, int high);  // [low, high], inclusive
  double Normal();                    // mean 0, standard deviation 1 (Box-Muller)
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  std::uint64_t seed_;
  std::uint64_t state_[4];
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace opticap::synthetic

#include "opticap/synthetic/seeded_random.h"

#include <cmath>

#include <gtest/gtest.h>

namespace opticap::synthetic {
namespace {

TEST(SeededRandom, SameSeedSameNumbers) {
  SeededRandom a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= x != c.NextU64();
  }
  EXPECT_TRUE(differs);
}

TEST(SeededRandom, ForksAreIndependentOfDrawsSoFar) {
  SeededRandom a(7);
  SeededRandom fork_before = a.Fork(3);
  a.NextU64();
  SeededRandom fork_after = a.Fork(3);
  EXPECT_EQ(fork_before.NextU64(), fork_after.NextU64());
  EXPECT_NE(a.Fork(3).NextU64(), a.Fork(4).NextU64());
}

TEST(SeededRandom, DistributionsHaveTheirMoments) {
  SeededRandom random(1);
  constexpr int kCount = 200000;
  double sum = 0.0, sum_squares = 0.0, uniform_sum = 0.0;
  int low = 0, high = 0;
  for (int i = 0; i < kCount; ++i) {
    const double x = random.Normal();
    sum += x;
    sum_squares += x * x;
    const double u = random.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    uniform_sum += u;
    const int k = random.UniformInt(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    low += k == -2;
    high += k == 2;
  }
  EXPECT_NEAR(sum / kCount, 0.0, 0.01);
  EXPECT_NEAR(sum_squares / kCount, 1.0, 0.01);
  EXPECT_NEAR(uniform_sum / kCount, 0.5, 0.005);
  EXPECT_NEAR(low / double(kCount), 0.2, 0.005);
  EXPECT_NEAR(high / double(kCount), 0.2, 0.005);
}

}  // namespace
}  // namespace opticap::synthetic

#include "opticap/synthetic/wand.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

TEST(WandTest, WandsHaveDistinctGaps) {
  for (const Wand& wand : {MakeWand3(), MakeWand5()}) {
    ASSERT_EQ(wand.marker_names.size(), wand.positions_m.size());
    EXPECT_DOUBLE_EQ(wand.Length_m(), 0.5);
    std::set<long> distances_mm;
    for (std::size_t i = 0; i < wand.positions_m.size(); ++i) {
      for (std::size_t j = i + 1; j < wand.positions_m.size(); ++j) {
        EXPECT_GT(wand.positions_m[j], wand.positions_m[i]);
        distances_mm.insert(std::lround(1000.0 * (wand.positions_m[j] - wand.positions_m[i])));
      }
    }
    const std::size_t n = wand.positions_m.size();
    EXPECT_EQ(distances_mm.size(), n * (n - 1) / 2);  // every distance tells its pair
  }
}

class WandWaveTest : public ::testing::TestWithParam<int> {};

TEST_P(WandWaveTest, MarkerDistancesAreExactInEveryFrame) {
  const Wand wand = GetParam() == 5 ? MakeWand5() : MakeWand3();
  SeededRandom random(21);
  const core::MarkerTrajectories wave = WaveWand(wand, WandWaveOptions{}, random);
  ASSERT_EQ(wave.FrameCount(), 1200);
  ASSERT_EQ(wave.MarkerCount(), static_cast<int>(wand.positions_m.size()));
  EXPECT_EQ(wave.RateHz(), 120.0);
  EXPECT_EQ(wave.Names(), wand.marker_names);
  double worst = 0.0;
  for (int f = 0; f < wave.FrameCount(); ++f) {
    for (int i = 0; i < wave.MarkerCount(); ++i) {
      EXPECT_EQ(wave.At(f, i).state, core::SampleState::kMeasured);
      for (int j = i + 1; j < wave.MarkerCount(); ++j) {
        const double distance = (wave.At(f, j).p_in_world - wave.At(f, i).p_in_world).norm();
        const double expected = wand.positions_m[static_cast<std::size_t>(j)] - wand.positions_m[static_cast<std::size_t>(i)];
        worst = std::max(worst, std::abs(distance - expected));
      }
      // Collinear, in order.
      if (i + 2 < wave.MarkerCount()) {
        const Eigen::Vector3d a = wave.At(f, i + 1).p_in_world - wave.At(f, i).p_in_world;
        const Eigen::Vector3d b = wave.At(f, i + 2).p_in_world - wave.At(f, i + 1).p_in_world;
        EXPECT_GT(a.normalized().dot(b.normalized()), 1.0 - 1e-12);
      }
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST_P(WandWaveTest, SweepsTheVolumeInsideItsWalls) {
  const Wand wand = GetParam() == 5 ? MakeWand5() : MakeWand3();
  const WandWaveOptions options;
  for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
    SeededRandom random(seed);
    const core::MarkerTrajectories wave = WaveWand(wand, options, random);
    const Eigen::Vector3d low = options.volume.Min();
    const Eigen::Vector3d cell = options.volume.size_m / 4.0;
    std::set<int> cells;
    for (int f = 0; f < wave.FrameCount(); ++f) {
      for (int m = 0; m < wave.MarkerCount(); ++m) {
        const Eigen::Vector3d& p = wave.At(f, m).p_in_world;
        EXPECT_TRUE(options.volume.Contains(p)) << "frame " << f << " marker " << m;
        EXPECT_GE(p.z(), options.inset_m - 1e-12);
        const Eigen::Vector3d index = ((p - low).array() / cell.array()).floor();
        const int ix = std::clamp(static_cast<int>(index.x()), 0, 3);
        const int iy = std::clamp(static_cast<int>(index.y()), 0, 3);
        const int iz = std::clamp(static_cast<int>(index.z()), 0, 3);
        cells.insert((iz * 4 + iy) * 4 + ix);
      }
    }
    std::printf("[ coverage ] wand%d seed %d: %zu of 64 cells\n", GetParam(), static_cast<int>(seed), cells.size());
    EXPECT_GE(cells.size(), 52u) << "seed " << seed;  // 80 % of the 4 x 4 x 4 cells
  }
}

TEST_P(WandWaveTest, IsSmoothAndPointsEveryWay) {
  const Wand wand = GetParam() == 5 ? MakeWand5() : MakeWand3();
  const WandWaveOptions options;
  SeededRandom random(8);
  const core::MarkerTrajectories wave = WaveWand(wand, options, random);
  const double dt = 1.0 / options.rate_hz;
  double max_speed = 0.0, max_acceleration = 0.0;
  for (int f = 1; f + 1 < wave.FrameCount(); ++f) {
    for (int m = 0; m < wave.MarkerCount(); ++m) {
      const Eigen::Vector3d& before = wave.At(f - 1, m).p_in_world;
      const Eigen::Vector3d& here = wave.At(f, m).p_in_world;
      const Eigen::Vector3d& after = wave.At(f + 1, m).p_in_world;
      max_speed = std::max(max_speed, (after - before).norm() / (2.0 * dt));
      max_acceleration = std::max(max_acceleration, (after - 2.0 * here + before).norm() / (dt * dt));
    }
  }
  std::printf("[ smoothness ] wand%d: marker speed up to %.2f m/s, acceleration up to %.1f m/s^2\n", GetParam(),
              max_speed, max_acceleration);
  EXPECT_LT(max_speed, 8.0);
  EXPECT_LT(max_acceleration, 80.0);

  // The axis (first to last marker) points within 30° of each of the six
  // axis directions at some frame.
  const int last = wave.MarkerCount() - 1;
  bool seen[6] = {};
  for (int f = 0; f < wave.FrameCount(); ++f) {
    const Eigen::Vector3d axis = (wave.At(f, last).p_in_world - wave.At(f, 0).p_in_world).normalized();
    for (int d = 0; d < 3; ++d) {
      if (axis[d] > std::cos(30.0 * 3.14159265358979 / 180.0)) seen[2 * d] = true;
      if (-axis[d] > std::cos(30.0 * 3.14159265358979 / 180.0)) seen[2 * d + 1] = true;
    }
  }
  for (int d = 0; d < 6; ++d) EXPECT_TRUE(seen[d]) << "direction " << d;
}

INSTANTIATE_TEST_SUITE_P(Wands, WandWaveTest, ::testing::Values(3, 5));

TEST(WandWaveOptionsTest, SameSeedSameWaveAndChecks) {
  SeededRandom a(4), b(4), c(5);
  const core::MarkerTrajectories first = WaveWand(MakeWand3(), WandWaveOptions{}, a);
  const core::MarkerTrajectories second = WaveWand(MakeWand3(), WandWaveOptions{}, b);
  const core::MarkerTrajectories other = WaveWand(MakeWand3(), WandWaveOptions{}, c);
  EXPECT_EQ(first.At(600, 1).p_in_world, second.At(600, 1).p_in_world);
  EXPECT_NE(first.At(600, 1).p_in_world, other.At(600, 1).p_in_world);

  WandWaveOptions options;
  options.frame_count = 1;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.rate_hz = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.volume.size_m = {0.4, 4.0, 2.5};
  EXPECT_THROW(options.Check(), core::Error);
  Wand empty;
  EXPECT_THROW(WaveWand(empty, WandWaveOptions{}, a), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic

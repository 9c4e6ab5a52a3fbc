#include "opticap/synthetic/ghosts.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

constexpr core::ImageSize kSize{1280, 1024};

bool SameSpots(const std::vector<GhostSpot>& a, const std::vector<GhostSpot>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].centre_px != b[i].centre_px || a[i].radius_px != b[i].radius_px || a[i].level != b[i].level) return false;
  }
  return true;
}

TEST(Ghosts, SpotsAreAFunctionOfSeedCameraAndFrame) {
  const GhostOptions options;
  const std::vector<GhostSpot> spots = GhostSpotsAt(options, 3, kSize, 100, 42);
  ASSERT_EQ(spots.size(), 3u);
  EXPECT_TRUE(SameSpots(spots, GhostSpotsAt(options, 3, kSize, 100, 42)));
  EXPECT_FALSE(SameSpots(spots, GhostSpotsAt(options, 3, kSize, 100, 43)));
  EXPECT_FALSE(SameSpots(spots, GhostSpotsAt(options, 4, kSize, 100, 42)));
  GhostOptions none = options;
  none.enabled = false;
  EXPECT_TRUE(GhostSpotsAt(none, 3, kSize, 100, 42).empty());
  GhostOptions many = options;
  many.static_per_camera = 5;
  many.moving_per_camera = 4;
  EXPECT_EQ(GhostSpotsAt(many, 0, kSize, 0, 1).size(), 9u);
}

TEST(Ghosts, StaticSpotsStayAndMovingSpotsMoveSmoothlyInsideTheImage) {
  GhostOptions options;
  options.static_per_camera = 3;
  options.moving_per_camera = 3;
  const std::vector<GhostSpot> first = GhostSpotsAt(options, 1, kSize, 0, 7);
  std::vector<GhostSpot> previous = first;
  double largest_step = 0.0, largest_travel = 0.0;
  for (std::int64_t frame = 1; frame <= 3000; ++frame) {
    const std::vector<GhostSpot> spots = GhostSpotsAt(options, 1, kSize, frame, 7);
    for (int i = 0; i < 6; ++i) {
      const GhostSpot& spot = spots[i];
      ASSERT_GE(spot.centre_px.x() - spot.radius_px, 1.5);
      ASSERT_GE(spot.centre_px.y() - spot.radius_px, 1.5);
      ASSERT_LE(spot.centre_px.x() + spot.radius_px, kSize.width_px - 2.5);
      ASSERT_LE(spot.centre_px.y() + spot.radius_px, kSize.height_px - 2.5);
      ASSERT_GE(spot.radius_px, options.radius_px_min);
      ASSERT_LE(spot.radius_px, options.radius_px_max);
      ASSERT_LE(spot.level, options.level);
      EXPECT_EQ(spot.radius_px, first[i].radius_px);
      if (i < 3) {
        ASSERT_EQ(spot.centre_px, first[i].centre_px);
      } else {
        largest_step = std::max(largest_step, (spot.centre_px - previous[i].centre_px).norm());
        largest_travel = std::max(largest_travel, (spot.centre_px - first[i].centre_px).norm());
      }
    }
    previous = spots;
  }
  EXPECT_LT(largest_step, 15.0);
  EXPECT_GT(largest_travel, 100.0);
}

TEST(Ghosts, DrawnSpotIsADiscCentredOnItsCentre) {
  ImagingOptions options;
  options.noise = false;
  options.format = core::PixelFormat::kMono16;
  core::Image image(kSize, options.format);
  const int background = 1000;
  for (int y = 0; y < kSize.height_px; ++y) std::fill(image.Row16(y).begin(), image.Row16(y).end(), background);
  const GhostSpot spots[] = {{Eigen::Vector2d(300.3, 200.8), 3.0, 0.5}, {Eigen::Vector2d(900.6, 700.1), 2.0, 3.0}};
  DrawSpots(spots, options, image);
  for (const GhostSpot& spot : spots) {
    double weight = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (int y = static_cast<int>(spot.centre_px.y()) - 8; y <= static_cast<int>(spot.centre_px.y()) + 8; ++y) {
      for (int x = static_cast<int>(spot.centre_px.x()) - 8; x <= static_cast<int>(spot.centre_px.x()) + 8; ++x) {
        const double w = image.At(x, y) - background;
        weight += w;
        moment += w * Eigen::Vector2d(x, y);
      }
    }
    EXPECT_LT((moment / weight - spot.centre_px).norm(), 0.02);
    const int centre = image.At(static_cast<int>(std::lround(spot.centre_px.x())),
                                static_cast<int>(std::lround(spot.centre_px.y())));
    EXPECT_NEAR(centre, std::min(65535.0, background + spot.level * 65535), 0.01 * 65535);
    if (spot.level <= 1.0) {
      EXPECT_NEAR(weight / (spot.level * 65535), 3.14159265 * spot.radius_px * spot.radius_px, 0.2);
    }
  }
  // Far from the spots, nothing changed.
  EXPECT_EQ(image.At(600, 500), background);
}

TEST(Ghosts, OptionsAreChecked) {
  GhostOptions options;
  EXPECT_NO_THROW(options.Check());
  options.radius_px_min = 5.0;
  options.radius_px_max = 2.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = GhostOptions();
  options.static_per_camera = -1;
  EXPECT_THROW(GhostSpotsAt(options, 0, kSize, 0, 1), core::Error);
  ImagingOptions imaging;
  core::Image empty;
  EXPECT_THROW(DrawSpots({}, imaging, empty), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic

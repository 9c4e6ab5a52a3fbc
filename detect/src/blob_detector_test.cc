#include "opticap/detect/blob_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/core/image.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/marker_imaging.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/scene.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject.h"
#include "opticap/synthetic/subject_pose.h"
#include "opticap/synthetic/visibility.h"

namespace opticap::detect {
namespace {

using core::Centroid;
using core::Image;
using core::PixelFormat;

// ---------------------------------------------------------------------------
// Hand-made images.

// Adds a disc of radius r at (cx, cy) at `level` grey levels, each pixel
// covered by the share of its area inside (16 × 16 point samples).
void AddDisc(Image& image, double cx, double cy, double r, double level) {
  const int max_grey = core::MaxGreyLevel(image.Format());
  for (int y = std::max(0, static_cast<int>(cy - r - 1)); y <= std::min(image.Height() - 1, static_cast<int>(cy + r + 1)); ++y) {
    for (int x = std::max(0, static_cast<int>(cx - r - 1)); x <= std::min(image.Width() - 1, static_cast<int>(cx + r + 1)); ++x) {
      int inside = 0;
      for (int j = 0; j < 16; ++j) {
        for (int i = 0; i < 16; ++i) {
          const double dx = x - 0.5 + (i + 0.5) / 16.0 - cx;
          const double dy = y - 0.5 + (j + 0.5) / 16.0 - cy;
          if (dx * dx + dy * dy < r * r) ++inside;
        }
      }
      const int value = std::min(max_grey, image.At(x, y) + static_cast<int>(std::lround(level * inside / 256.0)));
      if (image.Format() == PixelFormat::kMono8) {
        image.Row8(y)[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(value);
      } else {
        image.Row16(y)[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(value);
      }
    }
  }
}

void SetPixel(Image& image, int x, int y, int value) {
  if (image.Format() == PixelFormat::kMono8) {
    image.Row8(y)[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(value);
  } else {
    image.Row16(y)[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(value);
  }
}

// A Gaussian spot of standard deviation sigma at (cx, cy) on a flat dark
// level, sampled at pixel centres.
Image GaussianImage(PixelFormat format, int width, int height, double cx, double cy, double sigma, double peak,
                    double dark) {
  Image image({width, height}, format);
  const int max_grey = core::MaxGreyLevel(format);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      const double value = max_grey * (dark + peak * std::exp(-0.5 * r2 / (sigma * sigma)));
      SetPixel(image, x, y, static_cast<int>(std::lround(std::min<double>(max_grey, value))));
    }
  }
  return image;
}

TEST(BlobDetector, GaussianBlobAtSubPixelPosition) {
  for (const PixelFormat format : {PixelFormat::kMono8, PixelFormat::kMono16}) {
    for (const double cx : {20.0, 20.25, 20.5, 20.8}) {
      const double cy = 17.37;
      const Image image = GaussianImage(format, 40, 36, cx, cy, 1.2, 0.6, 0.02);
      BlobDetectorOptions options;
      BlobDetectionStats stats;
      const std::vector<Centroid> blobs = DetectBlobs(image, options, &stats);
      ASSERT_EQ(blobs.size(), 1u);
      EXPECT_EQ(stats.components, 1);
      EXPECT_NEAR(blobs[0].position_px.x(), cx, 0.015) << "mono16 " << (format == PixelFormat::kMono16);
      EXPECT_NEAR(blobs[0].position_px.y(), cy, 0.015);
      EXPECT_GT(blobs[0].roundness, 0.97);
      EXPECT_FALSE(blobs[0].merged);
      // Intensity: the spot's volume 2π σ² · peak (ring 1 holds most of the skirt).
      const double volume = 2.0 * std::numbers::pi * 1.2 * 1.2 * 0.6 * core::MaxGreyLevel(format);
      EXPECT_NEAR(blobs[0].intensity, volume, 0.1 * volume);
    }
  }
}

TEST(BlobDetector, RingReducesTheBiasOfAFaintSkirt) {
  // A wide, faint spot: the skirt below the threshold pulls the centroid
  // towards the spot's centre; leaving it out biases towards the pixel grid.
  const double cx = 20.3;
  const double cy = 15.6;
  const Image image = GaussianImage(PixelFormat::kMono16, 40, 32, cx, cy, 1.0, 0.3, 0.02);
  BlobDetectorOptions options;
  double error[3];
  for (int ring = 0; ring < 3; ++ring) {
    options.ring_px = ring;
    const std::vector<Centroid> blobs = DetectBlobs(image, options);
    ASSERT_EQ(blobs.size(), 1u);
    error[ring] = (blobs[0].position_px - Eigen::Vector2d(cx, cy)).norm();
  }
  EXPECT_LT(error[1], error[0]);
  EXPECT_LT(error[2], 0.005);
}

TEST(BlobDetector, EmptyAndBlackImages) {
  EXPECT_TRUE(DetectBlobs(Image(), {}).empty());
  BlobDetectionStats stats;
  stats.components = 7;
  EXPECT_TRUE(DetectBlobs(Image({64, 48}, PixelFormat::kMono8), {}, &stats).empty());
  EXPECT_EQ(stats.components, 0);
  EXPECT_TRUE(DetectBlobs(Image({1, 1}, PixelFormat::kMono16), {}).empty());
}

TEST(BlobDetector, AllWhiteImageIsOneRejectedComponent) {
  for (const PixelFormat format : {PixelFormat::kMono8, PixelFormat::kMono16}) {
    Image image({1280, 1024}, format);
    for (int y = 0; y < image.Height(); ++y) {
      for (int x = 0; x < image.Width(); ++x) SetPixel(image, x, y, core::MaxGreyLevel(format));
    }
    BlobDetectionStats stats;
    EXPECT_TRUE(DetectBlobs(image, {}, &stats).empty());
    EXPECT_EQ(stats.components, 1);
    EXPECT_EQ(stats.too_large, 1);
    BlobDetectorOptions local;
    local.threshold_mode = ThresholdMode::kLocalBackground;
    EXPECT_TRUE(DetectBlobs(image, local, &stats).empty());  // background = white: nothing above it
  }
}

TEST(BlobDetector, OnePixelBlobIsTooSmallUnlessAllowed) {
  Image image({32, 32}, PixelFormat::kMono8);
  SetPixel(image, 10, 12, 200);
  BlobDetectionStats stats;
  EXPECT_TRUE(DetectBlobs(image, {}, &stats).empty());
  EXPECT_EQ(stats.components, 1);
  EXPECT_EQ(stats.too_small, 1);
  BlobDetectorOptions options;
  options.min_diameter_px = 0.0;
  const std::vector<Centroid> blobs = DetectBlobs(image, options);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_DOUBLE_EQ(blobs[0].position_px.x(), 10.0);
  EXPECT_DOUBLE_EQ(blobs[0].position_px.y(), 12.0);
  EXPECT_NEAR(blobs[0].diameter_px, 2.0 / std::sqrt(std::numbers::pi), 1e-12);
  EXPECT_DOUBLE_EQ(blobs[0].intensity, 200.0);
}

TEST(BlobDetector, BlobsTouchingTheBorder) {
  Image image({40, 30}, PixelFormat::kMono8);
  AddDisc(image, 0.0, 0.0, 3.0, 200);      // top-left corner: a quarter disc
  AddDisc(image, 39.0, 15.0, 3.0, 200);    // right edge: half a disc
  AddDisc(image, 20.0, 29.0, 3.0, 200);    // bottom edge
  const std::vector<Centroid> blobs = DetectBlobs(image, {});
  ASSERT_EQ(blobs.size(), 3u);
  // Raster order of the first pixel: corner, right edge, bottom edge.
  EXPECT_LT(blobs[0].position_px.norm(), 2.0);
  EXPECT_GT(blobs[0].position_px.x(), 0.5);  // only the part inside the image
  EXPECT_NEAR(blobs[1].position_px.y(), 15.0, 1e-9);
  EXPECT_LT(blobs[1].position_px.x(), 39.0);
  EXPECT_NEAR(blobs[2].position_px.x(), 20.0, 1e-9);
  EXPECT_LT(blobs[2].position_px.y(), 29.0);
}

TEST(BlobDetector, HugeBlobIsRejected) {
  Image image({200, 200}, PixelFormat::kMono8);
  AddDisc(image, 100.0, 100.0, 40.0, 220);  // 80 px across > 50
  AddDisc(image, 20.0, 20.0, 3.0, 220);
  BlobDetectionStats stats;
  const std::vector<Centroid> blobs = DetectBlobs(image, {}, &stats);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].position_px.x(), 20.0, 0.01);
  EXPECT_EQ(stats.too_large, 1);
}

TEST(BlobDetector, ElongatedBlobIsRejected) {
  Image image({80, 40}, PixelFormat::kMono8);
  for (int i = 0; i <= 30; ++i) AddDisc(image, 20.0 + i, 20.0 + 0.3 * i, 1.5, 0.0);
  // A bar 30 px long and 3 px wide along a slant.
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 80; ++x) {
      const double t = ((x - 20.0) + 0.3 * (y - 20.0)) / std::sqrt(1.09);
      const double d = std::abs(-(x - 20.0) * 0.3 + (y - 20.0)) / std::sqrt(1.09);
      if (t >= 0.0 && t <= 30.0 && d <= 1.5) SetPixel(image, x, y, 180);
    }
  }
  BlobDetectionStats stats;
  EXPECT_TRUE(DetectBlobs(image, {}, &stats).empty());
  EXPECT_EQ(stats.components, 1);
  EXPECT_EQ(stats.not_round, 1);
  BlobDetectorOptions loose;
  loose.min_roundness = 0.0;
  const std::vector<Centroid> blobs = DetectBlobs(image, loose);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_LT(blobs[0].roundness, 0.2);
}

TEST(BlobDetector, TwoTouchingDiscsAreSplitOrFlagged) {
  for (const double gap : {0.0, -0.6}) {  // touching, and overlapping by 0.6 px
    Image image({60, 40}, PixelFormat::kMono8);
    const double r = 3.5;
    const Eigen::Vector2d a(24.3, 20.2);
    const Eigen::Vector2d b = a + (2.0 * r + gap) * Eigen::Vector2d(0.8, 0.6);
    AddDisc(image, a.x(), a.y(), r, 200);
    AddDisc(image, b.x(), b.y(), r, 200);
    for (int y = 0; y < image.Height(); ++y) {
      for (int x = 0; x < image.Width(); ++x) SetPixel(image, x, y, std::min(200, image.At(x, y)));
    }
    BlobDetectionStats stats;
    const std::vector<Centroid> split = DetectBlobs(image, {}, &stats);
    EXPECT_EQ(stats.components, 1);
    EXPECT_EQ(stats.split, 1);
    ASSERT_EQ(split.size(), 2u);
    EXPECT_TRUE(split[0].merged);
    EXPECT_TRUE(split[1].merged);
    EXPECT_LT((split[0].position_px - a).norm(), 0.3) << "gap " << gap;
    EXPECT_LT((split[1].position_px - b).norm(), 0.3) << "gap " << gap;
    BlobDetectorOptions options;
    options.split_merged = false;
    const std::vector<Centroid> flagged = DetectBlobs(image, options, &stats);
    ASSERT_EQ(flagged.size(), 1u);
    EXPECT_TRUE(flagged[0].merged);
    EXPECT_EQ(stats.merged, 1);
    EXPECT_LT((flagged[0].position_px - 0.5 * (a + b)).norm(), 0.05);
  }
}

TEST(BlobDetector, Mono16MatchesMono8) {
  Image image8({64, 48}, PixelFormat::kMono8);
  Image image16({64, 48}, PixelFormat::kMono16);
  AddDisc(image8, 30.4, 22.7, 4.0, 180);
  AddDisc(image16, 30.4, 22.7, 4.0, 180 * 257);
  const std::vector<Centroid> blobs8 = DetectBlobs(image8, {});
  const std::vector<Centroid> blobs16 = DetectBlobs(image16, {});
  ASSERT_EQ(blobs8.size(), 1u);
  ASSERT_EQ(blobs16.size(), 1u);
  EXPECT_NEAR(blobs8[0].position_px.x(), 30.4, 0.01);
  EXPECT_NEAR(blobs16[0].position_px.x(), 30.4, 0.01);
  EXPECT_NEAR(blobs16[0].position_px.y(), 22.7, 0.01);
  EXPECT_NEAR(blobs16[0].diameter_px, blobs8[0].diameter_px, 1e-12);
  EXPECT_NEAR(blobs16[0].intensity / 257.0, blobs8[0].intensity, 0.01 * blobs8[0].intensity);
}

TEST(BlobDetector, RasterOrderOfFirstPixel) {
  Image image({100, 100}, PixelFormat::kMono8);
  AddDisc(image, 80.0, 10.0, 3.0, 200);
  AddDisc(image, 10.0, 12.0, 5.0, 200);  // its first row is above the first disc's
  AddDisc(image, 50.0, 60.0, 3.0, 200);
  const std::vector<Centroid> blobs = DetectBlobs(image, {});
  ASSERT_EQ(blobs.size(), 3u);
  EXPECT_NEAR(blobs[0].position_px.x(), 10.0, 0.01);
  EXPECT_NEAR(blobs[1].position_px.x(), 80.0, 0.01);
  EXPECT_NEAR(blobs[2].position_px.x(), 50.0, 0.01);
}

TEST(BlobDetector, LocalBackgroundFollowsAGradient) {
  // A background rising from 0.02 to 0.5 of full scale across the image; a
  // fixed threshold sees one huge blob, the local one sees the spots.
  Image image({256, 64}, PixelFormat::kMono16);
  const int max_grey = core::MaxGreyLevel(PixelFormat::kMono16);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 256; ++x) SetPixel(image, x, y, static_cast<int>(max_grey * (0.02 + 0.48 * x / 255.0)));
  }
  const std::vector<double> xs = {30.3, 100.6, 170.2, 230.5};
  for (const double x : xs) AddDisc(image, x, 31.4, 3.0, 0.3 * max_grey);
  BlobDetectorOptions options;
  options.threshold_mode = ThresholdMode::kLocalBackground;
  options.background_tile_px = 16;
  const std::vector<Centroid> blobs = DetectBlobs(image, options);
  ASSERT_EQ(blobs.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    // The gradient under the spot (0.0019 of full scale per px) tilts it a little.
    EXPECT_NEAR(blobs[i].position_px.x(), xs[i], 0.1);
    EXPECT_NEAR(blobs[i].position_px.y(), 31.4, 0.05);
  }
}

TEST(BlobDetector, OptionsAreChecked) {
  BlobDetectorOptions options;
  options.Check();
  options.threshold = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.ring_px = -1;
  EXPECT_THROW(DetectBlobs(Image({4, 4}, PixelFormat::kMono8), options), core::Error);
  options = {};
  options.max_diameter_px = 1.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.min_roundness = 1.5;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.threshold_mode = ThresholdMode::kLocalBackground;
  options.background_tile_px = 2;
  EXPECT_THROW(options.Check(), core::Error);
}

// ---------------------------------------------------------------------------
// Accuracy on the synthetic walk.

// The default walk posed at every frame, and its rig.
struct WalkTake {
  synthetic::Scene scene = synthetic::BuiltInScene("walk");
  core::Rig rig = synthetic::SceneRig(scene);
  std::vector<synthetic::PosedSubject> frames;

  WalkTake() {
    const synthetic::Subject subject = synthetic::MakeCmu41Subject(scene.subject);
    const core::Motion motion = synthetic::MakeProceduralMotion(subject, scene.motion.procedural);
    for (const core::Pose& pose : motion.frames) frames.push_back(synthetic::PoseSubject(subject, pose));
  }
};

const WalkTake& Take() {
  static const WalkTake take;
  return take;
}

struct AccuracyReport {
  std::vector<double> errors_small_px;  // markers under 4 px across
  std::vector<double> errors_large_px;  // 4 px and more
  int isolated = 0;
  int missed = 0;
  int ghosts_isolated = 0;
  int ghosts_found = 0;
  int blobs = 0;
  double min_diameter_px = std::numeric_limits<double>::infinity();
  double max_diameter_px = 0.0;

  static double Rms(const std::vector<double>& errors) {
    double sum = 0.0;
    for (const double e : errors) sum += e * e;
    return errors.empty() ? 0.0 : std::sqrt(sum / errors.size());
  }
  double RmsAll() const {
    std::vector<double> all = errors_small_px;
    all.insert(all.end(), errors_large_px.begin(), errors_large_px.end());
    return Rms(all);
  }
};

// Renders every `frame_step`-th frame of the walk in every camera with
// `imaging`, detects the blobs, and scores the isolated visible markers
// (nothing else drawn within 3 px of their image) against
// SphereImageCentroidPx, and the isolated ghosts against their centres.
AccuracyReport MeasureWalk(const synthetic::ImagingOptions& imaging, const BlobDetectorOptions& options,
                           int frame_step, double radius_m) {
  const WalkTake& take = Take();
  const synthetic::Scene& scene = take.scene;
  constexpr double kIsolation_px = 3.0;
  constexpr double kMatch_px = 1.0;
  AccuracyReport report;
  synthetic::SeededRandom random(scene.seed);
  Image image;
  for (std::size_t frame = 0; frame < take.frames.size(); frame += static_cast<std::size_t>(frame_step)) {
    for (std::size_t c = 0; c < take.rig.cameras.size(); ++c) {
      const core::Camera& camera = take.rig.cameras[c];
      std::vector<synthetic::MarkerSphere> spheres;
      for (const Eigen::Vector3d& p : take.frames[frame].markers_in_world) spheres.push_back({p, radius_m, 1.0});
      const std::vector<synthetic::MarkerVisibility> visibility =
          synthetic::ComputeVisibility(camera, spheres, take.frames[frame].capsules_in_world, scene.visibility);
      std::unique_ptr<bool[]> visible(new bool[spheres.size()]);
      std::vector<Eigen::Vector2d> centre_px;
      std::vector<double> diameter_px;
      std::vector<std::size_t> drawn;
      for (std::size_t i = 0; i < spheres.size(); ++i) {
        visible[i] = visibility[i] == synthetic::MarkerVisibility::kVisible;
        if (!visible[i]) continue;
        drawn.push_back(i);
        centre_px.push_back(synthetic::SphereImageCentroidPx(camera, spheres[i]));
        diameter_px.push_back(synthetic::SphereImageDiameterPx(camera, spheres[i]));
      }
      synthetic::RenderMarkerImage(camera, spheres, std::span<const bool>(visible.get(), spheres.size()), imaging,
                                   random, image);
      const std::vector<synthetic::GhostSpot> ghosts = synthetic::GhostSpotsAt(
          scene.ghosts, static_cast<int>(c), camera.image_size, static_cast<std::int64_t>(frame), scene.seed);
      synthetic::DrawSpots(ghosts, imaging, image);
      synthetic::ApplyCameraThreshold(imaging, image);
      const std::vector<Centroid> blobs = DetectBlobs(image, options);
      report.blobs += static_cast<int>(blobs.size());
      // Everything drawn: markers, then ghosts, as (centre, radius).
      std::vector<Eigen::Vector2d> spot_px = centre_px;
      std::vector<double> spot_radius_px;
      for (const double d : diameter_px) spot_radius_px.push_back(0.5 * d);
      for (const synthetic::GhostSpot& ghost : ghosts) {
        spot_px.push_back(ghost.centre_px);
        spot_radius_px.push_back(ghost.radius_px);
      }
      auto isolated = [&](std::size_t s) {
        for (std::size_t t = 0; t < spot_px.size(); ++t) {
          if (t != s && (spot_px[t] - spot_px[s]).norm() < spot_radius_px[t] + spot_radius_px[s] + kIsolation_px) {
            return false;
          }
        }
        return true;
      };
      auto nearest = [&](const Eigen::Vector2d& p) {
        double best = std::numeric_limits<double>::infinity();
        for (const Centroid& blob : blobs) best = std::min(best, (blob.position_px - p).norm());
        return best;
      };
      for (std::size_t s = 0; s < spot_px.size(); ++s) {
        if (!isolated(s)) continue;
        const double error = nearest(spot_px[s]);
        if (s < centre_px.size()) {
          ++report.isolated;
          if (error > kMatch_px) {
            ++report.missed;
            continue;
          }
          report.min_diameter_px = std::min(report.min_diameter_px, diameter_px[s]);
          report.max_diameter_px = std::max(report.max_diameter_px, diameter_px[s]);
          (diameter_px[s] >= 4.0 ? report.errors_large_px : report.errors_small_px).push_back(error);
        } else {
          ++report.ghosts_isolated;
          if (error <= kMatch_px) ++report.ghosts_found;
        }
      }
    }
  }
  return report;
}

void Print(const char* name, const AccuracyReport& r) {
  std::printf("accuracy %-34s markers %5d (%4.2f-%4.2f px) missed %d | RMS all %.4f px, <4 px %.4f (%zu), >=4 px %.4f (%zu) | ghosts %d/%d\n",
              name, r.isolated, r.min_diameter_px, r.max_diameter_px, r.missed, r.RmsAll(),
              AccuracyReport::Rms(r.errors_small_px), r.errors_small_px.size(),
              AccuracyReport::Rms(r.errors_large_px), r.errors_large_px.size(), r.ghosts_found, r.ghosts_isolated);
}

// Every 6th frame of the 240, all 8 cameras: 320 images per case.
constexpr int kFrameStep = 6;

TEST(BlobDetectorWalk, DefaultWalkMeetsTheGoals) {
  const synthetic::Scene& scene = Take().scene;
  const BlobDetectorOptions options;
  const AccuracyReport report = MeasureWalk(scene.imaging, options, kFrameStep, 0.5 * scene.marker_diameter_m);
  Print("walk default (mono8, noise, cam thr)", report);
  EXPECT_GT(report.isolated, 5000);
  EXPECT_EQ(report.missed, 0);
  EXPECT_LE(report.RmsAll(), 0.05);
  EXPECT_GT(report.errors_large_px.size(), 50u);
  EXPECT_LE(AccuracyReport::Rms(report.errors_large_px), 0.05);
  EXPECT_EQ(report.ghosts_found, report.ghosts_isolated);
  EXPECT_GT(report.ghosts_isolated, 500);
}

TEST(BlobDetectorWalk, LargerMarkersMeetTheGoals) {
  // 25 mm markers on the same walk: 4.6–8.8 px across.
  const synthetic::Scene& scene = Take().scene;
  const AccuracyReport report = MeasureWalk(scene.imaging, {}, 2 * kFrameStep, 0.0125);
  Print("walk 25 mm markers (mono8, noise)", report);
  EXPECT_EQ(report.missed, 0);
  EXPECT_GT(report.errors_large_px.size(), 1000u);
  EXPECT_LE(AccuracyReport::Rms(report.errors_large_px), 0.05);
}

TEST(BlobDetectorWalk, AccuracyAcrossFormatsNoiseAndThreshold) {
  const synthetic::Scene& scene = Take().scene;
  for (const PixelFormat format : {PixelFormat::kMono8, PixelFormat::kMono16}) {
    for (const bool noise : {true, false}) {
      for (const bool camera_threshold : {true, false}) {
        synthetic::ImagingOptions imaging = scene.imaging;
        imaging.format = format;
        imaging.noise = noise;
        if (!camera_threshold) imaging.camera_threshold = 0.0;
        for (const bool known_dark : {false, true}) {
          BlobDetectorOptions options;
          if (known_dark) options.background_level = imaging.background_level;
          char name[96];
          std::snprintf(name, sizeof(name), "%s %s %s %s", format == PixelFormat::kMono8 ? "mono8" : "mono16",
                        noise ? "noise" : "clean", camera_threshold ? "cam-thr" : "raw",
                        known_dark ? "dark=0.02" : "dark=est");
          const AccuracyReport report = MeasureWalk(imaging, options, 4 * kFrameStep, 0.5 * scene.marker_diameter_m);
          Print(name, report);
          EXPECT_EQ(report.missed, 0) << name;
          EXPECT_LE(report.RmsAll(), 0.06) << name;
          EXPECT_EQ(report.ghosts_found, report.ghosts_isolated) << name;
        }
      }
    }
  }
}

}  // namespace
}  // namespace opticap::detect

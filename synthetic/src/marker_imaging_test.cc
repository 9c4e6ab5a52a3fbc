#include "opticap/synthetic/marker_imaging.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::Camera TestCamera(bool distorted) {
  core::Camera camera;
  camera.name = "test";
  camera.image_size = {1280, 1024};
  camera.intrinsics.fx_px = 1000.0;
  camera.intrinsics.fy_px = 1001.5;
  camera.intrinsics.cx_px = 652.3;
  camera.intrinsics.cy_px = 500.7;
  if (distorted) {
    camera.distortion.k1 = -0.08;
    camera.distortion.k2 = 0.01;
    camera.distortion.p1 = 5e-4;
    camera.distortion.p2 = -4e-4;
  }
  // Looking along world +y from 1 m up, so the world-to-camera transform is
  // not trivial.
  camera.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()));
  camera.cam_from_world.translation = camera.cam_from_world.rotation * Eigen::Vector3d(-0.3, 0.0, -1.0);
  return camera;
}

// The marker whose centre projects to `pixel`, at `distance_m` from the camera.
MarkerSphere MarkerAt(const core::Camera& camera, const Eigen::Vector2d& pixel, double distance_m,
                      double radius_m) {
  const Eigen::Vector3d ray = camera.RayInCamera(pixel).normalized();
  MarkerSphere marker;
  marker.p_in_world = camera.cam_from_world.Inverse() * (distance_m * ray);
  marker.radius_m = radius_m;
  return marker;
}

struct Blob {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double weight = 0.0;   // sum of (level - background)
  int max_level = 0;
};

// Intensity-weighted centroid of the pixels within `radius_px` of `around`,
// weights (level - background).
Blob MeasureBlob(const core::Image& image, const Eigen::Vector2d& around, double radius_px, int background) {
  Blob blob;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  const int x0 = std::max(0, static_cast<int>(std::floor(around.x() - radius_px)));
  const int x1 = std::min(image.Width() - 1, static_cast<int>(std::ceil(around.x() + radius_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor(around.y() - radius_px)));
  const int y1 = std::min(image.Height() - 1, static_cast<int>(std::ceil(around.y() + radius_px)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double w = image.At(x, y) - background;
      blob.weight += w;
      moment += w * Eigen::Vector2d(x, y);
      blob.max_level = std::max(blob.max_level, image.At(x, y));
    }
  }
  blob.centroid_px = moment / blob.weight;
  return blob;
}

ImagingOptions NoiseFree(core::PixelFormat format = core::PixelFormat::kMono8) {
  ImagingOptions options;
  options.noise = false;
  options.format = format;
  return options;
}

int BackgroundLevel(const ImagingOptions& options) {
  return static_cast<int>(std::lround(options.background_level * core::MaxGreyLevel(options.format)));
}

enum class Brightness {
  kUnsaturated,  // plateau 0.8 at every distance
  kDefault,      // distance falloff: markers nearer than 3.6 m saturate
  kHot,          // exposure 6: every marker saturates
};

struct AccuracyCase {
  bool distorted;
  core::PixelFormat format;
  Brightness brightness;
};

std::string Describe(const AccuracyCase& c) {
  std::string text = c.distorted ? "distorted" : "pinhole";
  text += c.format == core::PixelFormat::kMono8 ? ", Mono8" : ", Mono16";
  text += c.brightness == Brightness::kUnsaturated ? ", unsaturated"
          : c.brightness == Brightness::kDefault   ? ", default falloff"
                                                   : ", hot (exposure 6)";
  return text;
}

// Max |measured centroid - SphereImageCentroidPx| over positions across the
// image (corners included), distances 2-8 m and two marker sizes (1.8 to
// 14 px across).
double MaxCentroidError(const AccuracyCase& c) {
  const core::Camera camera = TestCamera(c.distorted);
  ImagingOptions options = NoiseFree(c.format);
  if (c.brightness == Brightness::kUnsaturated) options.distance_falloff = false;
  if (c.brightness == Brightness::kHot) options.exposure = 6.0;
  const int background = BackgroundLevel(options);
  SeededRandom random(1);
  core::Image image;
  double max_error = 0.0;
  const std::vector<double> xs = {12.0, 150.3, 420.7, 652.3, 901.1, 1267.0};
  const std::vector<double> ys = {12.0, 260.4, 500.7, 777.2, 1011.0};
  for (const double radius_m : {0.007, 0.0095}) {
    for (const double distance_m : {2.0, 3.3, 5.0, 8.0}) {
      for (const double x : xs) {
        for (const double y : ys) {
          const MarkerSphere marker = MarkerAt(camera, {x, y}, distance_m, radius_m);
          RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
          const Eigen::Vector2d truth = SphereImageCentroidPx(camera, marker);
          const double diameter = SphereImageDiameterPx(camera, marker);
          const Blob blob = MeasureBlob(image, truth, 0.5 * diameter + 4.0, background);
          max_error = std::max(max_error, (blob.centroid_px - truth).norm());
        }
      }
    }
  }
  return max_error;
}

TEST(MarkerImaging, CentroidMatchesSphereImageCentroid) {
  for (const bool distorted : {false, true}) {
    for (const core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
      for (const Brightness brightness : {Brightness::kUnsaturated, Brightness::kDefault, Brightness::kHot}) {
        const AccuracyCase c{distorted, format, brightness};
        const double error = MaxCentroidError(c);
        std::printf("centroid error (%s): max %.4f px\n", Describe(c).c_str(), error);
        EXPECT_LT(error, 0.02) << Describe(c);
      }
    }
  }
}

// Without distortion the centroid is the centre of the tangent cone's
// ellipse, farther out than the projected sphere centre by
// f tan(theta) sin²(alpha) / (cos²(theta) - sin²(alpha)).
TEST(MarkerImaging, PerspectiveBiasMatchesFormula) {
  const core::Camera camera = TestCamera(false);
  const Eigen::Vector2d principal(camera.intrinsics.cx_px, camera.intrinsics.cy_px);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1279, 0), Eigen::Vector2d(0, 1023),
                                       Eigen::Vector2d(1279, 1023), Eigen::Vector2d(900, 400)}) {
    const MarkerSphere marker = MarkerAt(camera, pixel, 2.0, 0.007);
    const Eigen::Vector3d p_in_cam = camera.cam_from_world * marker.p_in_world;
    const double theta = std::acos(p_in_cam.z() / p_in_cam.norm());
    const double sin_alpha = marker.radius_m / p_in_cam.norm();
    const double bias = std::tan(theta) * sin_alpha * sin_alpha /
                        (std::cos(theta) * std::cos(theta) - sin_alpha * sin_alpha);
    // Pixel offsets of the bias along the radial direction (fx and fy differ slightly).
    const Eigen::Vector2d normalised(p_in_cam.x() / p_in_cam.z(), p_in_cam.y() / p_in_cam.z());
    const Eigen::Vector2d expected = bias * normalised.normalized();
    const Eigen::Vector2d measured = SphereImageCentroidPx(camera, marker) - pixel;
    EXPECT_NEAR(measured.x(), expected.x() * camera.intrinsics.fx_px, 1e-7);
    EXPECT_NEAR(measured.y(), expected.y() * camera.intrinsics.fy_px, 1e-7);
  }
  // The figures docs/synthetic.md quotes: the bias in the image
  // corners for markers 2 m away.
  for (const bool distorted : {false, true}) {
    const core::Camera c = TestCamera(distorted);
    for (const double radius_m : {0.007, 0.0095}) {
      double largest = 0.0;
      for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1279, 0),
                                            Eigen::Vector2d(0, 1023), Eigen::Vector2d(1279, 1023)}) {
        const MarkerSphere marker = MarkerAt(c, corner, 2.0, radius_m);
        largest = std::max(largest, (SphereImageCentroidPx(c, marker) - corner).norm());
      }
      std::printf("perspective bias in the corners (%s, r = %.1f mm, 2 m, D = %.1f px): up to %.4f px\n",
                  distorted ? "distorted" : "pinhole", radius_m * 1e3,
                  SphereImageDiameterPx(c, MarkerAt(c, {0, 0}, 2.0, radius_m)), largest);
      EXPECT_GT(largest, 0.005);
    }
  }
}

// An independent check of the quadrature: the area centroid by dense point
// sampling in pixels, each sample undistorted exactly.
TEST(MarkerImaging, SphereImageCentroidMatchesDenseSampling) {
  const core::Camera camera = TestCamera(true);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(20.0, 15.0), Eigen::Vector2d(1250.5, 990.2)}) {
    const MarkerSphere marker = MarkerAt(camera, pixel, 1.2, 0.0095);
    const Eigen::Vector3d p_in_cam = camera.cam_from_world * marker.p_in_world;
    const double cos_alpha = std::sqrt(1.0 - std::pow(marker.radius_m / p_in_cam.norm(), 2));
    const Eigen::Vector3d direction = p_in_cam.normalized();
    constexpr int kPerPixel = 40;
    const double half = 0.6 * SphereImageDiameterPx(camera, marker) + 1.0;
    double count = 0.0;
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (double y = pixel.y() - half; y < pixel.y() + half; y += 1.0 / kPerPixel) {
      for (double x = pixel.x() - half; x < pixel.x() + half; x += 1.0 / kPerPixel) {
        if (camera.RayInCamera({x, y}).normalized().dot(direction) > cos_alpha) {
          count += 1.0;
          moment += Eigen::Vector2d(x, y);
        }
      }
    }
    const double area = count / (kPerPixel * kPerPixel);
    const double diameter = SphereImageDiameterPx(camera, marker);
    EXPECT_NEAR(area, kPi * diameter * diameter / 4.0, 0.002 * area);
    const double error = (moment / count - SphereImageCentroidPx(camera, marker)).norm();
    std::printf("quadrature vs dense sampling: centroid %.5f px, area %.3f%%\n", error,
                100 * std::abs(area / (kPi * diameter * diameter / 4.0) - 1.0));
    EXPECT_LT(error, 0.002);
  }
}

// The thresholded blob (pixels above half the plateau) has the sphere
// image's area, and so has the blob's flux over its plateau.
TEST(MarkerImaging, BlobSizeMatchesSphereImageDiameter) {
  const core::Camera camera = TestCamera(true);
  ImagingOptions options = NoiseFree();
  options.distance_falloff = false;
  options.peak_level = 0.6;
  const int background = BackgroundLevel(options);
  const double plateau = options.peak_level * 255.0;
  SeededRandom random(3);
  core::Image image;
  double worst_threshold = 0.0, worst_flux = 0.0;
  for (const double distance_m : {0.7, 1.0, 1.4}) {
    for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(640, 512), Eigen::Vector2d(100, 900),
                                         Eigen::Vector2d(1180, 120), Eigen::Vector2d(300.3, 400.7)}) {
      const MarkerSphere marker = MarkerAt(camera, pixel, distance_m, 0.0095);
      RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
      const double diameter = SphereImageDiameterPx(camera, marker);
      const double area = kPi * diameter * diameter / 4.0;
      int above = 0;
      const Blob blob = MeasureBlob(image, pixel, 0.5 * diameter + 5.0, background);
      const int reach = static_cast<int>(0.5 * diameter + 5.0);
      for (int y = static_cast<int>(pixel.y()) - reach; y <= static_cast<int>(pixel.y()) + reach; ++y) {
        for (int x = static_cast<int>(pixel.x()) - reach; x <= static_cast<int>(pixel.x()) + reach; ++x) {
          above += image.At(x, y) - background > 0.5 * plateau;
        }
      }
      worst_threshold = std::max(worst_threshold, std::abs(above / area - 1.0));
      worst_flux = std::max(worst_flux, std::abs(blob.weight / plateau / area - 1.0));
      EXPECT_NEAR(above, area, 0.05 * area) << "diameter " << diameter;
      EXPECT_NEAR(blob.weight / plateau, area, 0.01 * area) << "diameter " << diameter;
    }
  }
  std::printf("blob area vs sphere image area: thresholded within %.1f%%, flux within %.2f%%\n",
              100 * worst_threshold, 100 * worst_flux);
}

std::vector<MarkerSphere> SomeMarkers(const core::Camera& camera) {
  std::vector<MarkerSphere> markers;
  SeededRandom random(99);
  for (int i = 0; i < 20; ++i) {
    markers.push_back(MarkerAt(camera, {random.Uniform(10, 1270), random.Uniform(10, 1014)},
                               random.Uniform(2.0, 6.0), 0.007));
  }
  return markers;
}

TEST(MarkerImaging, SameSeedSameBytesOtherSeedOtherNoise) {
  const core::Camera camera = TestCamera(true);
  const std::vector<MarkerSphere> markers = SomeMarkers(camera);
  const ImagingOptions options;
  core::Image a, b, c;
  SeededRandom random_a(5), random_b(5), random_c(6);
  RenderMarkerImage(camera, markers, {}, options, random_a, a);
  RenderMarkerImage(camera, markers, {}, options, random_b, b);
  RenderMarkerImage(camera, markers, {}, options, random_c, c);
  EXPECT_TRUE(a == b);
  ASSERT_EQ(a.Bytes().size(), c.Bytes().size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.Bytes().size(); ++i) differing += a.Bytes()[i] != c.Bytes()[i];
  EXPECT_GT(differing, a.Bytes().size() / 2);
  // The next frame from the same generator has new noise.
  RenderMarkerImage(camera, markers, {}, options, random_a, b);
  EXPECT_FALSE(a == b);
}

void ExpectBackgroundStatistics(core::PixelFormat format) {
  core::Camera camera = TestCamera(false);
  ImagingOptions options;
  options.format = format;
  options.background_level = 0.05;
  options.noise_sigma = 0.01;
  SeededRandom random(17);
  core::Image image;
  RenderMarkerImage(camera, {}, {}, options, random, image);
  const double max_level = core::MaxGreyLevel(format);
  double sum = 0.0, sum_squares = 0.0;
  const double count = static_cast<double>(image.Width()) * image.Height();
  for (int y = 0; y < image.Height(); ++y) {
    for (int x = 0; x < image.Width(); ++x) {
      const double v = image.At(x, y);
      sum += v;
      sum_squares += v * v;
    }
  }
  const double mean = sum / count;
  const double sigma = std::sqrt(sum_squares / count - mean * mean);
  // Rounding to grey levels adds 1/12 of a level squared to the variance.
  const double expected_sigma = std::sqrt(std::pow(options.noise_sigma * max_level, 2) + 1.0 / 12.0);
  EXPECT_NEAR(mean, options.background_level * max_level, 0.01 * options.noise_sigma * max_level + 0.02);
  EXPECT_NEAR(sigma, expected_sigma, 0.02 * expected_sigma);
  // Neighbouring rows are independent.
  double covariance = 0.0;
  for (int y = 0; y + 1 < image.Height(); ++y) {
    for (int x = 0; x < image.Width(); ++x) covariance += (image.At(x, y) - mean) * (image.At(x, y + 1) - mean);
  }
  EXPECT_LT(std::abs(covariance / (count - image.Width())) / (sigma * sigma), 0.01);
}

TEST(MarkerImaging, BackgroundNoiseHasConfiguredMeanAndSigma) {
  ExpectBackgroundStatistics(core::PixelFormat::kMono8);
  ExpectBackgroundStatistics(core::PixelFormat::kMono16);
}

TEST(MarkerImaging, ShotNoiseGrowsWithSignal) {
  const core::Camera camera = TestCamera(false);
  ImagingOptions options;
  options.format = core::PixelFormat::kMono16;
  options.distance_falloff = false;
  options.noise_sigma = 0.0;  // shot noise alone
  options.full_well_electrons = 2000.0;
  const MarkerSphere marker = MarkerAt(camera, {640.0, 512.0}, 1.0, 0.01);  // 20 px across
  SeededRandom random(8);
  core::Image image;
  double sum = 0.0, sum_squares = 0.0;
  int count = 0;
  for (int frame = 0; frame < 20; ++frame) {
    RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
    for (int y = 507; y < 517; ++y) {
      for (int x = 635; x < 645; ++x) {
        const double s = (image.At(x, y) - options.background_level * 65535) / 65535;
        sum += s;
        sum_squares += s * s;
        ++count;
      }
    }
  }
  const double mean = sum / count;
  const double sigma = std::sqrt(sum_squares / count - mean * mean);
  EXPECT_NEAR(mean, options.peak_level, 0.002);
  EXPECT_NEAR(sigma, std::sqrt(options.peak_level / options.full_well_electrons), 0.002);
}

TEST(MarkerImaging, SaturationClipsAtFullScaleInEitherFormat) {
  const core::Camera camera = TestCamera(true);
  for (const core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
    for (const bool whole_pixels : {false, true}) {
      ImagingOptions options = NoiseFree(format);
      options.exposure = 10.0;
      options.clip_whole_pixels = whole_pixels;
      const MarkerSphere marker = MarkerAt(camera, {400.0, 300.0}, 2.0, 0.007);
      SeededRandom random(1);
      core::Image image;
      RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
      const int full = core::MaxGreyLevel(format);
      int saturated = 0;
      for (int y = 290; y < 310; ++y) {
        for (int x = 390; x < 410; ++x) {
          ASSERT_LE(image.At(x, y), full);
          saturated += image.At(x, y) == full;
        }
      }
      // A flat top, wider than the sphere's image (the PSF's skirt saturates too).
      const double diameter = SphereImageDiameterPx(camera, marker);
      EXPECT_GT(saturated, kPi * diameter * diameter / 4.0);
    }
  }
  // Unsaturated Mono16: the plateau at its level.
  ImagingOptions options = NoiseFree(core::PixelFormat::kMono16);
  options.distance_falloff = false;
  const MarkerSphere marker = MarkerAt(camera, {400.0, 300.0}, 1.0, 0.01);
  SeededRandom random(1);
  core::Image image;
  RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
  EXPECT_EQ(image.Format(), core::PixelFormat::kMono16);
  EXPECT_NEAR(image.At(400, 300), (options.background_level + options.peak_level) * 65535, 2.0);
}

TEST(MarkerImaging, DistanceFalloffAndReflectivityScaleThePlateau) {
  const core::Camera camera = TestCamera(false);
  ImagingOptions options = NoiseFree(core::PixelFormat::kMono16);
  options.peak_level = 0.2;  // at the reference distance, 4 m
  const double background = std::lround(options.background_level * 65535);
  auto plateau = [&](double distance_m, double reflectivity) {
    MarkerSphere marker = MarkerAt(camera, {640.0, 512.0}, distance_m, 0.005 * distance_m);  // 10 px across
    marker.reflectivity = reflectivity;
    SeededRandom random(1);
    core::Image image;
    RenderMarkerImage(camera, std::span(&marker, 1), {}, options, random, image);
    return (image.At(640, 512) - background) / 65535.0;
  };
  EXPECT_NEAR(plateau(4.0, 1.0), 0.2, 1e-4);
  EXPECT_NEAR(plateau(2.0, 1.0), 0.8, 1e-4);
  EXPECT_NEAR(plateau(8.0, 0.5), 0.025, 1e-4);
  options.distance_falloff = false;
  EXPECT_NEAR(plateau(2.0, 1.0), 0.2, 1e-4);
  options.exposure = 3.0;
  EXPECT_NEAR(plateau(8.0, 1.0), 0.6, 1e-4);
}

TEST(MarkerImaging, NearerMarkerHidesFartherOne) {
  const core::Camera camera = TestCamera(false);
  ImagingOptions options = NoiseFree();
  options.distance_falloff = false;
  options.peak_level = 0.5;
  const int background = BackgroundLevel(options);
  std::vector<MarkerSphere> markers = {MarkerAt(camera, {600.0, 500.0}, 2.0, 0.02),   // 20 px across
                                       MarkerAt(camera, {606.0, 500.0}, 1.0, 0.01)};  // nearer, overlapping
  markers[1].reflectivity = 0.5;
  SeededRandom random(1);
  core::Image image;
  RenderMarkerImage(camera, markers, {}, options, random, image);
  const int far_level = static_cast<int>(std::lround(0.5 * 255));
  const int near_level = static_cast<int>(std::lround(0.25 * 255));
  EXPECT_NEAR(image.At(606, 500) - background, near_level, 1);  // the near one, not the sum
  EXPECT_NEAR(image.At(592, 500) - background, far_level, 1);
  int brightest = 0;
  for (int y = 480; y < 520; ++y) {
    for (int x = 580; x < 630; ++x) brightest = std::max(brightest, image.At(x, y));
  }
  EXPECT_LE(brightest - background, far_level + 1);
  // Drawn in the other order of the list, the same image.
  std::swap(markers[0], markers[1]);
  core::Image swapped;
  RenderMarkerImage(camera, markers, {}, options, random, swapped);
  EXPECT_TRUE(image == swapped);
}

TEST(MarkerImaging, DrawsOnlyVisibleMarkersAndTouchesOnlyTheirPixels) {
  const core::Camera camera = TestCamera(true);
  const ImagingOptions options = NoiseFree();
  const int background = BackgroundLevel(options);
  const std::vector<MarkerSphere> markers = {MarkerAt(camera, {200.0, 200.0}, 3.0, 0.007),
                                             MarkerAt(camera, {900.0, 700.0}, 3.0, 0.007)};
  const bool visible[] = {true, false};
  SeededRandom random(1);
  core::Image image;
  RenderMarkerImage(camera, markers, visible, options, random, image);
  for (int y = 0; y < image.Height(); ++y) {
    for (int x = 0; x < image.Width(); ++x) {
      if (std::abs(x - 200) <= 8 && std::abs(y - 200) <= 8) continue;
      ASSERT_EQ(image.At(x, y), background) << x << ", " << y;
    }
  }
  EXPECT_GT(image.At(200, 200), background + 100);
  const bool wrong_length[] = {true};
  EXPECT_THROW(RenderMarkerImage(camera, markers, wrong_length, options, random, image), core::Error);
}

TEST(MarkerImaging, SkipsMarkersBehindOrAroundTheCamera) {
  const core::Camera camera = TestCamera(true);
  const ImagingOptions options = NoiseFree();
  std::vector<MarkerSphere> markers(3);
  markers[0].p_in_world = camera.cam_from_world.Inverse() * Eigen::Vector3d(0.0, 0.0, -2.0);  // behind
  markers[1].p_in_world = camera.CentreInWorld();                                              // around the lens
  markers[2].p_in_world = camera.cam_from_world.Inverse() * Eigen::Vector3d(5.0, 0.0, 0.001);  // at the side
  SeededRandom random(1);
  core::Image image;
  RenderMarkerImage(camera, markers, {}, options, random, image);
  const core::Image blank = [&] {
    core::Image i;
    SeededRandom r(1);
    RenderMarkerImage(camera, {}, {}, options, r, i);
    return i;
  }();
  EXPECT_TRUE(image == blank);
  EXPECT_THROW(SphereImageCentroidPx(camera, markers[0]), core::Error);
  EXPECT_THROW(SphereImageDiameterPx(camera, markers[1]), core::Error);
}

TEST(MarkerImaging, OptionsAreChecked) {
  ImagingOptions options;
  EXPECT_NO_THROW(options.Check());
  options.supersampling = 0;
  EXPECT_THROW(options.Check(), core::Error);
  options = ImagingOptions();
  options.psf_sigma_px = -1.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = ImagingOptions();
  options.background_level = 1.5;
  EXPECT_THROW(options.Check(), core::Error);
  options = ImagingOptions();
  options.exposure = std::nan("");
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic

#include "opticap/synthetic/rig_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

// Every parameter of two rigs the same bits.
bool IdenticalRigs(const core::Rig& a, const core::Rig& b) {
  if (a.cameras.size() != b.cameras.size() || a.frame_rate_hz != b.frame_rate_hz) return false;
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const core::Camera& x = a.cameras[i];
    const core::Camera& y = b.cameras[i];
    if (x.id != y.id || x.name != y.name || x.image_size != y.image_size) return false;
    if (x.intrinsics.Matrix() != y.intrinsics.Matrix()) return false;
    if (x.distortion.Coefficients() != y.distortion.Coefficients()) return false;
    if (x.cam_from_world.rotation.coeffs() != y.cam_from_world.rotation.coeffs()) return false;
    if (x.cam_from_world.translation != y.cam_from_world.translation) return false;
    if (x.time_offset_s != y.time_offset_s) return false;
  }
  return true;
}

// Points of a regular grid through the closed volume, `steps` per side.
std::vector<Eigen::Vector3d> VolumeGrid(const CaptureVolume& volume, int steps) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d min = volume.Min();
  const Eigen::Vector3d size = volume.size_m;
  for (int i = 0; i < steps; ++i) {
    for (int j = 0; j < steps; ++j) {
      for (int k = 0; k < steps; ++k) {
        const Eigen::Vector3d fraction(i, j, k);
        points.push_back(min + (fraction / (steps - 1)).cwiseProduct(size));
      }
    }
  }
  return points;
}

// The smallest distance, in pixels, between a projected point and the
// image border (negative when a point falls outside or behind the camera).
double SmallestBorderMargin(const core::Camera& camera, const std::vector<Eigen::Vector3d>& points) {
  double margin = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p_in_world : points) {
    const auto pixel = camera.ProjectToPixel(p_in_world);
    if (!pixel) return -1.0;
    const double width = camera.image_size.width_px;
    const double height = camera.image_size.height_px;
    margin = std::min({margin, pixel->x() + 0.5, pixel->y() + 0.5, width - 0.5 - pixel->x(),
                       height - 0.5 - pixel->y()});
  }
  return margin;
}

TEST(RigGenerator, SameSeedSameRigDifferentSeedDifferentRig) {
  RigOptions options;
  options.max_time_offset_s = 0.001;
  const core::Rig a = GenerateRig(options, 11);
  const core::Rig b = GenerateRig(options, 11);
  const core::Rig c = GenerateRig(options, 12);
  EXPECT_TRUE(IdenticalRigs(a, b));
  EXPECT_FALSE(IdenticalRigs(a, c));
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_NE(a.cameras[i].intrinsics.fx_px, c.cameras[i].intrinsics.fx_px);
    EXPECT_NE(a.cameras[i].distortion.k1, c.cameras[i].distortion.k1);
  }
}

TEST(RigGenerator, NamesIdsRateAndValueRanges) {
  RigOptions options;
  options.max_time_offset_s = 0.0005;
  const core::Rig rig = GenerateRig(options, 3);
  ASSERT_EQ(rig.cameras.size(), 8u);
  EXPECT_EQ(rig.frame_rate_hz, 120.0);
  EXPECT_NO_THROW(rig.Check());
  const double nominal_fx = 640.0 / std::tan(0.5 * options.horizontal_fov_deg * M_PI / 180.0);
  for (int i = 0; i < 8; ++i) {
    const core::Camera& camera = rig.cameras[static_cast<std::size_t>(i)];
    SCOPED_TRACE(camera.name);
    EXPECT_EQ(camera.id, core::CameraId(i));
    EXPECT_EQ(camera.name, "cam0" + std::to_string(i));
    EXPECT_EQ(camera.image_size, (core::ImageSize{1280, 1024}));
    EXPECT_LE(std::abs(camera.intrinsics.fx_px / nominal_fx - 1.0), 0.01);
    EXPECT_LE(std::abs(camera.intrinsics.fy_px / camera.intrinsics.fx_px - 1.0), 0.001 + 1e-12);
    EXPECT_LE(std::abs(camera.intrinsics.cx_px - 640.0), 12.0);
    EXPECT_LE(std::abs(camera.intrinsics.cy_px - 512.0), 12.0);
    EXPECT_EQ(camera.intrinsics.skew, 0.0);
    EXPECT_GE(camera.distortion.k1, -0.12);
    EXPECT_LE(camera.distortion.k1, -0.02);
    EXPECT_GE(std::abs(camera.distortion.p1), 1e-4);
    EXPECT_LE(std::abs(camera.distortion.p1), 1e-3);
    EXPECT_EQ(camera.distortion.CoefficientCount(), 5);
    EXPECT_LE(std::abs(camera.time_offset_s), 0.0005);
    EXPECT_NE(camera.time_offset_s, 0.0);

    // Mounted on the ring (within the jitter), above the volume, in its azimuth slot.
    const Eigen::Vector3d centre = camera.CentreInWorld();
    EXPECT_NEAR(centre.head<2>().norm(), options.mount_distance_m, 0.15 * std::sqrt(2.0) + 1e-9);
    EXPECT_NEAR(centre.z(), options.mount_height_m, 0.15 + 1e-9);
    const double azimuth = std::atan2(centre.y(), centre.x());
    EXPECT_NEAR(std::remainder(azimuth - 2.0 * M_PI * i / 8.0, 2.0 * M_PI), 0.0, 0.05);

    // The optical axis goes through the volume centre; the image x axis is
    // horizontal up to the roll jitter; image y points down.
    const Eigen::Matrix3d world_from_cam = camera.cam_from_world.RotationMatrix().transpose();
    const Eigen::Vector3d to_target = (options.volume.Centre() - centre).normalized();
    EXPECT_GT(world_from_cam.col(2).dot(to_target), 1.0 - 1e-12);
    EXPECT_LT(std::abs(world_from_cam.col(0).z()), std::sin(0.5 * M_PI / 180.0) + 1e-12);
    EXPECT_LT(world_from_cam.col(1).z(), 0.0);
    const auto centre_pixel = camera.ProjectToPixel(options.volume.Centre());
    ASSERT_TRUE(centre_pixel);
    EXPECT_NEAR(centre_pixel->x(), camera.intrinsics.cx_px, 1e-6);
    EXPECT_NEAR(centre_pixel->y(), camera.intrinsics.cy_px, 1e-6);
  }
}

TEST(RigGenerator, SynchronisedByDefaultAndUndistortedOnRequest) {
  RigOptions options;
  options.distortion = false;
  const core::Rig rig = GenerateRig(options, 5);
  for (const core::Camera& camera : rig.cameras) {
    EXPECT_EQ(camera.time_offset_s, 0.0);
    for (const double coefficient : camera.distortion.Coefficients()) EXPECT_EQ(coefficient, 0.0);
  }
}

// The whole volume, not just its centre: every point of a 9 x 9 x 9 grid
// through it (corners and faces included) lands inside every camera's image,
// with a margin, for many seeds and for small and large rigs.
// How many cameras see a point inside their image, at least `margin_px`
// from its border.
int CamerasSeeing(const core::Rig& rig, const Eigen::Vector3d& p_in_world, double margin_px) {
  int count = 0;
  for (const core::Camera& camera : rig.cameras) {
    if (SmallestBorderMargin(camera, {p_in_world}) >= margin_px) ++count;
  }
  return count;
}

TEST(RigGenerator, EveryPointOfTheVolumeIsSeenBySeveralCameras) {
  for (const int camera_count : {8, 32}) {
    int fewest = camera_count;
    for (std::uint64_t seed = 0; seed < 25; ++seed) {
      RigOptions options;
      options.camera_count = camera_count;
      const core::Rig rig = GenerateRig(options, seed);
      ASSERT_EQ(rig.cameras.size(), static_cast<std::size_t>(camera_count));
      for (const Eigen::Vector3d& point : VolumeGrid(options.volume, 9)) {
        fewest = std::min(fewest, CamerasSeeing(rig, point, 5.0));
      }
      // And each camera has the volume centre well inside its image.
      for (const core::Camera& camera : rig.cameras) {
        EXPECT_GT(SmallestBorderMargin(camera, {options.volume.Centre()}), 200.0) << camera.name;
      }
      EXPECT_NO_THROW(CheckRigSeesVolume(rig, options.volume));
    }
    EXPECT_GE(fewest, camera_count == 8 ? 3 : 12) << camera_count << " cameras";
    RecordProperty("fewest_cameras_seeing_a_point_of_" + std::to_string(camera_count), std::to_string(fewest));
  }
}

// A 14 mm marker in the default rig: 2–10 px across, as on a real rig.
TEST(RigGenerator, MarkersHaveARealisticSizeInTheImages) {
  const RigOptions options;
  const core::Rig rig = GenerateRig(options, 1);
  double smallest = 1e9, largest = 0.0;
  for (const core::Camera& camera : rig.cameras) {
    for (const Eigen::Vector3d& point : VolumeGrid(options.volume, 9)) {
      if (SmallestBorderMargin(camera, {point}) < 0.0) continue;
      const double distance_m = (camera.cam_from_world * point).z();
      const double diameter_px = camera.intrinsics.fx_px * 0.014 / distance_m;
      smallest = std::min(smallest, diameter_px);
      largest = std::max(largest, diameter_px);
    }
  }
  EXPECT_GT(smallest, 2.0);
  EXPECT_LT(largest, 10.0);
  RecordProperty("marker_diameter_px", std::to_string(smallest) + " to " + std::to_string(largest));
  EXPECT_GT(largest, 5.0);
}

// Every pixel, out to the image corners, has one ray: removing the
// distortion and applying it again gives the pixel back.
TEST(RigGenerator, DistortionIsInvertibleOverTheWholeImage) {
  double worst_px = 0.0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const core::Rig rig = GenerateRig(RigOptions(), seed);
    for (const core::Camera& camera : rig.cameras) {
      const double w = camera.image_size.width_px, h = camera.image_size.height_px;
      for (int i = 0; i <= 16; ++i) {
        for (int j = 0; j <= 16; ++j) {
          const Eigen::Vector2d pixel(-0.5 + w * i / 16.0, -0.5 + h * j / 16.0);
          const Eigen::Vector2d back = camera.PixelFromCamera(camera.RayInCamera(pixel));
          worst_px = std::max(worst_px, (back - pixel).norm());
          ASSERT_LT((back - pixel).norm(), 1e-6) << camera.name << ", seed " << seed << ", pixel " << pixel.transpose();
        }
      }
    }
  }
  RecordProperty("worst_round_trip_px", ::testing::PrintToString(worst_px));
}

TEST(RigGenerator, ThirtyTwoCamerasHaveDistinctPlaces) {
  RigOptions options;
  options.camera_count = 32;
  const core::Rig rig = GenerateRig(options, 9);
  ASSERT_EQ(rig.cameras.size(), 32u);
  EXPECT_EQ(rig.cameras.back().name, "cam31");
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    for (std::size_t j = i + 1; j < rig.cameras.size(); ++j) {
      EXPECT_GT((rig.cameras[i].CentreInWorld() - rig.cameras[j].CentreInWorld()).norm(), 0.5);
    }
  }
}

TEST(RigGenerator, OptionsAreChecked) {
  const auto expect_rejected = [](auto change) {
    RigOptions options;
    change(options);
    EXPECT_THROW(options.Check(), core::Error);
    EXPECT_THROW(GenerateRig(options, 1), core::Error);
  };
  expect_rejected([](RigOptions& o) { o.camera_count = 0; });
  expect_rejected([](RigOptions& o) { o.horizontal_fov_deg = 0.0; });
  expect_rejected([](RigOptions& o) { o.horizontal_fov_deg = std::nan(""); });
  expect_rejected([](RigOptions& o) { o.mount_distance_m = -1.0; });
  expect_rejected([](RigOptions& o) { o.image_size = {0, 1024}; });
  expect_rejected([](RigOptions& o) { o.k1_min = 0.1; });
  expect_rejected([](RigOptions& o) { o.frame_rate_hz = 0.0; });
  expect_rejected([](RigOptions& o) { o.max_time_offset_s = -1e-3; });
  EXPECT_NO_THROW(RigOptions().Check());
}

TEST(RigGenerator, CheckRejectsACameraTurnedAway) {
  RigOptions options;
  core::Rig rig = GenerateRig(options, 2);
  core::Camera& camera = rig.cameras[3];
  // Half a turn about the camera's own y axis: the volume centre is behind it.
  camera.cam_from_world.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())) * camera.cam_from_world.rotation;
  camera.cam_from_world.translation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()) *
                                      camera.cam_from_world.translation;
  try {
    CheckRigSeesVolume(rig, options.volume);
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("cam03"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("behind"), std::string::npos) << error.what();
  }
}

TEST(RigGenerator, CheckRejectsACameraLookingAside) {
  RigOptions options;
  core::Rig rig = GenerateRig(options, 2);
  core::Camera& camera = rig.cameras[1];
  // 60° to the side: the centre is in front but outside an 82° wide image.
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(M_PI / 3.0, Eigen::Vector3d::UnitY()));
  camera.cam_from_world.rotation = turn * camera.cam_from_world.rotation;
  camera.cam_from_world.translation = turn * camera.cam_from_world.translation;
  try {
    CheckRigSeesVolume(rig, options.volume);
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("cam01"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("outside the image"), std::string::npos) << error.what();
  }
}

TEST(RigGenerator, CheckRejectsBadIntrinsics) {
  RigOptions options;
  const core::Rig good = GenerateRig(options, 2);
  const auto expect_rejected = [&](auto change, const char* camera_name) {
    core::Rig rig = good;
    change(rig.cameras[5]);
    try {
      CheckRigSeesVolume(rig, options.volume);
      ADD_FAILURE() << "expected an error";
    } catch (const core::Error& error) {
      EXPECT_NE(std::string(error.what()).find(camera_name), std::string::npos) << error.what();
    }
  };
  expect_rejected([](core::Camera& c) { c.intrinsics.fx_px = 0.0; }, "cam05");
  expect_rejected([](core::Camera& c) { c.intrinsics.fy_px = -700.0; }, "cam05");
  expect_rejected([](core::Camera& c) { c.intrinsics.fx_px = std::numeric_limits<double>::infinity(); }, "cam05");
  expect_rejected([](core::Camera& c) { c.image_size = {1280, 0}; }, "cam05");
  expect_rejected([](core::Camera& c) { c.distortion.k2 = std::nan(""); }, "cam05");
  expect_rejected([](core::Camera& c) { c.cam_from_world.translation.x() = std::nan(""); }, "cam05");
  expect_rejected([](core::Camera& c) { c.time_offset_s = std::numeric_limits<double>::infinity(); }, "cam05");
  EXPECT_NO_THROW(CheckRigSeesVolume(good, options.volume));
}

}  // namespace
}  // namespace opticap::synthetic

#include "opticap/calib/calibration_pictures.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "opticap/core/error.h"
#include "opticap/synthetic/rig_generator.h"

namespace opticap::calib {
namespace {

namespace fs = std::filesystem;

std::vector<char> FileBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

// A pixel in a camera's colour or a residual's: clearly not white, grey or black.
bool Saturated(const cv::Vec3b& bgr) {
  const int high = std::max({bgr[0], bgr[1], bgr[2]});
  const int low = std::min({bgr[0], bgr[1], bgr[2]});
  return high - low > 60;
}

bool White(const cv::Vec3b& bgr) { return bgr[0] == 255 && bgr[1] == 255 && bgr[2] == 255; }

cv::Vec3b At(const cv::Mat& picture, const Eigen::Vector2d& pixel) {
  return picture.at<cv::Vec3b>(static_cast<int>(std::lround(pixel.y())), static_cast<int>(std::lround(pixel.x())));
}

// Whether `pixel` falls on one of the rectangle's pixels (each a unit
// square around its centre).
bool Inside(const PictureRect& rect, const Eigen::Vector2d& pixel) {
  return pixel.x() >= rect.x_px - 0.5 && pixel.y() >= rect.y_px - 0.5 && pixel.x() < rect.x_px + rect.width_px - 0.5 &&
         pixel.y() < rect.y_px + rect.height_px - 0.5;
}

// Saturated pixels in columns x0..x1-1, rows y0..y1-1.
int SaturatedIn(const cv::Mat& picture, int x0, int y0, int x1, int y1) {
  int count = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) count += Saturated(picture.at<cv::Vec3b>(y, x));
  }
  return count;
}

class CalibrationPicturesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("opticap_calibration_pictures_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    const synthetic::RigOptions options;
    rig_ = synthetic::GenerateRig(options, 11);
    volume_ = CapturePictureVolume{options.volume.Min(), options.volume.Max()};
  }
  void TearDown() override { fs::remove_all(folder_); }

  fs::path folder_;
  core::Rig rig_;
  CapturePictureVolume volume_;
};

TEST_F(CalibrationPicturesTest, RigPictureShowsEachCameraWhereTheLayoutPutsIt) {
  ASSERT_EQ(rig_.cameras.size(), 8u);
  const RigPictureLayout layout = LayoutRigPicture(rig_, volume_);
  const fs::path path = folder_ / "rig.png";
  DrawRigPicture(rig_, volume_, path);
  const cv::Mat picture = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(picture.type(), CV_8UC3);
  EXPECT_EQ(picture.cols, layout.size.width_px);
  EXPECT_EQ(picture.rows, layout.size.height_px);
  EXPECT_TRUE(White(picture.at<cv::Vec3b>(3, picture.cols - 4)));
  EXPECT_TRUE(White(picture.at<cv::Vec3b>(picture.rows - 4, picture.cols - 4)));

  // The layout is a view from above (x right, y up) and from the side (x
  // right, z up), at one scale in metres: checked on the true camera centres.
  std::vector<cv::Vec3b> top_colours;
  for (const core::Camera& camera : rig_.cameras) {
    const Eigen::Vector3d centre = camera.CentreInWorld();
    const Eigen::Vector2d top = layout.TopViewPixel(centre);
    const Eigen::Vector2d side = layout.SideViewPixel(centre);
    EXPECT_TRUE(Inside(layout.top_panel, top)) << camera.name;
    EXPECT_TRUE(Inside(layout.side_panel, side)) << camera.name;
    EXPECT_TRUE(Saturated(At(picture, top))) << camera.name << " top view at " << top.transpose();
    EXPECT_TRUE(Saturated(At(picture, side))) << camera.name << " side view at " << side.transpose();
    top_colours.push_back(At(picture, top));
  }
  // Eight cameras, eight colours: each disc is its own camera's.
  for (std::size_t i = 0; i < top_colours.size(); ++i) {
    for (std::size_t j = i + 1; j < top_colours.size(); ++j) {
      EXPECT_NE(top_colours[i], top_colours[j]) << rig_.cameras[i].name << " " << rig_.cameras[j].name;
    }
  }
  for (std::size_t i = 1; i < rig_.cameras.size(); ++i) {
    const Eigen::Vector3d a = rig_.cameras[0].CentreInWorld();
    const Eigen::Vector3d b = rig_.cameras[i].CentreInWorld();
    const Eigen::Vector2d top = layout.TopViewPixel(b) - layout.TopViewPixel(a);
    EXPECT_NEAR(top.x(), layout.px_per_m * (b.x() - a.x()), 1e-9);
    EXPECT_NEAR(top.y(), -layout.px_per_m * (b.y() - a.y()), 1e-9);
    const Eigen::Vector2d side = layout.SideViewPixel(b) - layout.SideViewPixel(a);
    EXPECT_NEAR(side.x(), layout.px_per_m * (b.x() - a.x()), 1e-9);
    EXPECT_NEAR(side.y(), -layout.px_per_m * (b.z() - a.z()), 1e-9);
  }
  // The panels sit side by side, the top view on the left, inside the picture.
  EXPECT_LT(layout.top_panel.x_px + layout.top_panel.width_px, layout.side_panel.x_px);
  EXPECT_LE(layout.side_panel.x_px + layout.side_panel.width_px, layout.size.width_px);
  // The world's x axis (red, 1 m) starts at the origin in both views: a
  // point a third of the way along it is red.
  for (const Eigen::Vector2d& at : {layout.TopViewPixel({0.33, 0.0, 0.0}), layout.SideViewPixel({0.33, 0.0, 0.0})}) {
    const cv::Vec3b bgr = At(picture, at);
    EXPECT_GT(bgr[2], 150);
    EXPECT_LT(bgr[1], 90);
  }
  // The volume's floor corner at (min x, min y) is on its grey outline in the top view.
  const cv::Vec3b corner = At(picture, layout.TopViewPixel(volume_.min_m));
  EXPECT_FALSE(White(corner));
  EXPECT_FALSE(Saturated(corner));
}

TEST_F(CalibrationPicturesTest, PicturesAreTheSameBytesEachTime) {
  DrawRigPicture(rig_, volume_, folder_ / "a.png");
  DrawRigPicture(rig_, volume_, folder_ / "b.png");
  EXPECT_EQ(FileBytes(folder_ / "a.png"), FileBytes(folder_ / "b.png"));
  std::vector<CameraResiduals> cameras(2);
  std::mt19937_64 random(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    cameras[c].camera = rig_.cameras[c].name;
    cameras[c].image_size = rig_.cameras[c].image_size;
    for (int i = 0; i < 200; ++i) {
      cameras[c].position_px.emplace_back(6.0 * i, 5.0 * i);
      cameras[c].residual_px.emplace_back(noise(random), noise(random));
    }
  }
  DrawResidualPicture(cameras, folder_ / "c.png");
  DrawResidualPicture(cameras, folder_ / "d.png");
  EXPECT_EQ(FileBytes(folder_ / "c.png"), FileBytes(folder_ / "d.png"));
  EXPECT_NE(FileBytes(folder_ / "a.png"), FileBytes(folder_ / "c.png"));
}

TEST_F(CalibrationPicturesTest, ResidualPictureHasAPanelPerCameraWithItsDotsInside) {
  // Eight cameras with residuals of 0.3 px over their whole image, except:
  // cam 0 sees only the top-left quarter of its image, cam 7 has no
  // residual at all, and cam 3 has one point at its right edge whose
  // residual points out of the image.
  std::mt19937_64 random(9);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<CameraResiduals> cameras;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    CameraResiduals camera;
    camera.camera = rig_.cameras[c].name;
    camera.image_size = rig_.cameras[c].image_size;
    const double w = camera.image_size.width_px;
    const double h = camera.image_size.height_px;
    const double reach = c == 0 ? 0.45 : 1.0;
    for (int i = 0; i < 400; ++i) {
      const double u = (i % 20 + 0.5) / 20.0;
      const double v = (i / 20 + 0.5) / 20.0;
      camera.position_px.emplace_back(reach * u * w, reach * v * h);
      camera.residual_px.push_back(c == 7 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(noise(random), noise(random)));
    }
    if (c == 3) {
      camera.position_px.emplace_back(w - 2.0, 0.5 * h);
      camera.residual_px.emplace_back(3.0, 0.0);
    }
    cameras.push_back(camera);
  }
  const ResidualPictureLayout layout = LayoutResidualPicture(cameras);
  ASSERT_EQ(layout.panels.size(), cameras.size());
  const fs::path path = folder_ / "residuals.png";
  DrawResidualPicture(cameras, path);
  const cv::Mat picture = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(picture.type(), CV_8UC3);
  ASSERT_EQ(picture.cols, layout.size.width_px);
  ASSERT_EQ(picture.rows, layout.size.height_px);
  EXPECT_TRUE(White(picture.at<cv::Vec3b>(2, picture.cols - 3)));

  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const auto& panel = layout.panels[c];
    // Inside the picture, the image inside its panel, no two panels overlapping.
    EXPECT_GE(panel.panel.x_px, 0);
    EXPECT_LE(panel.panel.x_px + panel.panel.width_px, layout.size.width_px);
    EXPECT_LE(panel.panel.y_px + panel.panel.height_px, layout.size.height_px);
    EXPECT_GE(panel.image.x_px, panel.panel.x_px);
    EXPECT_LE(panel.image.y_px + panel.image.height_px, panel.panel.y_px + panel.panel.height_px);
    for (std::size_t d = 0; d < c; ++d) {
      const auto& other = layout.panels[d].panel;
      const bool apart = panel.panel.x_px >= other.x_px + other.width_px ||
                         other.x_px >= panel.panel.x_px + panel.panel.width_px ||
                         panel.panel.y_px >= other.y_px + other.height_px ||
                         other.y_px >= panel.panel.y_px + panel.panel.height_px;
      EXPECT_TRUE(apart) << c << " " << d;
    }
    // The image keeps its aspect.
    EXPECT_NEAR(panel.image.width_px, panel.px_per_image_px * cameras[c].image_size.width_px, 1.0);
    EXPECT_NEAR(panel.image.height_px, panel.px_per_image_px * cameras[c].image_size.height_px, 1.0);
    // Every dot lies in its camera's image and is drawn in a residual colour.
    int coloured = 0;
    for (const Eigen::Vector2d& position : cameras[c].position_px) {
      const Eigen::Vector2d at = panel.PicturePixel(position);
      EXPECT_TRUE(Inside(panel.image, at)) << cameras[c].camera << " " << position.transpose();
      coloured += Saturated(At(picture, at));
    }
    EXPECT_EQ(coloured, static_cast<int>(cameras[c].position_px.size())) << cameras[c].camera;
    // Image corners map to the image rectangle's corners.
    const Eigen::Vector2d first = panel.PicturePixel({-0.5, -0.5});
    EXPECT_NEAR(first.x(), panel.image.x_px - 0.5, 1e-9);
    EXPECT_NEAR(first.y(), panel.image.y_px - 0.5, 1e-9);
  }

  // cam 0: dots only in the top-left quarter of its image.
  const PictureRect image0 = layout.panels[0].image;
  const int half_x = image0.x_px + image0.width_px / 2;
  const int half_y = image0.y_px + image0.height_px / 2;
  EXPECT_GT(SaturatedIn(picture, image0.x_px, image0.y_px, half_x, half_y), 400);
  EXPECT_EQ(SaturatedIn(picture, half_x + 2, image0.y_px, image0.x_px + image0.width_px, image0.y_px + image0.height_px), 0);
  EXPECT_EQ(SaturatedIn(picture, image0.x_px, half_y + 2, image0.x_px + image0.width_px, image0.y_px + image0.height_px), 0);
  // cam 1: dots in every quarter.
  const PictureRect image1 = layout.panels[1].image;
  const int mid_x = image1.x_px + image1.width_px / 2;
  const int mid_y = image1.y_px + image1.height_px / 2;
  const int right = image1.x_px + image1.width_px;
  const int bottom = image1.y_px + image1.height_px;
  EXPECT_GT(SaturatedIn(picture, image1.x_px, image1.y_px, mid_x, mid_y), 100);
  EXPECT_GT(SaturatedIn(picture, mid_x, image1.y_px, right, mid_y), 100);
  EXPECT_GT(SaturatedIn(picture, image1.x_px, mid_y, mid_x, bottom), 100);
  EXPECT_GT(SaturatedIn(picture, mid_x, mid_y, right, bottom), 100);
  // cam 7 (no residual): green dots.
  for (const Eigen::Vector2d& position : cameras[7].position_px) {
    const cv::Vec3b bgr = At(picture, layout.panels[7].PicturePixel(position));
    EXPECT_GT(bgr[1], 120);
    EXPECT_LT(bgr[2], 80);
  }
  // cam 3: the long residual (10 RMS) is red and ends at the image's edge.
  const auto& panel3 = layout.panels[3];
  const cv::Vec3b red = At(picture, panel3.PicturePixel(cameras[3].position_px.back()));
  EXPECT_GT(red[2], 180);
  EXPECT_LT(red[1], 80);
  const int row = static_cast<int>(std::lround(panel3.PicturePixel(cameras[3].position_px.back()).y()));
  EXPECT_EQ(SaturatedIn(picture, panel3.image.x_px + panel3.image.width_px + 1, row - 2,
                        panel3.panel.x_px + panel3.panel.width_px, row + 3),
            0);
  // The line scale: a 1-2-5 step drawing the RMS residual about 12 pixels long
  const double step = layout.residual_scale / std::pow(10.0, std::floor(std::log10(layout.residual_scale)));
  EXPECT_TRUE(std::abs(step - 1.0) < 1e-9 || std::abs(step - 2.0) < 1e-9 || std::abs(step - 5.0) < 1e-9) << step;
  // (the nearest such step to 12 pixels: within a factor sqrt(2.5)), and a
  // colour key to a 1-2-5 step at or above 3 RMS.
  double sum2 = 0.0;
  std::size_t count = 0;
  for (const CameraResiduals& camera : cameras) {
    for (const Eigen::Vector2d& residual : camera.residual_px) sum2 += residual.squaredNorm();
    count += camera.residual_px.size();
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(count));
  const double rms_line = layout.residual_scale * rms * layout.panels[0].px_per_image_px;
  EXPECT_GE(rms_line, 12.0 / std::sqrt(2.5));
  EXPECT_LE(rms_line, 12.0 * std::sqrt(2.5));
  EXPECT_GE(layout.key_max_px, 3.0 * rms);
  EXPECT_LE(layout.key_max_px, 3.0 * rms * 2.5);
}

TEST_F(CalibrationPicturesTest, EmptyInputsGiveAPictureWithANote) {
  DrawRigPicture(core::Rig{}, std::nullopt, folder_ / "rig.png");
  const cv::Mat rig = cv::imread((folder_ / "rig.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(rig.type(), CV_8UC3);
  DrawResidualPicture({}, folder_ / "residuals.png");
  const cv::Mat residuals = cv::imread((folder_ / "residuals.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(residuals.type(), CV_8UC3);
  // The note is written in red below the title.
  EXPECT_GT(SaturatedIn(residuals, 0, 50, residuals.cols, 100), 20);
  // A camera without observations gets its panel.
  std::vector<CameraResiduals> cameras(1);
  cameras[0].camera = "lonely";
  cameras[0].image_size = {640, 480};
  EXPECT_EQ(LayoutResidualPicture(cameras).panels.size(), 1u);
  DrawResidualPicture(cameras, folder_ / "one.png");
  EXPECT_TRUE(fs::exists(folder_ / "one.png"));
}

TEST_F(CalibrationPicturesTest, BadInputAndUnwritableFilesAreErrors) {
  std::vector<CameraResiduals> cameras(1);
  cameras[0].camera = "cam00";
  cameras[0].image_size = {640, 480};
  cameras[0].position_px.emplace_back(1.0, 2.0);
  EXPECT_THROW(DrawResidualPicture(cameras, folder_ / "x.png"), core::Error);
  cameras[0].residual_px.emplace_back(0.1, 0.1);
  cameras[0].image_size = {0, 480};
  EXPECT_THROW(DrawResidualPicture(cameras, folder_ / "x.png"), core::Error);
  cameras[0].image_size = {640, 480};
  const fs::path missing = folder_ / "missing" / "x.png";
  try {
    DrawResidualPicture(cameras, missing);
    ADD_FAILURE() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), missing);
  }
  try {
    DrawRigPicture(rig_, volume_, missing);
    ADD_FAILURE() << "no error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), missing);
  }
  core::Rig broken = rig_;
  broken.cameras[2].cam_from_world.translation.x() = std::nan("");
  EXPECT_THROW(DrawRigPicture(broken, volume_, folder_ / "x.png"), core::Error);
  EXPECT_FALSE(fs::exists(folder_ / "x.png"));
}

}  // namespace
}  // namespace opticap::calib

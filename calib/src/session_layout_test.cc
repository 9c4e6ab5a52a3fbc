#include "opticap/calib/session_layout.h"

#include <fstream>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::calib {
namespace {

namespace fs = std::filesystem;

TEST(FrameNumberFromFileNameTest, TakesTheLastRunOfDigits) {
  EXPECT_EQ(FrameNumberFromFileName("left07.jpg"), 7);
  EXPECT_EQ(FrameNumberFromFileName("cam02_05_int.jpg"), 5);
  EXPECT_EQ(FrameNumberFromFileName("000012.png"), 12);
  EXPECT_EQ(FrameNumberFromFileName("view3"), 3);
  // The extension's digits are not the frame.
  EXPECT_EQ(FrameNumberFromFileName("img5.jp2"), 5);
  EXPECT_EQ(FrameNumberFromFileName("board.png"), std::nullopt);
  EXPECT_EQ(FrameNumberFromFileName("99999999999999999999.png"), std::nullopt);
}

TEST(IsSessionImageTest, KnowsTheImageExtensions) {
  EXPECT_TRUE(IsSessionImage("a/b/000001.png"));
  EXPECT_TRUE(IsSessionImage("left01.JPG"));
  EXPECT_TRUE(IsSessionImage("x.jpeg"));
  EXPECT_TRUE(IsSessionImage("x.pgm"));
  EXPECT_FALSE(IsSessionImage("x.txt"));
  EXPECT_FALSE(IsSessionImage("png"));
}

class ListCameraImagesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("opticap_session_layout_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Touch(const fs::path& relative) {
    fs::create_directories((dir_ / relative).parent_path());
    std::ofstream(dir_ / relative) << "x";
  }
  fs::path dir_;
};

TEST_F(ListCameraImagesTest, OrdersCamerasAndFrames) {
  Touch("cam10/img_2.png");
  Touch("cam2/img_10.png");
  Touch("cam2/img_9.png");
  Touch("cam2/notes.txt");
  const std::vector<CameraImages> cameras = ListCameraImages(dir_);
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[0].camera, "cam2");
  ASSERT_EQ(cameras[0].frames.size(), 2u);
  EXPECT_EQ(cameras[0].frames[0].frame, 9);
  EXPECT_EQ(cameras[0].frames[1].frame, 10);
  EXPECT_EQ(cameras[1].camera, "cam10");
}

TEST_F(ListCameraImagesTest, RefusesTwoImagesOfOneFrame) {
  Touch("cam1/a01.png");
  Touch("cam1/b1.jpg");
  try {
    ListCameraImages(dir_);
    FAIL() << "expected an error";
  } catch (const core::FileError& error) {
    EXPECT_NE(std::string(error.what()).find("stands for frame 1"), std::string::npos) << error.what();
  }
}

TEST_F(ListCameraImagesTest, RefusesAnImageWithoutAFrameAndAnEmptyCamera) {
  Touch("cam1/board.png");
  EXPECT_THROW(ListCameraImages(dir_), core::FileError);
  fs::remove_all(dir_ / "cam1");
  fs::create_directories(dir_ / "cam2");
  try {
    ListCameraImages(dir_);
    FAIL() << "expected an error";
  } catch (const core::FileError& error) {
    EXPECT_NE(std::string(error.what()).find("holds no image"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace opticap::calib

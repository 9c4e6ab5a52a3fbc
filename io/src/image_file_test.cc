#include "opticap/io/image_file.h"

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = testing::FreshTestFolder("image_file", ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(folder_); }

  void ExpectRejected(const std::vector<std::uint8_t>& bytes, const std::string& expected) {
    const fs::path path = folder_ / "bad.png";
    testing::WriteFileBytes(path, bytes);
    try {
      ReadImageFile(path);
      ADD_FAILURE() << "read without error; expected '" << expected << "'";
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_NE(error.problem().find(expected), std::string::npos) << "expected '" << expected << "' in "
                                                                     << error.problem();
    }
  }

  fs::path folder_;
};

TEST_F(ImageFileTest, PngRoundTripIsExactForBothDepths) {
  for (const core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
    for (const int level : {0, 1, 9}) {
      const core::Image image = testing::RandomImage({123, 45}, format, static_cast<std::uint64_t>(level) + 1);
      const fs::path path = folder_ / ("image_" + std::to_string(level) + ".png");
      WritePng(image, path, level);
      const core::Image read = ReadImageFile(path);
      EXPECT_EQ(read.Format(), format);
      EXPECT_TRUE(read == image);
    }
  }
}

TEST_F(ImageFileTest, SixteenBitPngIsWhatOpenCvReads) {
  core::Image image({4, 2}, core::PixelFormat::kMono16);
  image.Row16(0)[0] = 1;
  image.Row16(0)[1] = 256;
  image.Row16(1)[3] = 65535;
  const fs::path path = folder_ / "deep.png";
  WritePng(image, path);
  const cv::Mat read = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(read.type(), CV_16UC1);
  EXPECT_EQ(read.at<std::uint16_t>(0, 0), 1);
  EXPECT_EQ(read.at<std::uint16_t>(0, 1), 256);
  EXPECT_EQ(read.at<std::uint16_t>(1, 3), 65535);
}

TEST_F(ImageFileTest, ReadsPgmFiles) {
  // Binary 8-bit with a comment, binary 16-bit (big-endian), ASCII.
  std::string binary8 = "P5\n# a comment\n3 2\n255\n";
  for (const int value : {0, 1, 2, 100, 200, 255}) binary8.push_back(static_cast<char>(value));
  testing::WriteFileText(folder_ / "a.pgm", binary8);
  const core::Image a = ReadImageFile(folder_ / "a.pgm");
  EXPECT_EQ(a.Format(), core::PixelFormat::kMono8);
  EXPECT_EQ(a.Size(), (core::ImageSize{3, 2}));
  EXPECT_EQ(a.At(2, 1), 255);
  EXPECT_EQ(a.At(0, 1), 100);

  std::string binary16 = "P5 2 1 65535\n";
  binary16 += std::string("\x01\x02\xff\xfe", 4);
  testing::WriteFileText(folder_ / "b.pgm", binary16);
  const core::Image b = ReadImageFile(folder_ / "b.pgm");
  EXPECT_EQ(b.Format(), core::PixelFormat::kMono16);
  EXPECT_EQ(b.At(0, 0), 0x0102);
  EXPECT_EQ(b.At(1, 0), 0xFFFE);

  testing::WriteFileText(folder_ / "c.pgm", "P2\n2 2\n255\n0 10\n20 255\n");
  const core::Image c = ReadImageFile(folder_ / "c.pgm");
  EXPECT_EQ(c.At(1, 0), 10);
  EXPECT_EQ(c.At(1, 1), 255);
}

TEST_F(ImageFileTest, ColourAndAlphaImagesAreRejected) {
  std::vector<std::uint8_t> colour;
  cv::imencode(".png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(10, 20, 30)), colour);
  ExpectRejected(colour, "is a colour image; opticap reads monochrome");
  std::vector<std::uint8_t> alpha;
  cv::imencode(".png", cv::Mat(4, 4, CV_8UC4, cv::Scalar(10, 20, 30, 40)), alpha);
  ExpectRejected(alpha, "is a colour image; opticap reads monochrome");
  const std::string ppm = "P6 1 1 255\n\x01\x02\x03";
  ExpectRejected(std::vector<std::uint8_t>(ppm.begin(), ppm.end()), "is a colour image; opticap reads monochrome");
}

TEST_F(ImageFileTest, BadFilesAreFileErrors) {
  const core::Image image = testing::RandomImage({64, 48}, core::PixelFormat::kMono8, 3);
  WritePng(image, folder_ / "good.png");
  const std::vector<std::uint8_t> good = testing::FileBytes(folder_ / "good.png");
  ASSERT_GT(good.size(), 100u);
  for (const std::size_t length : {std::size_t{0}, std::size_t{7}, std::size_t{20}, std::size_t{40},
                                   good.size() / 2, good.size() - 1}) {
    SCOPED_TRACE(length);
    ExpectRejected(std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<long>(length)), "");
  }
  // A flipped byte in the compressed pixels: libpng's CRC check.
  std::vector<std::uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x55;
  ExpectRejected(flipped, "corrupt or truncated");
  // A header claiming a huge image in a small file.
  std::vector<std::uint8_t> huge = good;
  huge[16] = 0x00;
  huge[17] = 0x00;
  huge[18] = 0x7F;
  huge[19] = 0xFF;
  huge[20] = 0x00;
  huge[21] = 0x00;
  huge[22] = 0x7F;
  huge[23] = 0xFF;
  ExpectRejected(huge, "");
  std::string text = "hello, not an image";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "is not a PNG or PGM image");
  text = "P5 100000 100000 255\n";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "larger than opticap reads");
  text = "P5 10 10 255\n\x01\x02";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "truncated PGM file");
  text = "P5 10 10 70000\n";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "maximum grey level");
  text = "P5 10";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "PGM header");

  EXPECT_THROW(ReadImageFile(folder_ / "missing.png"), core::FileError);
  EXPECT_THROW(ReadImageFile(folder_), core::FileError);
}

TEST_F(ImageFileTest, WriteChecksItsArguments) {
  EXPECT_THROW(WritePng(core::Image(), folder_ / "empty.png"), core::FileError);
  const core::Image image = testing::RandomImage({8, 8}, core::PixelFormat::kMono8, 4);
  EXPECT_THROW(WritePng(image, folder_ / "x.png", 10), core::FileError);
  EXPECT_THROW(WritePng(image, folder_ / "x.png", -1), core::FileError);
  EXPECT_THROW(WritePng(image, folder_ / "missing" / "x.png"), core::FileError);
  EXPECT_FALSE(fs::exists(folder_ / "x.png"));
}

}  // namespace
}  // namespace opticap::io

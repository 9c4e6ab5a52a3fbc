#include "opticap/io/image_file.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

namespace fs = std::filesystem;

void AppendBigEndian32(std::vector<std::uint8_t>& bytes, std::uint32_t value) {
  for (const int shift : {24, 16, 8, 0}) bytes.push_back(static_cast<std::uint8_t>(value >> shift));
}

void AppendChunk(std::vector<std::uint8_t>& png, const char* type, const std::vector<std::uint8_t>& data) {
  AppendBigEndian32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  const uLong crc = crc32(0, png.data() + type_at, static_cast<uInt>(png.size() - type_at));
  AppendBigEndian32(png, static_cast<std::uint32_t>(crc));
}

// A grey PNG of 1, 2, 4 or 8 bits built by hand (zlib for the deflate
// stream, no row filters), plain or Adam7-interlaced, with grey(x, y) below
// 2^bit_depth: the encoders at hand write neither low depths nor interlacing.
std::vector<std::uint8_t> HandMadePng(int width, int height, int bit_depth, bool interlaced,
                                      const std::function<int(int, int)>& grey) {
  // Adam7 passes: first column and row, column and row steps.
  constexpr std::array<std::array<int, 4>, 7> kAdam7 = {
      {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4}, {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}}};
  const std::vector<std::array<int, 4>> passes =
      interlaced ? std::vector<std::array<int, 4>>(kAdam7.begin(), kAdam7.end())
                 : std::vector<std::array<int, 4>>{{0, 0, 1, 1}};
  std::vector<std::uint8_t> raw;
  for (const auto& [x0, y0, dx, dy] : passes) {
    for (int y = y0; y < height; y += dy) {
      if (x0 >= width) break;
      raw.push_back(0);  // filter type None
      int filled = 0;
      std::uint8_t byte = 0;
      for (int x = x0; x < width; x += dx) {
        byte = static_cast<std::uint8_t>(byte | (grey(x, y) << (8 - bit_depth - filled)));
        filled += bit_depth;
        if (filled == 8) {
          raw.push_back(byte);
          byte = 0;
          filled = 0;
        }
      }
      if (filled > 0) raw.push_back(byte);
    }
  }
  std::vector<std::uint8_t> compressed(compressBound(static_cast<uLong>(raw.size())));
  uLongf compressed_size = static_cast<uLongf>(compressed.size());
  EXPECT_EQ(compress(compressed.data(), &compressed_size, raw.data(), static_cast<uLong>(raw.size())), Z_OK);
  compressed.resize(compressed_size);

  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> header;
  AppendBigEndian32(header, static_cast<std::uint32_t>(width));
  AppendBigEndian32(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {static_cast<std::uint8_t>(bit_depth), 0, 0, 0, static_cast<std::uint8_t>(interlaced)});
  AppendChunk(png, "IHDR", header);
  AppendChunk(png, "IDAT", compressed);
  AppendChunk(png, "IEND", {});
  return png;
}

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

TEST_F(ImageFileTest, LowDepthAndInterlacedPngsReadAsOpenCvReadsThem) {
  // Low depths become 8-bit with their bits repeated (2-bit 1 -> 0x55), as
  // OpenCV (the independent reader here) makes them.
  const int width = 13;
  const int height = 11;
  for (const int bit_depth : {1, 2, 4, 8}) {
    for (const bool interlaced : {false, true}) {
      SCOPED_TRACE(std::to_string(bit_depth) + (interlaced ? " bits, interlaced" : " bits"));
      const int levels = 1 << bit_depth;
      const auto grey = [&](int x, int y) { return (x * 7 + y * 3) % levels; };
      const fs::path path = folder_ / "low.png";
      testing::WriteFileBytes(path, HandMadePng(width, height, bit_depth, interlaced, grey));
      const core::Image image = ReadImageFile(path);
      ASSERT_EQ(image.Format(), core::PixelFormat::kMono8);
      ASSERT_EQ(image.Size(), (core::ImageSize{width, height}));
      const cv::Mat reference = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(reference.type(), CV_8UC1);
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          ASSERT_EQ(image.At(x, y), grey(x, y) * 255 / (levels - 1)) << x << ", " << y;
          ASSERT_EQ(image.At(x, y), reference.at<std::uint8_t>(y, x)) << x << ", " << y;
        }
      }
    }
  }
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

  // Grey levels as stored, not stretched to the format's range: a 12-bit
  // camera's PGM keeps its counts.
  const auto grey_levels = [&](const std::string& text) {
    testing::WriteFileText(folder_ / "levels.pgm", text);
    const core::Image image = ReadImageFile(folder_ / "levels.pgm");
    std::vector<int> levels = {image.Format() == core::PixelFormat::kMono16 ? 16 : 8};
    for (int x = 0; x < image.Width(); ++x) levels.push_back(image.At(x, 0));
    return levels;
  };
  EXPECT_EQ(grey_levels("P2 3 1 4095\n0 17 4095\n"), (std::vector<int>{16, 0, 17, 4095}));
  EXPECT_EQ(grey_levels("P2 2 1 100 50 100"), (std::vector<int>{8, 50, 100}));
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
  text = "P5 2 1 100\n\x32\xC8";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "grey level 200 at pixel (1, 0) is above");
  text = "P2 2 2 255\n1 2 3 x4";
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "no grey level for pixel (1, 1)");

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

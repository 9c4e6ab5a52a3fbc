#include "opticap/io/image_file.h"

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
// jpeglib.h needs size_t and FILE declared first.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>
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

// A JPEG of `components` samples per pixel (1 grey, 3 R G B, 4 CMYK) encoded
// by libjpeg: stored as YCbCr (colour) unless `keep_rgb`, progressive or
// baseline.
std::vector<std::uint8_t> EncodeJpeg(int width, int height, int components, const std::vector<std::uint8_t>& samples,
                                     int quality, bool progressive = false, bool keep_rgb = false) {
  jpeg_compress_struct encoder{};
  jpeg_error_mgr errors{};
  encoder.err = jpeg_std_error(&errors);
  jpeg_create_compress(&encoder);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&encoder, &buffer, &size);
  encoder.image_width = static_cast<JDIMENSION>(width);
  encoder.image_height = static_cast<JDIMENSION>(height);
  encoder.input_components = components;
  encoder.in_color_space = components == 1 ? JCS_GRAYSCALE : components == 3 ? JCS_RGB : JCS_CMYK;
  jpeg_set_defaults(&encoder);
  if (keep_rgb) jpeg_set_colorspace(&encoder, JCS_RGB);
  jpeg_set_quality(&encoder, quality, TRUE);
  if (progressive) jpeg_simple_progression(&encoder);
  jpeg_start_compress(&encoder, TRUE);
  const std::size_t row_bytes = static_cast<std::size_t>(width * components);
  while (encoder.next_scanline < encoder.image_height) {
    JSAMPROW row = const_cast<JSAMPLE*>(samples.data() + encoder.next_scanline * row_bytes);
    jpeg_write_scanlines(&encoder, &row, 1);
  }
  jpeg_finish_compress(&encoder);
  jpeg_destroy_compress(&encoder);
  std::vector<std::uint8_t> bytes(buffer, buffer + size);
  std::free(buffer);
  return bytes;
}

// Smooth samples (JPEG's quantisation leaves them nearly as they were),
// each channel its own pattern.
std::vector<std::uint8_t> SmoothSamples(int width, int height, int components) {
  std::vector<std::uint8_t> samples;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < components; ++c) {
        samples.push_back(static_cast<std::uint8_t>(40 + (x * (c + 1) + y * (3 - c)) % 170));
      }
    }
  }
  return samples;
}

int BT601(int r, int g, int b) { return static_cast<int>(std::lround(0.299 * r + 0.587 * g + 0.114 * b)); }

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

TEST_F(ImageFileTest, GreyJpegsReadAsLibjpegDecodesThem) {
  const int width = 37;
  const int height = 21;
  const std::vector<std::uint8_t> samples = SmoothSamples(width, height, 1);
  for (const bool progressive : {false, true}) {
    SCOPED_TRACE(progressive ? "progressive" : "baseline");
    const fs::path path = folder_ / "grey.jpg";  // any name: recognised by content
    testing::WriteFileBytes(path, EncodeJpeg(width, height, 1, samples, 95, progressive));
    const core::Image image = ReadImageFile(path);
    ASSERT_EQ(image.Format(), core::PixelFormat::kMono8);
    ASSERT_EQ(image.Size(), (core::ImageSize{width, height}));
    EXPECT_TRUE(ReadGreyImageFile(path) == image);
    // OpenCV's reader (the same libjpeg underneath) gives the same pixels;
    // both are close to what was encoded.
    const cv::Mat reference = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(reference.type(), CV_8UC1);
    int largest_difference = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        ASSERT_EQ(image.At(x, y), reference.at<std::uint8_t>(y, x)) << x << ", " << y;
        largest_difference = std::max(largest_difference, std::abs(image.At(x, y) - samples[y * width + x]));
      }
    }
    EXPECT_LE(largest_difference, 8);
  }
  // Named .png, still read as the JPEG it is.
  testing::WriteFileBytes(folder_ / "misnamed.png", EncodeJpeg(width, height, 1, samples, 90));
  EXPECT_EQ(ReadImageFile(folder_ / "misnamed.png").Size(), (core::ImageSize{width, height}));
}

TEST_F(ImageFileTest, ColourJpegsAreRejectedOrReadAsLuminance) {
  // Flat patches of known colour: the luminance is exact there (up to the
  // JPEG's rounding), away from the patches' edges.
  const int width = 64;
  const int height = 32;
  const int colours[4][3] = {{200, 30, 40}, {20, 180, 60}, {30, 50, 220}, {250, 240, 10}};
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int* colour = colours[(x / 16) % 4];
      rgb.insert(rgb.end(), {static_cast<std::uint8_t>(colour[0]), static_cast<std::uint8_t>(colour[1]),
                             static_cast<std::uint8_t>(colour[2])});
    }
  }
  for (const bool keep_rgb : {false, true}) {
    SCOPED_TRACE(keep_rgb ? "stored as RGB" : "stored as YCbCr");
    const fs::path path = folder_ / "colour.jpg";
    testing::WriteFileBytes(path, EncodeJpeg(width, height, 3, rgb, 98, false, keep_rgb));
    try {
      ReadImageFile(path);
      ADD_FAILURE() << "a colour JPEG was read as monochrome";
    } catch (const core::FileError& error) {
      EXPECT_EQ(error.path(), path);
      EXPECT_EQ(error.problem(), "is a colour image; opticap reads monochrome");
    }
    const core::Image grey = ReadGreyImageFile(path);
    ASSERT_EQ(grey.Format(), core::PixelFormat::kMono8);
    ASSERT_EQ(grey.Size(), (core::ImageSize{width, height}));
    for (int patch = 0; patch < 4; ++patch) {
      const int* colour = colours[patch];
      EXPECT_NEAR(grey.At(patch * 16 + 8, 16), BT601(colour[0], colour[1], colour[2]), 2) << patch;
    }
    // Exactly the BT.601 luminance of the decoded colours (OpenCV decodes
    // them): OpenCV's own grey reading of a YCbCr JPEG is its Y channel.
    const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    if (keep_rgb) {
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          const cv::Vec3b pixel = bgr.at<cv::Vec3b>(y, x);
          ASSERT_EQ(grey.At(x, y), BT601(pixel[2], pixel[1], pixel[0])) << x << ", " << y;
        }
      }
    } else {
      const cv::Mat reference = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) ASSERT_EQ(grey.At(x, y), reference.at<std::uint8_t>(y, x)) << x << ", " << y;
      }
    }
  }
  // CMYK: not converted.
  testing::WriteFileBytes(folder_ / "cmyk.jpg", EncodeJpeg(8, 8, 4, SmoothSamples(8, 8, 4), 90));
  EXPECT_THROW(ReadImageFile(folder_ / "cmyk.jpg"), core::FileError);
  try {
    ReadGreyImageFile(folder_ / "cmyk.jpg");
    ADD_FAILURE() << "a CMYK JPEG was read";
  } catch (const core::FileError& error) {
    EXPECT_NE(error.problem().find("CMYK"), std::string::npos) << error.problem();
  }
}

TEST_F(ImageFileTest, ColourPngsReadAsLuminance) {
  // OpenCV writes B, G, R (and alpha); 8 and 16 bits.
  cv::Mat bgr(3, 5, CV_8UC3);
  cv::Mat bgra(3, 5, CV_8UC4);
  cv::Mat deep(3, 5, CV_16UC3);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      const int r = (x * 61 + y * 17) % 256, g = (x * 23 + y * 89) % 256, b = (x * 131 + y * 7) % 256;
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(b, g, r);
      bgra.at<cv::Vec4b>(y, x) = cv::Vec4b(b, g, r, static_cast<std::uint8_t>(x * 60));
      deep.at<cv::Vec3w>(y, x) = cv::Vec3w(b * 257 + 3, g * 251, r * 255 + y);
    }
  }
  for (const cv::Mat& colour : {bgr, bgra, deep}) {
    SCOPED_TRACE(colour.channels());
    std::vector<std::uint8_t> png;
    cv::imencode(".png", colour, png);
    ExpectRejected(png, "is a colour image; opticap reads monochrome");
    const fs::path path = folder_ / "colour.png";
    testing::WriteFileBytes(path, png);
    const core::Image grey = ReadGreyImageFile(path);
    ASSERT_EQ(grey.Size(), (core::ImageSize{5, 3}));
    ASSERT_EQ(grey.Format(), colour.depth() == CV_16U ? core::PixelFormat::kMono16 : core::PixelFormat::kMono8);
    for (int y = 0; y < 3; ++y) {
      for (int x = 0; x < 5; ++x) {
        int b = 0, g = 0, r = 0;
        if (colour.depth() == CV_16U) {
          const cv::Vec3w pixel = colour.at<cv::Vec3w>(y, x);
          b = pixel[0], g = pixel[1], r = pixel[2];
        } else {
          const std::uint8_t* pixel = colour.ptr<std::uint8_t>(y) + x * colour.channels();
          b = pixel[0], g = pixel[1], r = pixel[2];
        }
        EXPECT_EQ(grey.At(x, y), BT601(r, g, b)) << x << ", " << y;
      }
    }
  }
  // A palette PNG (OpenCV writes none: built by hand), with a tRNS chunk
  // giving its entries transparency, which is ignored.
  const int palette[3][3] = {{255, 0, 0}, {12, 200, 90}, {250, 250, 250}};
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < 2; ++y) {
    raw.push_back(0);  // filter type None
    for (int x = 0; x < 3; ++x) raw.push_back(static_cast<std::uint8_t>((x + y) % 3));
  }
  std::vector<std::uint8_t> compressed(compressBound(static_cast<uLong>(raw.size())));
  uLongf compressed_size = static_cast<uLongf>(compressed.size());
  ASSERT_EQ(compress(compressed.data(), &compressed_size, raw.data(), static_cast<uLong>(raw.size())), Z_OK);
  compressed.resize(compressed_size);
  std::vector<std::uint8_t> indexed = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> header;
  AppendBigEndian32(header, 3);
  AppendBigEndian32(header, 2);
  header.insert(header.end(), {8, 3, 0, 0, 0});
  AppendChunk(indexed, "IHDR", header);
  std::vector<std::uint8_t> entries;
  for (const auto& entry : palette) {
    for (const int level : entry) entries.push_back(static_cast<std::uint8_t>(level));
  }
  AppendChunk(indexed, "PLTE", entries);
  AppendChunk(indexed, "tRNS", {0, 128});
  AppendChunk(indexed, "IDAT", compressed);
  AppendChunk(indexed, "IEND", {});
  ExpectRejected(indexed, "is a colour image; opticap reads monochrome");
  testing::WriteFileBytes(folder_ / "palette.png", indexed);
  const core::Image from_palette = ReadGreyImageFile(folder_ / "palette.png");
  ASSERT_EQ(from_palette.Size(), (core::ImageSize{3, 2}));
  ASSERT_EQ(from_palette.Format(), core::PixelFormat::kMono8);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const int* entry = palette[(x + y) % 3];
      EXPECT_EQ(from_palette.At(x, y), BT601(entry[0], entry[1], entry[2])) << x << ", " << y;
    }
  }

  // Grey PNGs read as ReadImageFile reads them.
  const core::Image image = testing::RandomImage({9, 4}, core::PixelFormat::kMono16, 5);
  WritePng(image, folder_ / "grey.png");
  EXPECT_TRUE(ReadGreyImageFile(folder_ / "grey.png") == ReadImageFile(folder_ / "grey.png"));
}

TEST_F(ImageFileTest, DamagedJpegsAreFileErrors) {
  const int width = 48;
  const int height = 40;
  for (const bool progressive : {false, true}) {
    SCOPED_TRACE(progressive ? "progressive" : "baseline");
    const std::vector<std::uint8_t> good =
        EncodeJpeg(width, height, 1, SmoothSamples(width, height, 1), 90, progressive);
    ASSERT_GT(good.size(), 300u);
    // Truncated anywhere, including just before the end-of-image marker:
    // libjpeg would make up the rest; opticap reports the file.
    for (const std::size_t length : {std::size_t{3}, std::size_t{4}, std::size_t{20}, std::size_t{200},
                                     good.size() / 2, good.size() - 2}) {
      SCOPED_TRACE(length);
      const fs::path path = folder_ / "cut.jpg";
      testing::WriteFileBytes(path, std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<long>(length)));
      for (const bool grey : {false, true}) {
        try {
          grey ? ReadGreyImageFile(path) : ReadImageFile(path);
          ADD_FAILURE() << "a truncated JPEG was read";
        } catch (const core::FileError& error) {
          EXPECT_EQ(error.path(), path);
          EXPECT_NE(error.problem().find("JPEG"), std::string::npos) << error.problem();
        }
      }
    }
  }
  // Junk after the start-of-image marker; a header claiming a huge image.
  std::vector<std::uint8_t> junk = {0xFF, 0xD8, 0xFF};
  for (int i = 0; i < 100; ++i) junk.push_back(static_cast<std::uint8_t>(i * 37));
  ExpectRejected(junk, "corrupt or truncated JPEG file");
  std::vector<std::uint8_t> huge = EncodeJpeg(width, height, 1, SmoothSamples(width, height, 1), 90);
  bool patched = false;
  for (std::size_t i = 0; i + 8 < huge.size() && !patched; ++i) {
    if (huge[i] == 0xFF && huge[i + 1] == 0xC0) {  // start of frame: length, precision, height, width
      huge[i + 5] = 0x7F, huge[i + 6] = 0xFF, huge[i + 7] = 0x7F, huge[i + 8] = 0xFF;
      patched = true;
    }
  }
  ASSERT_TRUE(patched);
  ExpectRejected(huge, "");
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
  ExpectRejected(std::vector<std::uint8_t>(text.begin(), text.end()), "is not a PNG, PGM or JPEG image");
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

// RGB pictures: OpenCV reads back every pixel (it gives B, G, R), the file is
// an RGB PNG (colour type 2, 8 bits), the same pixels give the same bytes,
// and the temporary file does not stay behind.
TEST_F(ImageFileTest, RgbPngIsWhatOpenCvReads) {
  const int width = 37;  // odd: rows are not a multiple of 4 bytes
  const int height = 23;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width * height * 3));
  std::uint32_t state = 12345;
  for (std::uint8_t& byte : rgb) {
    state = state * 1664525u + 1013904223u;
    byte = static_cast<std::uint8_t>(state >> 24);
  }
  for (const int level : {0, 6, 9}) {
    const fs::path path = folder_ / ("rgb" + std::to_string(level) + ".png");
    WriteRgbPng(width, height, rgb, path, level);
    const std::vector<std::uint8_t> bytes = testing::FileBytes(path);
    ASSERT_GT(bytes.size(), 33u);
    EXPECT_EQ(bytes[24], 8);  // IHDR bit depth
    EXPECT_EQ(bytes[25], 2);  // IHDR colour type: RGB
    const cv::Mat read = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(read.type(), CV_8UC3);
    ASSERT_EQ(read.cols, width);
    ASSERT_EQ(read.rows, height);
    int differences = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const cv::Vec3b bgr = read.at<cv::Vec3b>(y, x);
        const std::size_t at = static_cast<std::size_t>((y * width + x) * 3);
        differences += bgr[2] != rgb[at] || bgr[1] != rgb[at + 1] || bgr[0] != rgb[at + 2];
      }
    }
    EXPECT_EQ(differences, 0) << "level " << level;
    WriteRgbPng(width, height, rgb, folder_ / "again.png", level);
    EXPECT_EQ(testing::FileBytes(folder_ / "again.png"), bytes);
  }
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(folder_)) ++files;
  EXPECT_EQ(files, 4);
}

TEST_F(ImageFileTest, RgbWriteChecksItsArguments) {
  const std::vector<std::uint8_t> rgb(4 * 3 * 3, 200);
  EXPECT_THROW(WriteRgbPng(0, 3, {}, folder_ / "x.png"), core::FileError);
  EXPECT_THROW(WriteRgbPng(4, 3, std::span(rgb).first(rgb.size() - 1), folder_ / "x.png"), core::FileError);
  EXPECT_THROW(WriteRgbPng(3, 3, rgb, folder_ / "x.png"), core::FileError);
  EXPECT_THROW(WriteRgbPng(4, 3, rgb, folder_ / "x.png", 10), core::FileError);
  try {
    WriteRgbPng(4, 3, rgb, folder_ / "missing" / "x.png");
    ADD_FAILURE() << "no error for a missing folder";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), folder_ / "missing" / "x.png");
  }
  EXPECT_FALSE(fs::exists(folder_ / "x.png"));
  WriteRgbPng(4, 3, rgb, folder_ / "x.png");
  EXPECT_TRUE(fs::exists(folder_ / "x.png"));
}

}  // namespace
}  // namespace opticap::io

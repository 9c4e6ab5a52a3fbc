#include "frame_payload_codec.h"

#include <cstdint>

#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"

namespace opticap::io {
namespace {

// A dark frame with a few bright discs (markers), a hot pixel, pixels on
// the borders and a row of isolated noise: what a marker camera delivers.
core::Image SparseImage(core::ImageSize size, core::PixelFormat format) {
  core::Image image(size, format);
  const int max = core::MaxGreyLevel(format);
  const auto set = [&](int x, int y, int value) {
    if (x < 0 || y < 0 || x >= image.Width() || y >= image.Height()) return;
    if (format == core::PixelFormat::kMono16) {
      image.Row16(y)[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(value);
    } else {
      image.Row8(y)[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(value);
    }
  };
  const int centres[][2] = {{40, 30}, {200, 100}, {201, 108}, {image.Width() - 3, image.Height() - 2}};
  for (const auto& centre : centres) {
    for (int dy = -6; dy <= 6; ++dy) {
      for (int dx = -6; dx <= 6; ++dx) {
        const int r2 = dx * dx + dy * dy;
        if (r2 <= 36) set(centre[0] + dx, centre[1] + dy, max - r2 * (max / 40));
      }
    }
  }
  set(0, 0, 1);
  set(image.Width() - 1, 0, max);
  set(5, 60, 3);
  set(7, 60, 4);  // a gap of one zero inside a run
  for (int x = 0; x < image.Width(); x += 5) set(x, 70, 1 + x % 7);
  return image;
}

void ExpectRoundTrip(const core::Image& image, FramePayloadEncoding expected_encoding) {
  std::vector<std::uint8_t> payload;
  const FramePayloadEncoding encoding = EncodeFramePayload(image, payload);
  EXPECT_EQ(encoding, expected_encoding);
  EXPECT_LE(payload.size(), RawPayloadSize(image.Size(), image.Format()));
  core::Image decoded(image.Size(), image.Format());
  DecodeFramePayload(encoding, payload, decoded);
  EXPECT_TRUE(decoded == image);

  // Both encodings are lossless, whichever the writer would choose.
  for (const FramePayloadEncoding forced : {FramePayloadEncoding::kRaw, FramePayloadEncoding::kZeroRuns}) {
    if (forced == FramePayloadEncoding::kRaw) {
      EncodeRawPayload(image, payload);
    } else {
      EncodeZeroRunPayload(image, payload);
    }
    core::Image again(image.Size(), image.Format());
    DecodeFramePayload(forced, payload, again);
    EXPECT_TRUE(again == image) << static_cast<int>(forced);
  }
}

TEST(FramePayloadCodec, LosslessOnNoisyImages) {
  for (const core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
    ExpectRoundTrip(testing::RandomImage({641, 97}, format, 1), FramePayloadEncoding::kRaw);
    ExpectRoundTrip(testing::RandomImage({1, 1}, format, 2), FramePayloadEncoding::kRaw);
  }
}

TEST(FramePayloadCodec, LosslessAndSmallOnSparseImages) {
  for (const core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
    const core::Image image = SparseImage({1280, 1024}, format);
    ExpectRoundTrip(image, FramePayloadEncoding::kZeroRuns);
    std::vector<std::uint8_t> payload;
    EncodeZeroRunPayload(image, payload);
    const double ratio = static_cast<double>(RawPayloadSize(image.Size(), image.Format())) / payload.size();
    EXPECT_GT(ratio, 100.0);
    RecordProperty(format == core::PixelFormat::kMono8 ? "mono8_ratio" : "mono16_ratio", std::to_string(ratio));
  }
  // All black, all white, a single column.
  core::Image black({320, 240}, core::PixelFormat::kMono8);
  ExpectRoundTrip(black, FramePayloadEncoding::kZeroRuns);
  std::vector<std::uint8_t> payload;
  EncodeZeroRunPayload(black, payload);
  EXPECT_EQ(payload.size(), 240u);  // one zero run count per row
  core::Image white({320, 240}, core::PixelFormat::kMono16);
  for (int y = 0; y < 240; ++y) {
    for (std::uint16_t& value : white.Row16(y)) value = 65535;
  }
  ExpectRoundTrip(white, FramePayloadEncoding::kRaw);
  // One pixel wide: a run costs more than the pixel, so raw wins.
  ExpectRoundTrip(SparseImage({1, 200}, core::PixelFormat::kMono8), FramePayloadEncoding::kRaw);
}

TEST(FramePayloadCodec, MalformedPayloadsAreErrors) {
  core::Image image({8, 2}, core::PixelFormat::kMono8);
  const auto expect_error = [&](FramePayloadEncoding encoding, std::vector<std::uint8_t> payload) {
    EXPECT_THROW(DecodeFramePayload(encoding, payload, image), core::Error);
  };
  expect_error(FramePayloadEncoding::kRaw, std::vector<std::uint8_t>(15, 1));
  expect_error(FramePayloadEncoding::kRaw, std::vector<std::uint8_t>(17, 1));
  expect_error(FramePayloadEncoding::kZeroRuns, {});                        // no rows
  expect_error(FramePayloadEncoding::kZeroRuns, {0});                       // one row of two
  expect_error(FramePayloadEncoding::kZeroRuns, {0, 0, 0});                 // a byte left over
  expect_error(FramePayloadEncoding::kZeroRuns, {1, 7, 2, 9, 9, 0});        // run past the row's end
  expect_error(FramePayloadEncoding::kZeroRuns, {1, 0, 0, 0});              // empty run
  expect_error(FramePayloadEncoding::kZeroRuns, {9, 0, 1, 5, 0});           // more runs than pixels
  expect_error(FramePayloadEncoding::kZeroRuns, {1, 0, 3, 5, 5});           // pixels missing
  expect_error(FramePayloadEncoding::kZeroRuns, {1, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01});  // varint too long
  expect_error(FramePayloadEncoding::kZeroRuns, {1, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F, 1, 5, 0});  // huge gap
  expect_error(static_cast<FramePayloadEncoding>(7), {0, 0});
  std::vector<std::uint8_t> good = {2, 1, 2, 5, 6, 2, 1, 7, 0};
  DecodeFramePayload(FramePayloadEncoding::kZeroRuns, good, image);
  EXPECT_EQ(image.At(0, 0), 0);
  EXPECT_EQ(image.At(1, 0), 5);
  EXPECT_EQ(image.At(2, 0), 6);
  EXPECT_EQ(image.At(5, 0), 7);
  EXPECT_EQ(image.At(6, 0), 0);
}

}  // namespace
}  // namespace opticap::io

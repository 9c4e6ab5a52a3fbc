#include "opticap/core/image.h"

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

TEST(Image, NewImagesAreBlackAndRowsAddressTheirPixels) {
  Image image({4, 3}, PixelFormat::kMono8);
  EXPECT_EQ(image.Bytes().size(), 12u);
  for (std::uint8_t value : image.Bytes()) EXPECT_EQ(value, 0);
  image.Row8(2)[1] = 200;
  EXPECT_EQ(image.At(1, 2), 200);
  EXPECT_EQ(image.Bytes()[2 * 4 + 1], 200);
}

TEST(Image, Mono16HoldsTheFullRange) {
  Image image({2, 2}, PixelFormat::kMono16);
  EXPECT_EQ(image.Bytes().size(), 8u);
  image.Row16(1)[0] = 65535;
  EXPECT_EQ(image.At(0, 1), 65535);
  EXPECT_EQ(MaxGreyLevel(image.Format()), 65535);
}

TEST(Image, ImagesCompareByPixels) {
  Image a({2, 1}, PixelFormat::kMono8);
  Image b({2, 1}, PixelFormat::kMono8);
  EXPECT_EQ(a, b);
  b.Row8(0)[1] = 1;
  EXPECT_NE(a, b);
}

TEST(Image, NonPositiveSizeIsAnError) {
  EXPECT_THROW(Image({0, 5}, PixelFormat::kMono8), Error);
}

}  // namespace
}  // namespace opticap::core

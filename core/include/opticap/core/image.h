#pragma once
// A monochrome image as cameras deliver it: Mono8 or Mono16 pixels, rows top
// to bottom, no padding between rows. Pixel (0,0) is the top-left pixel; its
// centre is at (0,0) in the OpenCV pixel convention (docs/conventions.md).

#include <cstdint>
#include <span>
#include <vector>

#include "opticap/core/camera.h"

namespace opticap::core {

enum class PixelFormat : std::uint8_t {
  kMono8,   // one byte per pixel
  kMono16,  // two bytes per pixel, native byte order, full 16-bit range
};

int BytesPerPixel(PixelFormat format);
// The largest grey level of a format: 255 or 65535.
int MaxGreyLevel(PixelFormat format);

class Image {
 public:
  Image() = default;
  // A black image. Throws Error when a side is not positive.
  Image(ImageSize size, PixelFormat format);

  ImageSize Size() const { return size_; }
  int Width() const { return size_.width_px; }
  int Height() const { return size_.height_px; }
  PixelFormat Format() const { return format_; }
  bool Empty() const { return pixels8_.empty() && pixels16_.empty(); }

  // Row `y` of a Mono8 / Mono16 image (the format must match).
  std::span<std::uint8_t> Row8(int y);
  std::span<const std::uint8_t> Row8(int y) const;
  std::span<std::uint16_t> Row16(int y);
  std::span<const std::uint16_t> Row16(int y) const;

  // Grey level at (x, y), either format.
  int At(int x, int y) const;

  // All pixels, rows outer; Width() * Height() * BytesPerPixel(Format()) bytes.
  std::span<std::uint8_t> Bytes();
  std::span<const std::uint8_t> Bytes() const;

  friend bool operator==(const Image&, const Image&) = default;

 private:
  ImageSize size_;
  PixelFormat format_ = PixelFormat::kMono8;
  std::vector<std::uint8_t> pixels8_;    // Mono8
  std::vector<std::uint16_t> pixels16_;  // Mono16
};

}  // namespace opticap::core

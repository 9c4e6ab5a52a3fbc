#include "opticap/core/image.h"

#include <string>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

std::size_t PixelCount(ImageSize size) {
  return static_cast<std::size_t>(size.width_px) * static_cast<std::size_t>(size.height_px);
}

}  // namespace

int BytesPerPixel(PixelFormat format) { return format == PixelFormat::kMono16 ? 2 : 1; }

int MaxGreyLevel(PixelFormat format) { return format == PixelFormat::kMono16 ? 65535 : 255; }

Image::Image(ImageSize size, PixelFormat format) : size_(size), format_(format) {
  if (size.width_px <= 0 || size.height_px <= 0) {
    throw Error("image size " + std::to_string(size.width_px) + "x" +
                std::to_string(size.height_px) + " is not positive");
  }
  if (format == PixelFormat::kMono16) {
    pixels16_.assign(PixelCount(size), 0);
  } else {
    pixels8_.assign(PixelCount(size), 0);
  }
}

std::span<std::uint8_t> Image::Row8(int y) {
  return std::span<std::uint8_t>(pixels8_).subspan(
      static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width_px),
      static_cast<std::size_t>(size_.width_px));
}

std::span<const std::uint8_t> Image::Row8(int y) const {
  return std::span<const std::uint8_t>(pixels8_).subspan(
      static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width_px),
      static_cast<std::size_t>(size_.width_px));
}

std::span<std::uint16_t> Image::Row16(int y) {
  return std::span<std::uint16_t>(pixels16_).subspan(
      static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width_px),
      static_cast<std::size_t>(size_.width_px));
}

std::span<const std::uint16_t> Image::Row16(int y) const {
  return std::span<const std::uint16_t>(pixels16_).subspan(
      static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.width_px),
      static_cast<std::size_t>(size_.width_px));
}

int Image::At(int x, int y) const {
  if (format_ == PixelFormat::kMono16) return Row16(y)[static_cast<std::size_t>(x)];
  return Row8(y)[static_cast<std::size_t>(x)];
}

std::span<std::uint8_t> Image::Bytes() {
  if (format_ == PixelFormat::kMono16) {
    return {reinterpret_cast<std::uint8_t*>(pixels16_.data()), pixels16_.size() * 2};
  }
  return pixels8_;
}

std::span<const std::uint8_t> Image::Bytes() const {
  if (format_ == PixelFormat::kMono16) {
    return {reinterpret_cast<const std::uint8_t*>(pixels16_.data()), pixels16_.size() * 2};
  }
  return pixels8_;
}

}  // namespace opticap::core

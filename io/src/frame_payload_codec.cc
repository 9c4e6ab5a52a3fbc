#include "frame_payload_codec.h"

#include <algorithm>
#include <string>

#include "opticap/core/error.h"

namespace opticap::io {
namespace {

void AppendVarint(std::uint32_t value, std::vector<std::uint8_t>& out) {
  while (value >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(value | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(value));
}

// Reads the pixels of one row as grey levels, whatever the format.
template <typename Pixel>
void EncodeZeroRunRows(const core::Image& image, std::span<const Pixel> (core::Image::*row_of)(int) const,
                       std::vector<std::uint8_t>& out) {
  constexpr int kBytes = sizeof(Pixel);
  // Zeros inside a run cost kBytes each; ending the run and starting another
  // costs about two bytes (a gap and a length). So a run goes on across
  // gaps of up to kMergeGap zeros.
  constexpr int kMergeGap = 2 / kBytes;
  const int width = image.Width();
  std::vector<std::pair<int, int>> runs;  // begin, end (exclusive)
  for (int y = 0; y < image.Height(); ++y) {
    const std::span<const Pixel> row = (image.*row_of)(y);
    runs.clear();
    int x = 0;
    while (x < width) {
      while (x < width && row[static_cast<std::size_t>(x)] == 0) ++x;
      if (x == width) break;
      const int begin = x;
      int end = x;
      while (x < width) {
        if (row[static_cast<std::size_t>(x)] != 0) {
          end = ++x;
          continue;
        }
        int zeros_end = x;
        while (zeros_end < width && row[static_cast<std::size_t>(zeros_end)] == 0) ++zeros_end;
        if (zeros_end == width || zeros_end - x > kMergeGap) break;
        x = zeros_end;
      }
      runs.emplace_back(begin, end);
      x = end;
    }
    AppendVarint(static_cast<std::uint32_t>(runs.size()), out);
    int previous_end = 0;
    for (const auto& [begin, end] : runs) {
      AppendVarint(static_cast<std::uint32_t>(begin - previous_end), out);
      AppendVarint(static_cast<std::uint32_t>(end - begin), out);
      for (int i = begin; i < end; ++i) {
        const unsigned value = row[static_cast<std::size_t>(i)];
        out.push_back(static_cast<std::uint8_t>(value & 0xFF));
        if constexpr (kBytes == 2) out.push_back(static_cast<std::uint8_t>(value >> 8));
      }
      previous_end = end;
    }
  }
}

class PayloadCursor {
 public:
  explicit PayloadCursor(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}

  std::uint32_t Varint(const char* what) {
    std::uint32_t value = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (at_ >= bytes_.size()) Fail(std::string("ends inside a ") + what);
      const std::uint8_t byte = bytes_[at_++];
      if (shift == 28 && (byte & 0xF0) != 0) Fail(std::string(what) + " does not fit 32 bits");
      value |= static_cast<std::uint32_t>(byte & 0x7F) << shift;
      if ((byte & 0x80) == 0) return value;
    }
    Fail(std::string(what) + " does not fit 32 bits");
  }

  std::span<const std::uint8_t> Take(std::size_t count) {
    if (bytes_.size() - at_ < count) Fail("ends inside a run of pixels");
    const std::span<const std::uint8_t> taken = bytes_.subspan(at_, count);
    at_ += count;
    return taken;
  }

  std::size_t Remaining() const { return bytes_.size() - at_; }
  std::size_t Position() const { return at_; }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw core::Error("pixel data " + problem + " (payload byte " + std::to_string(at_) + ")");
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

template <typename Pixel>
void DecodeZeroRunRows(PayloadCursor& cursor, core::Image& image, std::span<Pixel> (core::Image::*row_of)(int)) {
  constexpr std::size_t kBytes = sizeof(Pixel);
  const std::uint32_t width = static_cast<std::uint32_t>(image.Width());
  for (int y = 0; y < image.Height(); ++y) {
    const std::span<Pixel> row = (image.*row_of)(y);
    const std::uint32_t run_count = cursor.Varint("run count");
    if (run_count > width) cursor.Fail("row " + std::to_string(y) + " has more runs than pixels");
    std::uint32_t x = 0;
    for (std::uint32_t run = 0; run < run_count; ++run) {
      const std::uint32_t gap = cursor.Varint("run gap");
      const std::uint32_t length = cursor.Varint("run length");
      if (length == 0) cursor.Fail("row " + std::to_string(y) + " has an empty run");
      if (gap > width - x || length > width - x - gap) {
        cursor.Fail("row " + std::to_string(y) + " has a run past the end of the row");
      }
      x += gap;
      const std::span<const std::uint8_t> values = cursor.Take(static_cast<std::size_t>(length) * kBytes);
      for (std::uint32_t i = 0; i < length; ++i) {
        if constexpr (kBytes == 2) {
          row[x + i] = static_cast<Pixel>(values[2 * i] | (values[2 * i + 1] << 8));
        } else {
          row[x + i] = values[i];
        }
      }
      x += length;
    }
  }
}

}  // namespace

std::size_t RawPayloadSize(core::ImageSize size, core::PixelFormat format) {
  return static_cast<std::size_t>(size.width_px) * static_cast<std::size_t>(size.height_px) *
         static_cast<std::size_t>(core::BytesPerPixel(format));
}

void EncodeRawPayload(const core::Image& image, std::vector<std::uint8_t>& payload) {
  payload.clear();
  payload.reserve(RawPayloadSize(image.Size(), image.Format()));
  if (image.Format() == core::PixelFormat::kMono16) {
    for (int y = 0; y < image.Height(); ++y) {
      for (const std::uint16_t value : image.Row16(y)) {
        payload.push_back(static_cast<std::uint8_t>(value & 0xFF));
        payload.push_back(static_cast<std::uint8_t>(value >> 8));
      }
    }
  } else {
    const std::span<const std::uint8_t> bytes = image.Bytes();
    payload.assign(bytes.begin(), bytes.end());
  }
}

void EncodeZeroRunPayload(const core::Image& image, std::vector<std::uint8_t>& payload) {
  payload.clear();
  if (image.Format() == core::PixelFormat::kMono16) {
    EncodeZeroRunRows<std::uint16_t>(image, &core::Image::Row16, payload);
  } else {
    EncodeZeroRunRows<std::uint8_t>(image, &core::Image::Row8, payload);
  }
}

FramePayloadEncoding EncodeFramePayload(const core::Image& image, std::vector<std::uint8_t>& payload) {
  EncodeZeroRunPayload(image, payload);
  if (payload.size() < RawPayloadSize(image.Size(), image.Format())) return FramePayloadEncoding::kZeroRuns;
  EncodeRawPayload(image, payload);
  return FramePayloadEncoding::kRaw;
}

void DecodeFramePayload(FramePayloadEncoding encoding, std::span<const std::uint8_t> payload, core::Image& image) {
  const bool mono16 = image.Format() == core::PixelFormat::kMono16;
  if (encoding == FramePayloadEncoding::kRaw) {
    if (payload.size() != RawPayloadSize(image.Size(), image.Format())) {
      throw core::Error("raw pixel data of " + std::to_string(payload.size()) + " bytes, expected " +
                        std::to_string(RawPayloadSize(image.Size(), image.Format())));
    }
    if (mono16) {
      std::size_t at = 0;
      for (int y = 0; y < image.Height(); ++y) {
        for (std::uint16_t& value : image.Row16(y)) {
          value = static_cast<std::uint16_t>(payload[at] | (payload[at + 1] << 8));
          at += 2;
        }
      }
    } else {
      std::copy(payload.begin(), payload.end(), image.Bytes().begin());
    }
    return;
  }
  if (encoding != FramePayloadEncoding::kZeroRuns) throw core::Error("unknown pixel encoding");
  const std::span<std::uint8_t> bytes = image.Bytes();
  std::fill(bytes.begin(), bytes.end(), std::uint8_t{0});
  PayloadCursor cursor(payload);
  if (mono16) {
    DecodeZeroRunRows<std::uint16_t>(cursor, image, &core::Image::Row16);
  } else {
    DecodeZeroRunRows<std::uint8_t>(cursor, image, &core::Image::Row8);
  }
  if (cursor.Remaining() != 0) cursor.Fail("has " + std::to_string(cursor.Remaining()) + " bytes after the last row");
}

}  // namespace opticap::io

#pragma once
// The pixel payload of a frame recording's record (docs/formats.md, "Frame
// recording"): raw rows, or rows as runs of non-zero pixels between implicit
// zeros. Both are lossless; the zero-run form shrinks the mostly dark images
// of reflective markers by one to two orders of magnitude.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "opticap/core/image.h"

namespace opticap::io {

enum class FramePayloadEncoding : std::uint8_t {
  kRaw = 0,       // rows top to bottom, Mono16 little-endian
  kZeroRuns = 1,  // per row: run count, then (gap, length, pixels) per run
};

// Bytes of the raw payload: width × height × bytes per pixel.
std::size_t RawPayloadSize(core::ImageSize size, core::PixelFormat format);

// `image` in the given encoding into `payload` (replacing its content).
void EncodeRawPayload(const core::Image& image, std::vector<std::uint8_t>& payload);
void EncodeZeroRunPayload(const core::Image& image, std::vector<std::uint8_t>& payload);
// The smaller of the two: zero runs unless they are no smaller than raw.
FramePayloadEncoding EncodeFramePayload(const core::Image& image, std::vector<std::uint8_t>& payload);

// Decodes `payload` into `image`, which has the frame's size and format.
// Throws core::Error saying what is wrong when the payload does not decode
// to exactly one image (runs past a row's end, bytes missing or left over).
void DecodeFramePayload(FramePayloadEncoding encoding, std::span<const std::uint8_t> payload, core::Image& image);

}  // namespace opticap::io

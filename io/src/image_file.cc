#include "opticap/io/image_file.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {
namespace {

constexpr std::int64_t kMaxSide = 1 << 15;
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;
// zlib's deflate cannot shrink data by more than about 1032:1, so a PNG
// claiming more raw bytes than this per byte of file is lying about its size.
constexpr std::int64_t kMaxDeflateRatio = 1100;

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::uint8_t kPngEnd[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};

const char* const kColourProblem = "is a colour image; opticap reads monochrome";

struct Header {
  std::int64_t width = 0;
  std::int64_t height = 0;
  int bytes_per_pixel = 1;
};

std::uint32_t BigEndian32(const std::uint8_t* bytes) {
  return (std::uint32_t{bytes[0]} << 24) | (std::uint32_t{bytes[1]} << 16) | (std::uint32_t{bytes[2]} << 8) |
         std::uint32_t{bytes[3]};
}

void CheckSides(const std::filesystem::path& path, const Header& header) {
  if (header.width <= 0 || header.height <= 0) throw core::FileError(path, "image has no pixels");
  if (header.width > kMaxSide || header.height > kMaxSide || header.width * header.height > kMaxPixels) {
    throw core::FileError(path, "image of " + std::to_string(header.width) + " x " + std::to_string(header.height) +
                                    " pixels is larger than opticap reads");
  }
}

Header CheckPng(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  // Signature, IHDR chunk (length 13, type, 13 bytes of data, CRC), IEND.
  if (bytes.size() < 8 + 25 + 12) throw core::FileError(path, "truncated PNG file");
  if (BigEndian32(&bytes[8]) != 13 || std::memcmp(&bytes[12], "IHDR", 4) != 0) {
    throw core::FileError(path, "PNG file does not start with an IHDR chunk");
  }
  Header header;
  header.width = BigEndian32(&bytes[16]);
  header.height = BigEndian32(&bytes[20]);
  const int bit_depth = bytes[24];
  const int colour_type = bytes[25];
  switch (colour_type) {
    case 0: break;  // grey
    case 4: throw core::FileError(path, "is a grey image with an alpha channel; opticap reads monochrome");
    case 2:
    case 3:
    case 6: throw core::FileError(path, kColourProblem);
    default: throw core::FileError(path, "PNG colour type " + std::to_string(colour_type) + " is not valid");
  }
  if (bit_depth != 1 && bit_depth != 2 && bit_depth != 4 && bit_depth != 8 && bit_depth != 16) {
    throw core::FileError(path, "PNG bit depth " + std::to_string(bit_depth) + " is not valid");
  }
  header.bytes_per_pixel = bit_depth == 16 ? 2 : 1;
  CheckSides(path, header);
  const std::int64_t raw_bytes = header.width * header.height * header.bytes_per_pixel;
  if (raw_bytes > kMaxDeflateRatio * static_cast<std::int64_t>(bytes.size()) + 65536) {
    throw core::FileError(path, "truncated PNG file (too small for " + std::to_string(header.width) + " x " +
                                    std::to_string(header.height) + " pixels)");
  }
  if (std::memcmp(bytes.data() + bytes.size() - 12, kPngEnd, 12) != 0) {
    throw core::FileError(path, "truncated PNG file (no IEND chunk at the end)");
  }
  return header;
}

// The next header token of a PGM file: skips white space and # comments.
bool NextPgmToken(const std::vector<std::uint8_t>& bytes, std::size_t& at, std::int64_t& value) {
  const auto is_space = [](std::uint8_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; };
  while (at < bytes.size()) {
    if (is_space(bytes[at])) {
      ++at;
    } else if (bytes[at] == '#') {
      while (at < bytes.size() && bytes[at] != '\n' && bytes[at] != '\r') ++at;
    } else {
      break;
    }
  }
  if (at >= bytes.size() || bytes[at] < '0' || bytes[at] > '9') return false;
  value = 0;
  while (at < bytes.size() && bytes[at] >= '0' && bytes[at] <= '9') {
    value = value * 10 + (bytes[at] - '0');
    if (value > (std::int64_t{1} << 40)) return false;
    ++at;
  }
  return true;
}

Header CheckPgm(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  const bool binary = bytes[1] == '5';
  std::size_t at = 2;
  Header header;
  std::int64_t max_value = 0;
  if (!NextPgmToken(bytes, at, header.width) || !NextPgmToken(bytes, at, header.height) ||
      !NextPgmToken(bytes, at, max_value)) {
    throw core::FileError(path, "PGM header is truncated or not numbers");
  }
  if (max_value < 1 || max_value > 65535) {
    throw core::FileError(path, "PGM maximum grey level " + std::to_string(max_value) + " is not in 1..65535");
  }
  header.bytes_per_pixel = max_value > 255 ? 2 : 1;
  CheckSides(path, header);
  const std::int64_t pixels = header.width * header.height;
  // Binary: one white-space byte, then the pixels. ASCII: at least a digit
  // and a separator per pixel.
  const std::int64_t remaining = static_cast<std::int64_t>(bytes.size() - at);
  const std::int64_t needed = binary ? 1 + pixels * header.bytes_per_pixel : 2 * pixels - 1;
  if (remaining < needed) throw core::FileError(path, "truncated PGM file");
  return header;
}

std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& path) {
  std::error_code status;
  const std::filesystem::file_status file = std::filesystem::status(path, status);
  if (!std::filesystem::exists(file)) throw core::FileError(path, "no such file");
  if (std::filesystem::is_directory(file)) throw core::FileError(path, "is a folder, not an image file");
  if (!std::filesystem::is_regular_file(file)) throw core::FileError(path, "is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, status);
  if (status) throw core::FileError(path, "cannot read its size: " + status.message());
  if (size > (std::uintmax_t{1} << 31)) throw core::FileError(path, "is larger than an image file opticap reads");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw core::FileError(path, "cannot be opened");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  stream.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(stream.gcount()) != size) throw core::FileError(path, "cannot be read");
  return bytes;
}

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

}  // namespace

core::Image ReadImageFile(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = ReadBytes(path);
  Header header;
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
    header = CheckPng(path, bytes);
  } else if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    header = CheckPgm(path, bytes);
  } else if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '6' || bytes[1] == '3')) {
    throw core::FileError(path, kColourProblem);
  } else {
    throw core::FileError(path, "is not a PNG or PGM image");
  }

  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<std::uint8_t*>(bytes.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& error) {
    throw core::FileError(path, "cannot decode the image: " + OneLine(error.what()));
  }
  if (decoded.empty()) throw core::FileError(path, "corrupt or truncated image data");
  if (decoded.channels() != 1) throw core::FileError(path, kColourProblem);
  if (decoded.cols != header.width || decoded.rows != header.height) {
    throw core::FileError(path, "decoded image size differs from its header");
  }
  core::PixelFormat format;
  if (decoded.depth() == CV_8U) {
    format = core::PixelFormat::kMono8;
  } else if (decoded.depth() == CV_16U) {
    format = core::PixelFormat::kMono16;
  } else {
    throw core::FileError(path, "pixels are neither 8- nor 16-bit unsigned");
  }

  core::Image image({decoded.cols, decoded.rows}, format);
  const std::size_t row_bytes = static_cast<std::size_t>(decoded.cols) * static_cast<std::size_t>(BytesPerPixel(format));
  const std::span<std::uint8_t> pixels = image.Bytes();
  for (int y = 0; y < decoded.rows; ++y) {
    std::memcpy(pixels.data() + static_cast<std::size_t>(y) * row_bytes, decoded.ptr(y), row_bytes);
  }
  return image;
}

void WritePng(const core::Image& image, const std::filesystem::path& path, int compression_level) {
  if (image.Empty()) throw core::FileError(path, "cannot write an empty image");
  if (compression_level < 0 || compression_level > 9) {
    throw core::FileError(path, "PNG compression level " + std::to_string(compression_level) + " is not in 0..9");
  }
  const int type = image.Format() == core::PixelFormat::kMono16 ? CV_16UC1 : CV_8UC1;
  const cv::Mat pixels(image.Height(), image.Width(), type, const_cast<std::uint8_t*>(image.Bytes().data()));
  std::vector<std::uint8_t> encoded;
  try {
    if (!cv::imencode(".png", pixels, encoded, {cv::IMWRITE_PNG_COMPRESSION, compression_level})) {
      throw core::FileError(path, "OpenCV could not encode the PNG");
    }
  } catch (const cv::Exception& error) {
    throw core::FileError(path, "cannot encode the PNG: " + OneLine(error.what()));
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(encoded.size()));
  });
}

}  // namespace opticap::io

#include "opticap/io/image_file.h"

#include <png.h>
// jpeglib.h needs size_t and FILE declared first.
#include <cstddef>
#include <cstdio>
#include <jerror.h>
#include <jpeglib.h>

#include <bit>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <string>
#include <system_error>
#include <vector>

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

// Whether a colour image is refused (ReadImageFile) or turned grey
// (ReadGreyImageFile).
enum class ColourImages { kReject, kToGrey };

struct Header {
  std::int64_t width = 0;
  std::int64_t height = 0;
  int bytes_per_pixel = 1;  // of the image read (1 or 2)
  int png_bit_depth = 8;    // 1, 2, 4, 8 or 16 (PNG only)
  int png_colour_type = 0;  // PNG only
};

// BT.601 luminance of gamma-encoded R, G, B, rounded to the nearest level.
std::uint32_t Luminance(std::uint32_t r, std::uint32_t g, std::uint32_t b) {
  return (299 * r + 587 * g + 114 * b + 500) / 1000;
}

// Where the pixels of a PGM file start, and how they are stored.
struct PgmLayout {
  Header header;
  bool binary = true;
  std::int64_t max_value = 255;
  std::size_t pixels_at = 0;  // just after the maximum grey level's digits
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

core::Image BlankImage(const Header& header) {
  return core::Image({static_cast<int>(header.width), static_cast<int>(header.height)},
                     header.bytes_per_pixel == 2 ? core::PixelFormat::kMono16 : core::PixelFormat::kMono8);
}

Header CheckPng(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, ColourImages colour) {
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
  int channels = 1;  // as stored
  switch (colour_type) {
    case 0: break;  // grey
    case 4:
      if (colour == ColourImages::kReject) {
        throw core::FileError(path, "is a grey image with an alpha channel; opticap reads monochrome");
      }
      channels = 2;
      break;
    case 2:
    case 3:
    case 6:
      if (colour == ColourImages::kReject) throw core::FileError(path, kColourProblem);
      channels = colour_type == 2 ? 3 : colour_type == 3 ? 1 : 4;
      break;
    default: throw core::FileError(path, "PNG colour type " + std::to_string(colour_type) + " is not valid");
  }
  if (bit_depth != 1 && bit_depth != 2 && bit_depth != 4 && bit_depth != 8 && bit_depth != 16) {
    throw core::FileError(path, "PNG bit depth " + std::to_string(bit_depth) + " is not valid");
  }
  if (colour_type == 3 && bit_depth == 16) throw core::FileError(path, "PNG palette image of 16 bits is not valid");
  header.png_bit_depth = bit_depth;
  header.png_colour_type = colour_type;
  header.bytes_per_pixel = bit_depth == 16 ? 2 : 1;
  CheckSides(path, header);
  const std::int64_t raw_bytes = header.width * header.height * header.bytes_per_pixel * channels;
  if (raw_bytes > kMaxDeflateRatio * static_cast<std::int64_t>(bytes.size()) + 65536) {
    throw core::FileError(path, "truncated PNG file (too small for " + std::to_string(header.width) + " x " +
                                    std::to_string(header.height) + " pixels)");
  }
  if (std::memcmp(bytes.data() + bytes.size() - 12, kPngEnd, 12) != 0) {
    throw core::FileError(path, "truncated PNG file (no IEND chunk at the end)");
  }
  return header;
}

// ---- libpng ----------------------------------------------------------------
// libpng reports an error by calling an error function that must not return;
// OnPngError keeps the message and jumps back to the setjmp in RunPngSteps,
// which returns false. Only libpng's frames and the plain *PngSteps functions
// (no objects with destructors) lie between the two, so the jump skips no
// C++ cleanup; the caller turns the message into a core::FileError.

struct PngFailure {
  char message[240] = "";
};

[[noreturn]] void OnPngError(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  std::snprintf(failure->message, sizeof failure->message, "%s", message);
  png_longjmp(png, 1);
}

// Warnings (an unknown or damaged ancillary chunk, which libpng skips) do not
// affect the pixels; they are not printed.
void OnPngWarning(png_structp, png_const_charp) {}

bool RunPngSteps(png_structp png, void (*steps)(png_structp, void*), void* context) {
  if (setjmp(png_jmpbuf(png))) return false;
  steps(png, context);
  return true;
}

// What DecodePngSteps reads from and writes to.
struct PngDecoding {
  const std::uint8_t* bytes = nullptr;  // the whole file
  std::size_t size = 0;
  std::size_t at = 0;
  png_infop info = nullptr;
  Header header;                 // as CheckPng read it from IHDR
  // Samples per pixel after libpng's transformations: 1 (grey) or, for a
  // colour image turned grey afterwards, 3 (R, G, B).
  int channels = 1;
  png_bytep* rows = nullptr;     // header.height rows of the image, top first
};

void ReadPngBytes(png_structp png, png_bytep out, std::size_t count) {
  auto* decoding = static_cast<PngDecoding*>(png_get_io_ptr(png));
  if (count > decoding->size - decoding->at) png_error(png, "file ends early");
  std::memcpy(out, decoding->bytes + decoding->at, count);
  decoding->at += count;
}

void DecodePngSteps(png_structp png, void* context) {
  PngDecoding& decoding = *static_cast<PngDecoding*>(context);
  png_set_read_fn(png, &decoding, ReadPngBytes);
  png_read_info(png, decoding.info);
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int bit_depth = 0;
  int colour_type = 0;
  png_get_IHDR(png, decoding.info, &width, &height, &bit_depth, &colour_type, nullptr, nullptr, nullptr);
  const Header& header = decoding.header;
  if (width != header.width || height != header.height || bit_depth != header.png_bit_depth ||
      colour_type != header.png_colour_type) {
    png_error(png, "header differs from the IHDR chunk");
  }
  // 1-, 2- and 4-bit grey becomes 8-bit with the bits repeated (1 -> 255 for
  // 1-bit), as other readers do; a tRNS chunk is ignored (no alpha). A
  // palette becomes R, G, B; alpha channels are dropped.
  if (colour_type == PNG_COLOR_TYPE_PALETTE) {
    png_set_palette_to_rgb(png);
  } else if (bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  png_set_strip_alpha(png);
  if (bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, decoding.info);
  if (png_get_channels(png, decoding.info) != decoding.channels) png_error(png, "unexpected samples per pixel");
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(header.bytes_per_pixel) *
                                static_cast<std::size_t>(decoding.channels);
  if (png_get_rowbytes(png, decoding.info) != row_bytes) png_error(png, "unexpected row length");
  png_read_image(png, decoding.rows);
  png_read_end(png, nullptr);
}

// What EncodePngSteps reads from and writes to.
struct PngEncoding {
  std::ostream* out = nullptr;  // its exception mask clear: failures set badbit
  png_infop info = nullptr;
  const std::uint8_t* pixels = nullptr;
  int width = 0;
  int height = 0;
  int bit_depth = 8;
  int channels = 1;  // 1: grey, 3: R, G, B
  int compression_level = 1;
};

void WritePngBytes(png_structp png, png_bytep data, std::size_t count) {
  auto* encoding = static_cast<PngEncoding*>(png_get_io_ptr(png));
  encoding->out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count));
  if (!*encoding->out) png_error(png, "writing failed (disk full?)");
}

// Without it libpng would fflush its output pointer as a FILE*.
void FlushNothing(png_structp) {}

void EncodePngSteps(png_structp png, void* context) {
  PngEncoding& encoding = *static_cast<PngEncoding*>(context);
  png_set_write_fn(png, &encoding, WritePngBytes, FlushNothing);
  png_set_compression_level(png, encoding.compression_level);
  // Level 0 asks for speed over size: no row filters to try either.
  if (encoding.compression_level == 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_IHDR(png, encoding.info, static_cast<png_uint_32>(encoding.width), static_cast<png_uint_32>(encoding.height),
               encoding.bit_depth, encoding.channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, encoding.info);
  if (encoding.bit_depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  const std::size_t row_bytes =
      static_cast<std::size_t>(encoding.width) * static_cast<std::size_t>(encoding.channels * encoding.bit_depth / 8);
  for (int y = 0; y < encoding.height; ++y) {
    png_write_row(png, encoding.pixels + static_cast<std::size_t>(y) * row_bytes);
  }
  png_write_end(png, nullptr);
}

// Owns libpng's read or write state.
class PngState {
 public:
  enum class Direction { kRead, kWrite };
  PngState(Direction direction, PngFailure& failure) : direction_(direction) {
    png_ = direction == Direction::kRead
               ? png_create_read_struct(PNG_LIBPNG_VER_STRING, &failure, OnPngError, OnPngWarning)
               : png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, OnPngError, OnPngWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
  }
  ~PngState() {
    if (direction_ == Direction::kRead) {
      png_destroy_read_struct(&png_, &info_, nullptr);
    } else {
      png_destroy_write_struct(&png_, &info_);
    }
  }
  PngState(const PngState&) = delete;
  PngState& operator=(const PngState&) = delete;

  bool Ready() const { return png_ != nullptr && info_ != nullptr; }
  png_structp Png() const { return png_; }
  png_infop Info() const { return info_; }

 private:
  Direction direction_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

core::Image DecodePng(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes, const Header& header) {
  core::Image image = BlankImage(header);
  // Grey files decode straight into the image; colour ones into R, G, B
  // rows that become grey afterwards.
  const bool colour = header.png_colour_type != PNG_COLOR_TYPE_GRAY && header.png_colour_type != PNG_COLOR_TYPE_GA;
  const int channels = colour ? 3 : 1;
  std::vector<std::uint8_t> samples;
  if (colour) samples.resize(image.Bytes().size() * 3);
  std::uint8_t* const decoded = colour ? samples.data() : image.Bytes().data();
  const std::size_t row_bytes = static_cast<std::size_t>(header.width) *
                                static_cast<std::size_t>(header.bytes_per_pixel) * static_cast<std::size_t>(channels);
  std::vector<png_bytep> rows(static_cast<std::size_t>(header.height));
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = decoded + y * row_bytes;

  PngFailure failure;
  const PngState state(PngState::Direction::kRead, failure);
  if (!state.Ready()) throw core::FileError(path, "out of memory for the PNG decoder");
  PngDecoding decoding;
  decoding.bytes = bytes.data();
  decoding.size = bytes.size();
  decoding.info = state.Info();
  decoding.header = header;
  decoding.channels = channels;
  decoding.rows = rows.data();
  if (!RunPngSteps(state.Png(), DecodePngSteps, &decoding)) {
    throw core::FileError(path, std::string("corrupt or truncated image data (") + failure.message + ")");
  }
  if (colour) {
    if (image.Format() == core::PixelFormat::kMono16) {
      const auto* rgb = reinterpret_cast<const std::uint16_t*>(samples.data());
      for (int y = 0; y < image.Height(); ++y) {
        for (std::uint16_t& grey : image.Row16(y)) {
          grey = static_cast<std::uint16_t>(Luminance(rgb[0], rgb[1], rgb[2]));
          rgb += 3;
        }
      }
    } else {
      const std::uint8_t* rgb = samples.data();
      for (std::uint8_t& grey : image.Bytes()) {
        grey = static_cast<std::uint8_t>(Luminance(rgb[0], rgb[1], rgb[2]));
        rgb += 3;
      }
    }
  }
  return image;
}

// ---- libjpeg ---------------------------------------------------------------
// libjpeg's default error handler prints and calls exit(). OnJpegError
// instead keeps the message and jumps back to the setjmp in RunJpegSteps,
// which returns false; as for libpng, only libjpeg's frames and the plain
// *JpegSteps functions lie between the two. Warnings about the data (a
// premature end, a damaged segment: libjpeg would go on and fill in grey)
// jump back as well, so that a damaged file is an error rather than an
// image with a grey part. After a jump the decoder is only destroyed.

constexpr std::uint8_t kJpegSignature[3] = {0xFF, 0xD8, 0xFF};
// A progressive JPEG may hold any number of scans, each a pass over the
// coefficients; real encoders write about ten. More is a hostile file.
constexpr int kMaxJpegScans = 100;
// Every 8 x 8 block costs at least one bit of entropy-coded data, so a JPEG
// with more pixels than this per byte of file is lying about its size.
constexpr std::int64_t kMaxJpegPixelsPerByte = 1024;

struct JpegFailure {
  jpeg_error_mgr manager;  // first: libjpeg's err pointer points here
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX + 40] = "";
};

[[noreturn]] void OnJpegError(j_common_ptr decoder) {
  auto* failure = reinterpret_cast<JpegFailure*>(decoder->err);
  (*decoder->err->format_message)(decoder, failure->message);
  std::longjmp(failure->jump, 1);
}

// Level -1: a warning about corrupt data, which ends the decoding; levels
// 0 and above: trace messages, ignored.
// (An unknown JFIF version, which does not change the pixels, is no
// reason to stop.)
void OnJpegMessage(j_common_ptr decoder, int level) {
  if (level < 0 && decoder->err->msg_code != JWRN_JFIF_MAJOR) OnJpegError(decoder);
}

void OnJpegProgress(j_common_ptr decoder) {
  if (!decoder->is_decompressor) return;
  if (reinterpret_cast<j_decompress_ptr>(decoder)->input_scan_number > kMaxJpegScans) {
    auto* failure = reinterpret_cast<JpegFailure*>(decoder->err);
    std::snprintf(failure->message, sizeof failure->message, "more than %d progressive scans", kMaxJpegScans);
    std::longjmp(failure->jump, 1);
  }
}

// What the *JpegSteps functions read from and write to.
struct JpegDecoding {
  const std::uint8_t* bytes = nullptr;  // the whole file
  std::size_t size = 0;
  jpeg_progress_mgr progress{};
  // From the header.
  std::int64_t width = 0;
  std::int64_t height = 0;
  J_COLOR_SPACE colour_space = JCS_UNKNOWN;
  // For the pixels: the colour space asked of libjpeg (grey or RGB), the
  // image's pixels (width * height bytes) and, for RGB, one row of samples.
  J_COLOR_SPACE output_space = JCS_GRAYSCALE;
  std::uint8_t* pixels = nullptr;
  std::uint8_t* rgb_row = nullptr;
};

void ReadJpegHeaderSteps(j_decompress_ptr decoder, JpegDecoding& decoding) {
  jpeg_create_decompress(decoder);
  decoding.progress.progress_monitor = OnJpegProgress;
  decoder->progress = &decoding.progress;
  jpeg_mem_src(decoder, decoding.bytes, static_cast<unsigned long>(decoding.size));
  jpeg_read_header(decoder, TRUE);
  decoding.width = decoder->image_width;
  decoding.height = decoder->image_height;
  decoding.colour_space = decoder->jpeg_color_space;
}

void DecodeJpegSteps(j_decompress_ptr decoder, JpegDecoding& decoding) {
  decoder->out_color_space = decoding.output_space;
  jpeg_start_decompress(decoder);
  const int channels = decoding.output_space == JCS_RGB ? 3 : 1;
  if (decoder->output_width != decoding.width || decoder->output_height != decoding.height ||
      decoder->output_components != channels) {
    std::snprintf(reinterpret_cast<JpegFailure*>(decoder->err)->message, JMSG_LENGTH_MAX,
                  "decoder output differs from the header");
    std::longjmp(reinterpret_cast<JpegFailure*>(decoder->err)->jump, 1);
  }
  const std::size_t width = static_cast<std::size_t>(decoding.width);
  while (decoder->output_scanline < decoder->output_height) {
    std::uint8_t* const grey = decoding.pixels + static_cast<std::size_t>(decoder->output_scanline) * width;
    JSAMPROW row = channels == 1 ? grey : decoding.rgb_row;
    if (jpeg_read_scanlines(decoder, &row, 1) != 1) {
      std::snprintf(reinterpret_cast<JpegFailure*>(decoder->err)->message, JMSG_LENGTH_MAX, "no scanline decoded");
      std::longjmp(reinterpret_cast<JpegFailure*>(decoder->err)->jump, 1);
    }
    if (channels == 3) {
      for (std::size_t x = 0; x < width; ++x) {
        const std::uint8_t* rgb = decoding.rgb_row + 3 * x;
        grey[x] = static_cast<std::uint8_t>(Luminance(rgb[0], rgb[1], rgb[2]));
      }
    }
  }
  jpeg_finish_decompress(decoder);
}

bool RunJpegSteps(JpegFailure& failure, j_decompress_ptr decoder, void (*steps)(j_decompress_ptr, JpegDecoding&),
                  JpegDecoding& decoding) {
  if (setjmp(failure.jump)) return false;
  steps(decoder, decoding);
  return true;
}

// Owns libjpeg's decoder, its error manager pointed at `failure`.
class JpegState {
 public:
  explicit JpegState(JpegFailure& failure) {
    decoder_.err = jpeg_std_error(&failure.manager);
    failure.manager.error_exit = OnJpegError;
    failure.manager.emit_message = OnJpegMessage;
  }
  ~JpegState() { jpeg_destroy_decompress(&decoder_); }  // nothing to do before jpeg_create_decompress
  JpegState(const JpegState&) = delete;
  JpegState& operator=(const JpegState&) = delete;

  j_decompress_ptr Decoder() { return &decoder_; }

 private:
  jpeg_decompress_struct decoder_{};
};

core::Image DecodeJpeg(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                       ColourImages colour) {
  JpegFailure failure;
  JpegState state(failure);
  JpegDecoding decoding;
  decoding.bytes = bytes.data();
  decoding.size = bytes.size();
  if (!RunJpegSteps(failure, state.Decoder(), ReadJpegHeaderSteps, decoding)) {
    throw core::FileError(path, std::string("corrupt or truncated JPEG file (") + failure.message + ")");
  }
  switch (decoding.colour_space) {
    case JCS_GRAYSCALE: decoding.output_space = JCS_GRAYSCALE; break;
    case JCS_YCbCr:  // the Y channel is the luminance
      if (colour == ColourImages::kReject) throw core::FileError(path, kColourProblem);
      decoding.output_space = JCS_GRAYSCALE;
      break;
    case JCS_RGB:
      if (colour == ColourImages::kReject) throw core::FileError(path, kColourProblem);
      decoding.output_space = JCS_RGB;
      break;
    default:
      if (colour == ColourImages::kReject) throw core::FileError(path, kColourProblem);
      throw core::FileError(path, "is a CMYK JPEG, which opticap does not convert to grey");
  }
  Header header;
  header.width = decoding.width;
  header.height = decoding.height;
  CheckSides(path, header);
  if (header.width * header.height > kMaxJpegPixelsPerByte * static_cast<std::int64_t>(bytes.size()) + 65536) {
    throw core::FileError(path, "truncated JPEG file (too small for " + std::to_string(header.width) + " x " +
                                    std::to_string(header.height) + " pixels)");
  }
  core::Image image = BlankImage(header);
  std::vector<std::uint8_t> rgb_row;
  if (decoding.output_space == JCS_RGB) rgb_row.resize(static_cast<std::size_t>(header.width) * 3);
  decoding.pixels = image.Bytes().data();
  decoding.rgb_row = rgb_row.data();
  if (!RunJpegSteps(failure, state.Decoder(), DecodeJpegSteps, decoding)) {
    throw core::FileError(path, std::string("corrupt or truncated JPEG file (") + failure.message + ")");
  }
  return image;
}

// ---- PGM -------------------------------------------------------------------

bool IsPgmSpace(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// The next number of a PGM file: skips white space and # comments.
bool NextPgmToken(const std::vector<std::uint8_t>& bytes, std::size_t& at, std::int64_t& value) {
  while (at < bytes.size()) {
    if (IsPgmSpace(bytes[at])) {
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

PgmLayout CheckPgm(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  PgmLayout layout;
  layout.binary = bytes[1] == '5';
  std::size_t at = 2;
  Header& header = layout.header;
  if (!NextPgmToken(bytes, at, header.width) || !NextPgmToken(bytes, at, header.height) ||
      !NextPgmToken(bytes, at, layout.max_value)) {
    throw core::FileError(path, "PGM header is truncated or not numbers");
  }
  if (layout.max_value < 1 || layout.max_value > 65535) {
    throw core::FileError(path, "PGM maximum grey level " + std::to_string(layout.max_value) + " is not in 1..65535");
  }
  header.bytes_per_pixel = layout.max_value > 255 ? 2 : 1;
  CheckSides(path, header);
  const std::int64_t pixels = header.width * header.height;
  // Binary: one white-space byte, then the pixels. ASCII: at least a digit
  // and a separator per pixel.
  const std::int64_t remaining = static_cast<std::int64_t>(bytes.size() - at);
  const std::int64_t needed = layout.binary ? 1 + pixels * header.bytes_per_pixel : 2 * pixels - 1;
  if (remaining < needed) throw core::FileError(path, "truncated PGM file");
  layout.pixels_at = at;
  return layout;
}

// Grey levels as stored (binary 16-bit ones are big-endian), each at most the
// header's maximum.
core::Image DecodePgm(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                      const PgmLayout& layout) {
  core::Image image = BlankImage(layout.header);
  const bool deep = layout.header.bytes_per_pixel == 2;
  std::size_t at = layout.pixels_at;
  if (layout.binary) {
    if (!IsPgmSpace(bytes[at])) throw core::FileError(path, "corrupt PGM file: no white space before the pixels");
    ++at;
  }
  for (int y = 0; y < image.Height(); ++y) {
    for (int x = 0; x < image.Width(); ++x) {
      std::int64_t value = 0;
      if (!layout.binary) {
        if (!NextPgmToken(bytes, at, value)) {
          throw core::FileError(path, "truncated or corrupt PGM file: no grey level for pixel (" + std::to_string(x) +
                                          ", " + std::to_string(y) + ")");
        }
      } else if (deep) {
        value = (std::int64_t{bytes[at]} << 8) | bytes[at + 1];
        at += 2;
      } else {
        value = bytes[at++];
      }
      if (value > layout.max_value) {
        throw core::FileError(path, "corrupt PGM file: grey level " + std::to_string(value) + " at pixel (" +
                                        std::to_string(x) + ", " + std::to_string(y) + ") is above its maximum " +
                                        std::to_string(layout.max_value));
      }
      if (deep) {
        image.Row16(y)[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(value);
      } else {
        image.Row8(y)[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(value);
      }
    }
  }
  return image;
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

core::Image ReadImage(const std::filesystem::path& path, ColourImages colour) {
  const std::vector<std::uint8_t> bytes = ReadBytes(path);
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
    return DecodePng(path, bytes, CheckPng(path, bytes, colour));
  }
  if (bytes.size() >= 3 && std::memcmp(bytes.data(), kJpegSignature, 3) == 0) return DecodeJpeg(path, bytes, colour);
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    return DecodePgm(path, bytes, CheckPgm(path, bytes));
  }
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '6' || bytes[1] == '3')) {
    if (colour == ColourImages::kToGrey) {
      throw core::FileError(path, "is a colour PPM file, which opticap does not convert to grey");
    }
    throw core::FileError(path, kColourProblem);
  }
  throw core::FileError(path, "is not a PNG, PGM or JPEG image");
}

}  // namespace

core::Image ReadImageFile(const std::filesystem::path& path) { return ReadImage(path, ColourImages::kReject); }

core::Image ReadGreyImageFile(const std::filesystem::path& path) { return ReadImage(path, ColourImages::kToGrey); }

namespace {

// Encodes rows of `channels` samples of `bit_depth` bits (native order) as a
// PNG at `path`, through a temporary file renamed into place.
void WritePngPixels(const std::filesystem::path& path, const std::uint8_t* pixels, int width, int height,
                    int bit_depth, int channels, int compression_level) {
  if (compression_level < 0 || compression_level > 9) {
    throw core::FileError(path, "PNG compression level " + std::to_string(compression_level) + " is not in 0..9");
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.exceptions(std::ios::goodbit);  // WritePngBytes must not throw through libpng
    PngFailure failure;
    const PngState state(PngState::Direction::kWrite, failure);
    if (!state.Ready()) throw core::FileError(path, "out of memory for the PNG encoder");
    PngEncoding encoding;
    encoding.out = &out;
    encoding.info = state.Info();
    encoding.pixels = pixels;
    encoding.width = width;
    encoding.height = height;
    encoding.bit_depth = bit_depth;
    encoding.channels = channels;
    encoding.compression_level = compression_level;
    if (!RunPngSteps(state.Png(), EncodePngSteps, &encoding)) {
      throw core::FileError(path, std::string("cannot encode the PNG: ") + failure.message);
    }
  });
}

}  // namespace

void WritePng(const core::Image& image, const std::filesystem::path& path, int compression_level) {
  if (image.Empty()) throw core::FileError(path, "cannot write an empty image");
  WritePngPixels(path, image.Bytes().data(), image.Width(), image.Height(),
                 image.Format() == core::PixelFormat::kMono16 ? 16 : 8, 1, compression_level);
}

void WriteRgbPng(int width, int height, std::span<const std::uint8_t> rgb, const std::filesystem::path& path,
                 int compression_level) {
  if (width <= 0 || height <= 0) throw core::FileError(path, "cannot write an empty image");
  if (width > kMaxSide || height > kMaxSide) {
    throw core::FileError(path, "image of " + std::to_string(width) + " x " + std::to_string(height) +
                                    " pixels is larger than opticap writes");
  }
  const std::size_t expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3;
  if (rgb.size() != expected) {
    throw core::FileError(path, std::to_string(rgb.size()) + " bytes given for an RGB image of " +
                                    std::to_string(width) + " x " + std::to_string(height) + " pixels (" +
                                    std::to_string(expected) + " needed)");
  }
  WritePngPixels(path, rgb.data(), width, height, 8, 3, compression_level);
}

}  // namespace opticap::io

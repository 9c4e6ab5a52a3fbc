#include "opticap/io/frame_recording.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <system_error>

#include "crc32.h"
#include "frame_payload_codec.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {
namespace {

constexpr char kFileMagic[8] = {'O', 'P', 'T', 'C', 'F', 'R', 'M', '1'};
constexpr char kRecordMagic[4] = {'F', 'R', 'M', 'E'};
constexpr std::size_t kFixedHeaderBytes = 20;   // magic, version, header size, camera count
constexpr std::size_t kCameraFixedBytes = 18;   // name length, width, height, format, rate (without the name)
constexpr std::size_t kMaxNameBytes = 255;
constexpr std::size_t kMaxHeaderBytes =
    kFixedHeaderBytes + kFrameRecordingMaxCameras * (kCameraFixedBytes + kMaxNameBytes) + 4;
constexpr std::size_t kRecordHeaderBytes = 32;
constexpr std::size_t kRecordCrcBytes = 4;
constexpr std::uint8_t kFlagDropped = 0x01;

// Little-endian encoding into a byte buffer.
void Put8(std::vector<std::uint8_t>& out, std::uint8_t value) { out.push_back(value); }
void Put16(std::vector<std::uint8_t>& out, std::uint16_t value) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
void Put32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}
void Put64(std::vector<std::uint8_t>& out, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

std::uint16_t Get16(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
}
std::uint32_t Get32(const std::uint8_t* bytes) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}
std::uint64_t Get64(const std::uint8_t* bytes) {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}

std::string Hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%08X", value);
  return text;
}

std::vector<std::uint8_t> EncodeHeader(const FrameRecordingHeader& header) {
  std::vector<std::uint8_t> bytes(kFileMagic, kFileMagic + 8);
  Put32(bytes, static_cast<std::uint32_t>(kFrameRecordingVersion));
  Put32(bytes, 0);  // header size, filled in below
  Put32(bytes, static_cast<std::uint32_t>(header.cameras.size()));
  for (const FrameRecordingCamera& camera : header.cameras) {
    Put8(bytes, static_cast<std::uint8_t>(camera.name.size()));
    bytes.insert(bytes.end(), camera.name.begin(), camera.name.end());
    Put32(bytes, static_cast<std::uint32_t>(camera.image_size.width_px));
    Put32(bytes, static_cast<std::uint32_t>(camera.image_size.height_px));
    Put8(bytes, camera.pixel_format == core::PixelFormat::kMono16 ? 1 : 0);
    Put64(bytes, std::bit_cast<std::uint64_t>(camera.frame_rate_hz));
  }
  const std::uint32_t size = static_cast<std::uint32_t>(bytes.size() + kRecordCrcBytes);
  for (int i = 0; i < 4; ++i) bytes[12 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(size >> (8 * i));
  Put32(bytes, ComputeCrc32(bytes));
  return bytes;
}

// `header`, or a core::FileError naming `path` when it breaks the limits.
FrameRecordingHeader CheckedHeader(const std::filesystem::path& path, FrameRecordingHeader header) {
  try {
    header.Check();
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  return header;
}

bool SameLayout(const core::Image& image, const FrameRecordingCamera& camera) {
  return image.Size() == camera.image_size && image.Format() == camera.pixel_format;
}

}  // namespace

void FrameRecordingHeader::Check() const {
  if (cameras.empty()) throw core::Error("a frame recording needs at least one camera");
  if (cameras.size() > static_cast<std::size_t>(kFrameRecordingMaxCameras)) {
    throw core::Error("a frame recording holds at most " + std::to_string(kFrameRecordingMaxCameras) + " cameras, not " +
                      std::to_string(cameras.size()));
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const FrameRecordingCamera& camera = cameras[i];
    const std::string label = "camera " + std::to_string(i);
    if (camera.name.empty() || camera.name.size() > kMaxNameBytes) {
      throw core::Error(label + ": name must be 1 to 255 bytes");
    }
    if (!names.insert(camera.name).second) throw core::Error(label + ": name '" + camera.name + "' used twice");
    const core::ImageSize size = camera.image_size;
    if (size.width_px <= 0 || size.height_px <= 0 || size.width_px > kFrameRecordingMaxSide ||
        size.height_px > kFrameRecordingMaxSide ||
        static_cast<std::int64_t>(size.width_px) * size.height_px > kFrameRecordingMaxPixels) {
      throw core::Error(label + ": image size " + std::to_string(size.width_px) + " x " +
                        std::to_string(size.height_px) + " is outside the recording's limits");
    }
    if (camera.pixel_format != core::PixelFormat::kMono8 && camera.pixel_format != core::PixelFormat::kMono16) {
      throw core::Error(label + ": unknown pixel format");
    }
    if (!std::isfinite(camera.frame_rate_hz) || camera.frame_rate_hz < 0.0) {
      throw core::Error(label + ": frame rate must be finite and >= 0");
    }
  }
}

// ---------------------------------------------------------------- writer

FrameRecordingWriter::FrameRecordingWriter(const std::filesystem::path& path, FrameRecordingHeader header)
    : path_(path), header_(CheckedHeader(path, std::move(header))), file_(path, ".tmp") {
  const std::vector<std::uint8_t> bytes = EncodeHeader(header_);
  file_.Stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!file_.Stream()) throw core::FileError(path_, "writing failed (disk full?)");
  last_frame_index_.assign(header_.cameras.size(), -1);
}

void FrameRecordingWriter::Write(const FrameRecord& record) {
  if (closed_) throw core::FileError(path_, "write after Close()");
  const std::string label = "record " + std::to_string(record_count_);
  if (record.camera_index < 0 || static_cast<std::size_t>(record.camera_index) >= header_.cameras.size()) {
    throw core::FileError(path_, label + ": camera index " + std::to_string(record.camera_index) + " out of range");
  }
  const std::size_t camera_index = static_cast<std::size_t>(record.camera_index);
  const FrameRecordingCamera& camera = header_.cameras[camera_index];
  if (record.frame_index < 0 || record.frame_index <= last_frame_index_[camera_index]) {
    throw core::FileError(path_, label + ": frame index " + std::to_string(record.frame_index) + " of camera '" +
                                     camera.name + "' must be >= 0 and above its previous one");
  }
  if (record.timestamp_ns < -1) throw core::FileError(path_, label + ": timestamp below -1");
  FramePayloadEncoding encoding = FramePayloadEncoding::kRaw;
  if (record.dropped) {
    if (!record.image.Empty()) throw core::FileError(path_, label + ": a dropped frame carries no image");
    buffer_.clear();
  } else {
    if (!SameLayout(record.image, camera)) {
      throw core::FileError(path_, label + ": image size or pixel format differs from camera '" + camera.name + "'");
    }
    encoding = EncodeFramePayload(record.image, buffer_);
  }

  std::vector<std::uint8_t> head(kRecordMagic, kRecordMagic + 4);
  head.reserve(kRecordHeaderBytes);
  Put32(head, static_cast<std::uint32_t>(record.camera_index));
  Put64(head, static_cast<std::uint64_t>(record.frame_index));
  Put64(head, static_cast<std::uint64_t>(record.timestamp_ns));
  Put8(head, record.dropped ? kFlagDropped : 0);
  Put8(head, static_cast<std::uint8_t>(encoding));
  Put16(head, 0);
  Put32(head, static_cast<std::uint32_t>(buffer_.size()));
  Crc32 crc;
  crc.Update(head);
  crc.Update(buffer_);
  std::vector<std::uint8_t> tail;
  Put32(tail, crc.Value());

  std::ostream& stream = file_.Stream();
  stream.write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(head.size()));
  stream.write(reinterpret_cast<const char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
  stream.write(reinterpret_cast<const char*>(tail.data()), static_cast<std::streamsize>(tail.size()));
  if (!stream) throw core::FileError(path_, "writing failed (disk full?)");
  last_frame_index_[camera_index] = record.frame_index;
  ++record_count_;
}

void FrameRecordingWriter::Close() {
  if (closed_) return;
  file_.Commit();
  closed_ = true;
}

// ---------------------------------------------------------------- reader

namespace {

std::unique_ptr<std::istream> OpenForReading(const std::filesystem::path& path) {
  std::error_code status;
  const std::filesystem::file_status file = std::filesystem::status(path, status);
  if (!std::filesystem::exists(file)) throw core::FileError(path, "no such file");
  if (std::filesystem::is_directory(file)) throw core::FileError(path, "is a folder, not a frame recording");
  if (!std::filesystem::is_regular_file(file)) throw core::FileError(path, "is not a regular file");
  auto stream = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*stream) throw core::FileError(path, "cannot be opened");
  return stream;
}

}  // namespace

FrameRecordingReader::FrameRecordingReader(const std::filesystem::path& path)
    : FrameRecordingReader(OpenForReading(path), path) {}

FrameRecordingReader::FrameRecordingReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path)
    : path_(path), stream_(std::move(stream)) {
  if (!stream_ || !*stream_) throw core::FileError(path_, "cannot be read");
  stream_->seekg(0, std::ios::end);
  const std::streamoff size = stream_->tellg();
  stream_->seekg(0, std::ios::beg);
  if (size < 0 || !*stream_) throw core::FileError(path_, "cannot find the file's size");
  file_size_ = static_cast<std::int64_t>(size);
  ReadHeader();
}

void FrameRecordingReader::Fail(std::int64_t offset, const std::string& problem) const {
  throw core::FileError(path_, "byte " + std::to_string(offset) + ": " + problem);
}

void FrameRecordingReader::ReadHeader() {
  std::uint8_t fixed[kFixedHeaderBytes];
  stream_->read(reinterpret_cast<char*>(fixed), sizeof(fixed));
  const std::size_t got = static_cast<std::size_t>(stream_->gcount());
  if (got == 0) Fail(0, "empty file, not a frame recording");
  if (got < 8 || std::memcmp(fixed, kFileMagic, 8) != 0) {
    Fail(0, "not an opticap frame recording (no OPTCFRM1 at the start)");
  }
  if (got < kFixedHeaderBytes) Fail(static_cast<std::int64_t>(got), "header cut short");
  const std::uint32_t version = Get32(fixed + 8);
  if (version != static_cast<std::uint32_t>(kFrameRecordingVersion)) {
    Fail(8, "format version " + std::to_string(version) + " is not one this reader reads (" +
                std::to_string(kFrameRecordingVersion) + ")");
  }
  const std::uint32_t header_size = Get32(fixed + 12);
  const std::uint32_t camera_count = Get32(fixed + 16);
  if (camera_count < 1 || camera_count > static_cast<std::uint32_t>(kFrameRecordingMaxCameras)) {
    Fail(16, "camera count " + std::to_string(camera_count) + " is not in 1.." +
                 std::to_string(kFrameRecordingMaxCameras));
  }
  const std::size_t smallest = kFixedHeaderBytes + camera_count * (kCameraFixedBytes + 1) + kRecordCrcBytes;
  if (header_size < smallest || header_size > kMaxHeaderBytes) {
    Fail(12, "header size " + std::to_string(header_size) + " does not fit " + std::to_string(camera_count) +
                 " cameras");
  }
  if (static_cast<std::int64_t>(header_size) > file_size_) {
    Fail(file_size_, "header cut short (" + std::to_string(header_size) + " bytes declared, file has " +
                         std::to_string(file_size_) + ")");
  }
  std::vector<std::uint8_t> bytes(fixed, fixed + kFixedHeaderBytes);
  bytes.resize(header_size);
  stream_->read(reinterpret_cast<char*>(bytes.data() + kFixedHeaderBytes),
                static_cast<std::streamsize>(header_size - kFixedHeaderBytes));
  if (static_cast<std::size_t>(stream_->gcount()) != header_size - kFixedHeaderBytes) {
    Fail(static_cast<std::int64_t>(kFixedHeaderBytes + static_cast<std::size_t>(stream_->gcount())),
         "header cut short");
  }
  const std::uint32_t stored_crc = Get32(bytes.data() + header_size - kRecordCrcBytes);
  const std::uint32_t crc = ComputeCrc32(std::span<const std::uint8_t>(bytes.data(), header_size - kRecordCrcBytes));
  if (crc != stored_crc) {
    Fail(static_cast<std::int64_t>(header_size - kRecordCrcBytes),
         "header CRC-32 mismatch (stored " + Hex32(stored_crc) + ", computed " + Hex32(crc) + "): corrupt header");
  }

  std::size_t at = kFixedHeaderBytes;
  const std::size_t end = header_size - kRecordCrcBytes;
  for (std::uint32_t i = 0; i < camera_count; ++i) {
    const std::string label = "camera " + std::to_string(i);
    if (end - at < 1) Fail(static_cast<std::int64_t>(at), label + " missing from the header");
    const std::size_t name_length = bytes[at];
    if (name_length == 0) Fail(static_cast<std::int64_t>(at), label + " has an empty name");
    if (end - at < 1 + name_length + kCameraFixedBytes - 1) {
      Fail(static_cast<std::int64_t>(at), label + " runs past the end of the header");
    }
    FrameRecordingCamera camera;
    camera.name.assign(reinterpret_cast<const char*>(&bytes[at + 1]), name_length);
    at += 1 + name_length;
    const std::uint32_t width = Get32(&bytes[at]);
    const std::uint32_t height = Get32(&bytes[at + 4]);
    const std::uint8_t format = bytes[at + 8];
    const double rate = std::bit_cast<double>(Get64(&bytes[at + 9]));
    if (width < 1 || height < 1 || width > static_cast<std::uint32_t>(kFrameRecordingMaxSide) ||
        height > static_cast<std::uint32_t>(kFrameRecordingMaxSide) ||
        static_cast<std::int64_t>(width) * height > kFrameRecordingMaxPixels) {
      Fail(static_cast<std::int64_t>(at), label + " image size " + std::to_string(width) + " x " +
                                              std::to_string(height) + " is outside the recording's limits");
    }
    if (format > 1) Fail(static_cast<std::int64_t>(at + 8), label + " has unknown pixel format " + std::to_string(format));
    camera.image_size = {static_cast<int>(width), static_cast<int>(height)};
    camera.pixel_format = format == 1 ? core::PixelFormat::kMono16 : core::PixelFormat::kMono8;
    camera.frame_rate_hz = rate;
    header_.cameras.push_back(std::move(camera));
    at += kCameraFixedBytes - 1;
  }
  if (at != end) Fail(static_cast<std::int64_t>(at), "header has " + std::to_string(end - at) + " unexplained bytes");
  try {
    header_.Check();
  } catch (const core::Error& error) {
    Fail(kFixedHeaderBytes, std::string("header: ") + error.what());
  }
  offset_ = header_size;
  last_frame_index_.assign(header_.cameras.size(), -1);
}

bool FrameRecordingReader::Next(FrameRecord& record) {
  const std::int64_t start = offset_;
  const std::string label = "record " + std::to_string(record_count_);
  const auto fail = [&](std::int64_t at, const std::string& problem) { Fail(at, label + ": " + problem); };

  std::uint8_t head[kRecordHeaderBytes];
  stream_->read(reinterpret_cast<char*>(head), sizeof(head));
  const std::size_t got = static_cast<std::size_t>(stream_->gcount());
  if (got == 0 && start == file_size_) return false;
  if (got < kRecordHeaderBytes) {
    fail(start, "cut short (" + std::to_string(got) + " of its " + std::to_string(kRecordHeaderBytes) +
                    " header bytes; truncated file?)");
  }
  if (std::memcmp(head, kRecordMagic, 4) != 0) fail(start, "does not start with FRME (corrupt file?)");
  const std::uint32_t camera_index = Get32(head + 4);
  const std::int64_t frame_index = static_cast<std::int64_t>(Get64(head + 8));
  const std::int64_t timestamp_ns = static_cast<std::int64_t>(Get64(head + 16));
  const std::uint8_t flags = head[24];
  const std::uint8_t encoding = head[25];
  const std::uint16_t reserved = Get16(head + 26);
  const std::uint32_t payload_size = Get32(head + 28);
  if (camera_index >= header_.cameras.size()) {
    fail(start + 4, "camera index " + std::to_string(camera_index) + " is not below the camera count " +
                        std::to_string(header_.cameras.size()));
  }
  const FrameRecordingCamera& camera = header_.cameras[camera_index];
  if ((flags & ~kFlagDropped) != 0) fail(start + 24, "unknown flags " + std::to_string(flags));
  if (encoding > static_cast<std::uint8_t>(FramePayloadEncoding::kZeroRuns)) {
    fail(start + 25, "unknown pixel encoding " + std::to_string(encoding));
  }
  if (reserved != 0) fail(start + 26, "reserved bytes are not zero");
  const bool dropped = (flags & kFlagDropped) != 0;
  const std::size_t raw_size = RawPayloadSize(camera.image_size, camera.pixel_format);
  if (dropped && (payload_size != 0 || encoding != 0)) fail(start + 28, "a dropped frame with pixel data");
  if (!dropped && (payload_size == 0 || payload_size > raw_size)) {
    fail(start + 28, "pixel data of " + std::to_string(payload_size) + " bytes for a " +
                         std::to_string(camera.image_size.width_px) + " x " +
                         std::to_string(camera.image_size.height_px) + " frame (at most " + std::to_string(raw_size) +
                         ")");
  }
  const std::int64_t record_end = start + static_cast<std::int64_t>(kRecordHeaderBytes + payload_size + kRecordCrcBytes);
  if (record_end > file_size_) {
    fail(start, "cut short (" + std::to_string(record_end - start) + " bytes declared, " +
                    std::to_string(file_size_ - start) + " left in the file; truncated file?)");
  }

  buffer_.resize(payload_size);
  stream_->read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(payload_size));
  std::uint8_t stored[kRecordCrcBytes];
  stream_->read(reinterpret_cast<char*>(stored), sizeof(stored));
  if (!*stream_) fail(start, "cannot be read");
  Crc32 crc;
  crc.Update(std::span<const std::uint8_t>(head, kRecordHeaderBytes));
  crc.Update(buffer_);
  const std::uint32_t stored_crc = Get32(stored);
  if (crc.Value() != stored_crc) {
    fail(record_end - static_cast<std::int64_t>(kRecordCrcBytes),
         "CRC-32 mismatch (stored " + Hex32(stored_crc) + ", computed " + Hex32(crc.Value()) + "): corrupt record");
  }
  if (frame_index < 0 || frame_index <= last_frame_index_[camera_index]) {
    fail(start + 8, "frame index " + std::to_string(frame_index) + " of camera '" + camera.name +
                        "' is negative or not above its previous one (" +
                        std::to_string(last_frame_index_[camera_index]) + ")");
  }
  if (timestamp_ns < -1) fail(start + 16, "timestamp " + std::to_string(timestamp_ns) + " is below -1");

  record.camera_index = static_cast<int>(camera_index);
  record.frame_index = frame_index;
  record.timestamp_ns = timestamp_ns;
  record.dropped = dropped;
  if (dropped) {
    record.image = core::Image();
  } else {
    if (record.image.Empty() || !SameLayout(record.image, camera)) {
      record.image = core::Image(camera.image_size, camera.pixel_format);
    }
    try {
      DecodeFramePayload(static_cast<FramePayloadEncoding>(encoding), buffer_, record.image);
    } catch (const core::Error& error) {
      fail(start + static_cast<std::int64_t>(kRecordHeaderBytes), error.what());
    }
  }
  last_frame_index_[camera_index] = frame_index;
  offset_ = record_end;
  ++record_count_;
  return true;
}

FrameRecordingSummary SummarizeFrameRecording(const std::filesystem::path& path) {
  FrameRecordingReader reader(path);
  FrameRecordingSummary summary;
  summary.header = reader.Header();
  summary.cameras.resize(summary.header.cameras.size());
  FrameRecord record;
  while (reader.Next(record)) {
    FrameRecordingCameraSummary& camera = summary.cameras[static_cast<std::size_t>(record.camera_index)];
    ++camera.frames;
    if (record.dropped) {
      ++camera.dropped;
    } else {
      const FrameRecordingCamera& layout = summary.header.cameras[static_cast<std::size_t>(record.camera_index)];
      summary.pixel_bytes += static_cast<std::int64_t>(RawPayloadSize(layout.image_size, layout.pixel_format));
    }
    if (camera.first_frame_index < 0) camera.first_frame_index = record.frame_index;
    camera.last_frame_index = record.frame_index;
  }
  summary.records = reader.RecordCount();
  summary.file_bytes = reader.Offset();
  return summary;
}

}  // namespace opticap::io

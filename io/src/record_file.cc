#include "record_file.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <system_error>

#include "crc32.h"
#include "little_endian.h"

namespace opticap::io {
namespace {

constexpr std::size_t kFixedHeaderBytes = 20;  // magic, version, header size, camera count
constexpr std::size_t kCrcBytes = 4;
// Per camera besides the name and the format's fields: name length, width,
// height, frame rate.
constexpr std::size_t kCameraCommonBytes = 1 + 4 + 4 + 8;
constexpr std::uint8_t kFlagDropped = 0x01;

std::string Hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%08X", value);
  return text;
}

std::string Text(std::span<const char> magic) { return std::string(magic.data(), magic.size()); }

bool ImageSizeInLimits(const RecordFileFormat& format, std::int64_t width, std::int64_t height) {
  return width >= 1 && height >= 1 && width <= format.max_side_px && height <= format.max_side_px &&
         width * height <= format.max_pixels;
}

std::string OutsideLimits(const std::string& label, std::int64_t width, std::int64_t height) {
  return label + " image size " + std::to_string(width) + " x " + std::to_string(height) +
         " is outside the recording's limits";
}

std::vector<std::uint8_t> EncodeHeader(const RecordFileFormat& format, std::span<const RecordFileCamera> cameras) {
  std::vector<std::uint8_t> bytes(format.file_magic.begin(), format.file_magic.end());
  PutLe32(bytes, format.version);
  PutLe32(bytes, 0);  // header size, filled in below
  PutLe32(bytes, static_cast<std::uint32_t>(cameras.size()));
  for (const RecordFileCamera& camera : cameras) {
    PutLe8(bytes, static_cast<std::uint8_t>(camera.name.size()));
    bytes.insert(bytes.end(), camera.name.begin(), camera.name.end());
    PutLe32(bytes, static_cast<std::uint32_t>(camera.image_size.width_px));
    PutLe32(bytes, static_cast<std::uint32_t>(camera.image_size.height_px));
    bytes.insert(bytes.end(), camera.fields.begin(), camera.fields.end());
    PutLeDouble(bytes, camera.frame_rate_hz);
  }
  const std::uint32_t size = static_cast<std::uint32_t>(bytes.size() + kCrcBytes);
  for (int i = 0; i < 4; ++i) bytes[12 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(size >> (8 * i));
  PutLe32(bytes, ComputeCrc32(bytes));
  return bytes;
}

}  // namespace

std::string RecordFileFormat::WithArticle() const {
  return std::string(article) + " " + std::string(name);
}

void CheckRecordFileCameras(const RecordFileFormat& format, std::span<const RecordFileCamera> cameras) {
  if (cameras.empty()) throw core::Error(format.WithArticle() + " needs at least one camera");
  if (cameras.size() > format.max_cameras) {
    throw core::Error(format.WithArticle() + " holds at most " + std::to_string(format.max_cameras) +
                      " cameras, not " + std::to_string(cameras.size()));
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const RecordFileCamera& camera = cameras[i];
    const std::string label = "camera " + std::to_string(i);
    if (camera.name.empty() || camera.name.size() > kRecordFileMaxNameBytes) {
      throw core::Error(label + ": name must be 1 to 255 bytes");
    }
    if (!names.insert(camera.name).second) throw core::Error(label + ": name '" + camera.name + "' used twice");
    const core::ImageSize size = camera.image_size;
    if (!ImageSizeInLimits(format, size.width_px, size.height_px)) {
      throw core::Error(OutsideLimits(label + ":", size.width_px, size.height_px));
    }
    if (!std::isfinite(camera.frame_rate_hz) || camera.frame_rate_hz < 0.0) {
      throw core::Error(label + ": frame rate must be finite and >= 0");
    }
  }
}

// ---------------------------------------------------------------- writer

RecordFileWriter::RecordFileWriter(const std::filesystem::path& path, const RecordFileFormat& format,
                                   std::span<const RecordFileCamera> cameras)
    : path_(path), format_(format), file_(path, ".tmp") {
  const std::vector<std::uint8_t> bytes = EncodeHeader(format_, cameras);
  file_.Stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!file_.Stream()) throw core::FileError(path_, "writing failed (disk full?)");
  for (const RecordFileCamera& camera : cameras) camera_names_.push_back(camera.name);
  last_frame_index_.assign(cameras.size(), -1);
}

void RecordFileWriter::Fail(const std::string& problem) const {
  throw core::FileError(path_, "record " + std::to_string(record_count_) + ": " + problem);
}

void RecordFileWriter::CheckHead(const RecordHead& head) const {
  if (closed_) throw core::FileError(path_, "write after Close()");
  if (head.camera_index < 0 || static_cast<std::size_t>(head.camera_index) >= camera_names_.size()) {
    Fail("camera index " + std::to_string(head.camera_index) + " out of range");
  }
  const std::size_t camera = static_cast<std::size_t>(head.camera_index);
  if (head.frame_index < 0 || head.frame_index <= last_frame_index_[camera]) {
    Fail("frame index " + std::to_string(head.frame_index) + " of camera '" + camera_names_[camera] +
         "' must be >= 0 and above its previous one");
  }
  if (head.timestamp_ns < -1) Fail("timestamp below -1");
}

void RecordFileWriter::Write(const RecordHead& head, std::span<const std::uint8_t> payload) {
  CheckHead(head);
  std::vector<std::uint8_t> bytes(format_.record_magic.begin(), format_.record_magic.end());
  bytes.reserve(kRecordHeadBytes + payload.size() + kCrcBytes);
  PutLe32(bytes, static_cast<std::uint32_t>(head.camera_index));
  PutLe64(bytes, static_cast<std::uint64_t>(head.frame_index));
  PutLe64(bytes, static_cast<std::uint64_t>(head.timestamp_ns));
  PutLe8(bytes, head.dropped ? kFlagDropped : 0);
  PutLe8(bytes, head.format_byte);
  PutLe16(bytes, 0);
  PutLe32(bytes, head.count);
  Crc32 crc;
  crc.Update(bytes);
  crc.Update(payload);
  std::vector<std::uint8_t> tail;
  PutLe32(tail, crc.Value());

  std::ostream& stream = file_.Stream();
  stream.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  stream.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(payload.size()));
  stream.write(reinterpret_cast<const char*>(tail.data()), static_cast<std::streamsize>(tail.size()));
  if (!stream) throw core::FileError(path_, "writing failed (disk full?)");
  last_frame_index_[static_cast<std::size_t>(head.camera_index)] = head.frame_index;
  ++record_count_;
}

void RecordFileWriter::Close() {
  if (closed_) return;
  file_.Commit();
  closed_ = true;
}

// ---------------------------------------------------------------- reader

std::unique_ptr<std::istream> RecordFileReader::Open(const std::filesystem::path& path,
                                                     const RecordFileFormat& format) {
  std::error_code status;
  switch (std::filesystem::status(path, status).type()) {
    case std::filesystem::file_type::regular: break;
    case std::filesystem::file_type::none:
    case std::filesystem::file_type::not_found: throw core::FileError(path, "no such file");
    case std::filesystem::file_type::directory:
      throw core::FileError(path, "is a folder, not " + format.WithArticle());
    default: throw core::FileError(path, "is not a regular file");
  }
  auto stream = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*stream) throw core::FileError(path, "cannot be opened");
  return stream;
}

RecordFileReader::RecordFileReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path,
                                   const RecordFileFormat& format)
    : path_(path), format_(format), stream_(std::move(stream)) {
  if (!stream_ || !*stream_) throw core::FileError(path_, "cannot be read");
  stream_->seekg(0, std::ios::end);
  const std::streamoff size = stream_->tellg();
  stream_->seekg(0, std::ios::beg);
  if (size < 0 || !*stream_) throw core::FileError(path_, "cannot find the file's size");
  file_size_ = static_cast<std::int64_t>(size);
  ReadHeader();
}

void RecordFileReader::Fail(std::int64_t offset, const std::string& problem) const {
  throw core::FileError(path_, "byte " + std::to_string(offset) + ": " + problem);
}

void RecordFileReader::ReadHeader() {
  std::uint8_t fixed[kFixedHeaderBytes];
  stream_->read(reinterpret_cast<char*>(fixed), sizeof(fixed));
  const std::size_t got = static_cast<std::size_t>(stream_->gcount());
  if (got == 0) Fail(0, "empty file, not " + format_.WithArticle());
  if (got < 8 || std::memcmp(fixed, format_.file_magic.data(), 8) != 0) {
    Fail(0, "not an opticap " + std::string(format_.name) + " (no " + Text(format_.file_magic) + " at the start)");
  }
  if (got < kFixedHeaderBytes) Fail(static_cast<std::int64_t>(got), "header cut short");
  const std::uint32_t version = GetLe32(fixed + 8);
  if (version != format_.version) {
    Fail(8, "format version " + std::to_string(version) + " is not one this reader reads (" +
                std::to_string(format_.version) + ")");
  }
  const std::uint32_t header_size = GetLe32(fixed + 12);
  const std::uint32_t camera_count = GetLe32(fixed + 16);
  if (camera_count < 1 || camera_count > format_.max_cameras) {
    Fail(16, "camera count " + std::to_string(camera_count) + " is not in 1.." + std::to_string(format_.max_cameras));
  }
  const std::size_t camera_bytes = kCameraCommonBytes + format_.camera_field_bytes;  // without the name
  const std::size_t smallest = kFixedHeaderBytes + camera_count * (camera_bytes + 1) + kCrcBytes;
  const std::size_t largest =
      kFixedHeaderBytes + format_.max_cameras * (camera_bytes + kRecordFileMaxNameBytes) + kCrcBytes;
  if (header_size < smallest || header_size > largest) {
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
  const std::size_t end = header_size - kCrcBytes;
  const std::uint32_t stored_crc = GetLe32(bytes.data() + end);
  const std::uint32_t crc = ComputeCrc32(std::span<const std::uint8_t>(bytes.data(), end));
  if (crc != stored_crc) {
    Fail(static_cast<std::int64_t>(end),
         "header CRC-32 mismatch (stored " + Hex32(stored_crc) + ", computed " + Hex32(crc) + "): corrupt header");
  }

  std::size_t at = kFixedHeaderBytes;
  for (std::uint32_t i = 0; i < camera_count; ++i) {
    const std::string label = "camera " + std::to_string(i);
    if (end - at < 1) Fail(static_cast<std::int64_t>(at), label + " missing from the header");
    const std::size_t name_length = bytes[at];
    if (name_length == 0) Fail(static_cast<std::int64_t>(at), label + " has an empty name");
    if (end - at < name_length + camera_bytes) {
      Fail(static_cast<std::int64_t>(at), label + " runs past the end of the header");
    }
    RecordFileCamera camera;
    camera.name.assign(reinterpret_cast<const char*>(&bytes[at + 1]), name_length);
    at += 1 + name_length;
    const std::uint32_t width = GetLe32(&bytes[at]);
    const std::uint32_t height = GetLe32(&bytes[at + 4]);
    if (!ImageSizeInLimits(format_, width, height)) {
      Fail(static_cast<std::int64_t>(at), OutsideLimits(label, width, height));
    }
    camera.image_size = {static_cast<int>(width), static_cast<int>(height)};
    at += 8;
    camera.fields.assign(&bytes[at], &bytes[at] + format_.camera_field_bytes);
    camera.fields_offset = static_cast<std::int64_t>(at);
    at += format_.camera_field_bytes;
    camera.frame_rate_hz = GetLeDouble(&bytes[at]);
    at += 8;
    cameras_.push_back(std::move(camera));
  }
  if (at != end) Fail(static_cast<std::int64_t>(at), "header has " + std::to_string(end - at) + " unexplained bytes");
  offset_ = header_size;
  last_frame_index_.assign(cameras_.size(), -1);
}

void RecordFileReader::FailRecord(std::int64_t offset_in_record, const std::string& problem) const {
  Fail(record_start_ + offset_in_record, "record " + std::to_string(record_index_) + ": " + problem);
}

bool RecordFileReader::NextHead(RecordHead& head) {
  record_start_ = offset_;
  record_index_ = record_count_;
  stream_->read(reinterpret_cast<char*>(head_bytes_.data()), static_cast<std::streamsize>(head_bytes_.size()));
  const std::size_t got = static_cast<std::size_t>(stream_->gcount());
  if (got == 0 && record_start_ == file_size_) return false;
  if (got < kRecordHeadBytes) {
    FailRecord(0, "cut short (" + std::to_string(got) + " of its " + std::to_string(kRecordHeadBytes) +
                      " header bytes; truncated file?)");
  }
  const std::uint8_t* bytes = head_bytes_.data();
  if (std::memcmp(bytes, format_.record_magic.data(), 4) != 0) {
    FailRecord(0, "does not start with " + Text(format_.record_magic) + " (corrupt file?)");
  }
  const std::uint32_t camera_index = GetLe32(bytes + 4);
  if (camera_index >= cameras_.size()) {
    FailRecord(4, "camera index " + std::to_string(camera_index) + " is not below the camera count " +
                      std::to_string(cameras_.size()));
  }
  const std::uint8_t flags = bytes[24];
  if ((flags & ~kFlagDropped) != 0) FailRecord(24, "unknown flags " + std::to_string(flags));
  if (GetLe16(bytes + 26) != 0) FailRecord(26, "reserved bytes are not zero");
  head_.camera_index = camera_index;
  head_.frame_index = static_cast<std::int64_t>(GetLe64(bytes + 8));
  head_.timestamp_ns = static_cast<std::int64_t>(GetLe64(bytes + 16));
  head_.dropped = (flags & kFlagDropped) != 0;
  head_.format_byte = bytes[25];
  head_.count = GetLe32(bytes + 28);
  head = head_;
  return true;
}

std::span<const std::uint8_t> RecordFileReader::ReadPayload(std::size_t size) {
  const std::int64_t record_bytes = static_cast<std::int64_t>(kRecordHeadBytes + size + kCrcBytes);
  if (record_bytes > file_size_ - record_start_) {
    FailRecord(0, "cut short (" + std::to_string(record_bytes) + " bytes declared, " +
                      std::to_string(file_size_ - record_start_) + " left in the file; truncated file?)");
  }
  payload_.resize(size);
  stream_->read(reinterpret_cast<char*>(payload_.data()), static_cast<std::streamsize>(size));
  std::uint8_t stored[kCrcBytes];
  stream_->read(reinterpret_cast<char*>(stored), sizeof(stored));
  if (!*stream_) FailRecord(0, "cannot be read");
  Crc32 crc;
  crc.Update(head_bytes_);
  crc.Update(payload_);
  const std::uint32_t stored_crc = GetLe32(stored);
  if (crc.Value() != stored_crc) {
    FailRecord(record_bytes - static_cast<std::int64_t>(kCrcBytes), "CRC-32 mismatch (stored " + Hex32(stored_crc) +
                                                                         ", computed " + Hex32(crc.Value()) +
                                                                         "): corrupt record");
  }
  const std::size_t camera = static_cast<std::size_t>(head_.camera_index);
  std::int64_t& last = last_frame_index_[camera];
  if (head_.frame_index < 0 || head_.frame_index <= last) {
    FailRecord(8, "frame index " + std::to_string(head_.frame_index) + " of camera '" + cameras_[camera].name +
                      "' is negative or not above its previous one (" + std::to_string(last) + ")");
  }
  if (head_.timestamp_ns < -1) FailRecord(16, "timestamp " + std::to_string(head_.timestamp_ns) + " is below -1");
  last = head_.frame_index;
  offset_ = record_start_ + record_bytes;
  ++record_count_;
  return payload_;
}

}  // namespace opticap::io

#pragma once
// The binary framing that frame recordings (.ocfr) and observation
// recordings (.ocob) share (docs/formats.md): little-endian numbers; a header
// of an 8-byte magic, the format version, the header's size in bytes, the
// camera count and per camera its name, image size, the format's own fields
// and frame rate, closed by a CRC-32; then one record per camera frame, each
// a 32-byte head (4-byte magic, camera index, frame index, timestamp, flags,
// a byte for the format, two reserved bytes, a count), the format's payload
// and a CRC-32 of head and payload.
//
// RecordFileWriter writes such a file to "<path>.tmp" and renames it into
// place on Close(). RecordFileReader streams it back: it checks each size
// against the limits and the bytes left in the file before it allocates,
// then the CRC, then the indices, and reports every defect as a
// core::FileError "<path>: byte <offset>: [record <n>: ]<problem>". The
// formats add what is theirs: the camera fields, the head's format byte and
// count, and the payload.

#include <array>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/camera.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"

namespace opticap::io {

// What a format fixes of the framing.
struct RecordFileFormat {
  std::string_view name;     // "frame recording", in messages
  std::string_view article;  // "a" or "an", before the name
  std::array<char, 8> file_magic{};
  std::array<char, 4> record_magic{};
  std::uint32_t version = 1;
  std::size_t max_cameras = 1;
  int max_side_px = 1;          // image width and height: 1 to this
  std::int64_t max_pixels = 1;  // width × height: at most this
  std::size_t camera_field_bytes = 0;  // the format's own per camera, between height and frame rate

  // "a frame recording".
  std::string WithArticle() const;
};

inline constexpr std::size_t kRecordFileMaxNameBytes = 255;
// Where the first camera starts in the header.
inline constexpr std::int64_t kRecordFileCamerasOffset = 20;
inline constexpr std::size_t kRecordHeadBytes = 32;

struct RecordFileCamera {
  std::string name;
  core::ImageSize image_size;
  double frame_rate_hz = 0.0;
  std::vector<std::uint8_t> fields;  // the format's own, camera_field_bytes of them
  std::int64_t fields_offset = 0;    // where `fields` start in the file (as read)
};

// The checks every recording makes of its cameras: 1 to max_cameras of them,
// each with a name of 1..255 bytes that no other camera has, an image size in
// the format's limits and a finite frame rate >= 0. Throws core::Error.
void CheckRecordFileCameras(const RecordFileFormat& format, std::span<const RecordFileCamera> cameras);

// `header`, or a core::FileError naming `path` with what its Check() threw.
template <class Header>
Header CheckedRecordFileHeader(const std::filesystem::path& path, Header header) {
  try {
    header.Check();
  } catch (const core::Error& error) {
    throw core::FileError(path, error.what());
  }
  return header;
}

// A record's 32 head bytes.
struct RecordHead {
  std::int64_t camera_index = 0;   // offset 4, uint32: into the header's cameras
  std::int64_t frame_index = 0;    // offset 8: from 0, increasing per camera
  std::int64_t timestamp_ns = -1;  // offset 16: -1 when unknown
  bool dropped = false;            // offset 24, flag bit 0; the other bits are 0
  std::uint8_t format_byte = 0;    // offset 25: the format's (0 where it has none)
  std::uint32_t count = 0;         // offset 28: the payload's size or item count, as the format says
};

// The per-camera counts `opticap info` shows of a recording: `camera` (with
// frames, dropped, first_frame_index and last_frame_index) counts a record.
template <class CameraSummary>
void CountRecord(CameraSummary& camera, std::int64_t frame_index, bool dropped) {
  ++camera.frames;
  if (dropped) ++camera.dropped;
  if (camera.first_frame_index < 0) camera.first_frame_index = frame_index;
  camera.last_frame_index = frame_index;
}

class RecordFileWriter {
 public:
  // Writes the header to "<path>.tmp". The cameras have passed the format's
  // checks. Throws core::FileError naming `path`.
  RecordFileWriter(const std::filesystem::path& path, const RecordFileFormat& format,
                   std::span<const RecordFileCamera> cameras);
  RecordFileWriter(const RecordFileWriter&) = delete;
  RecordFileWriter& operator=(const RecordFileWriter&) = delete;

  // Throws core::FileError when the writer is closed, the camera index is
  // out of range, the frame index is negative or not above the camera's
  // previous one, or the timestamp is below -1.
  void CheckHead(const RecordHead& head) const;
  // Throws core::FileError "<path>: record <n>: <problem>" for the record
  // being written.
  [[noreturn]] void Fail(const std::string& problem) const;

  // Appends the record (head, payload, CRC-32) after CheckHead.
  void Write(const RecordHead& head, std::span<const std::uint8_t> payload);
  // Flushes, syncs and renames the file into place.
  void Close();

  std::int64_t RecordCount() const { return record_count_; }

 private:
  std::filesystem::path path_;
  const RecordFileFormat& format_;
  AtomicFileStream file_;  // "<path>.tmp" until Close()
  std::vector<std::string> camera_names_;
  std::vector<std::int64_t> last_frame_index_;
  std::int64_t record_count_ = 0;
  bool closed_ = false;
};

class RecordFileReader {
 public:
  // Opens `path` for reading. Throws core::FileError when it is missing,
  // a folder or no regular file.
  static std::unique_ptr<std::istream> Open(const std::filesystem::path& path, const RecordFileFormat& format);

  // Reads the header from `stream` (a whole file, positioned at its start);
  // `path` only names the source in errors.
  RecordFileReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path,
                   const RecordFileFormat& format);

  const std::filesystem::path& Path() const { return path_; }
  const std::vector<RecordFileCamera>& Cameras() const { return cameras_; }

  // Throws core::FileError "<path>: byte <offset>: <problem>".
  [[noreturn]] void Fail(std::int64_t offset, const std::string& problem) const;
  // Fails at the first camera with "header: " and what `header.Check()` threw.
  template <class Header>
  void CheckHeader(const Header& header) const {
    try {
      header.Check();
    } catch (const core::Error& error) {
      Fail(kRecordFileCamerasOffset, std::string("header: ") + error.what());
    }
  }

  // The next record's head; false at the end of the file. Checks the magic,
  // the camera index, the flags and the reserved bytes; the format checks
  // the rest and calls ReadPayload.
  bool NextHead(RecordHead& head);
  // Throws core::FileError "<path>: byte <record start + offset>: record <n>:
  // <problem>" for the record being read.
  [[noreturn]] void FailRecord(std::int64_t offset_in_record, const std::string& problem) const;
  // The record's `size` payload bytes (after checking that they and the CRC
  // fit the file), with the CRC checked, then the head's frame index and
  // timestamp; the record then counts as read. Valid until the next call.
  std::span<const std::uint8_t> ReadPayload(std::size_t size);

  // Records read so far, and the byte offset of the next one.
  std::int64_t RecordCount() const { return record_count_; }
  std::int64_t Offset() const { return offset_; }

 private:
  void ReadHeader();

  std::filesystem::path path_;
  const RecordFileFormat& format_;
  std::unique_ptr<std::istream> stream_;
  std::int64_t file_size_ = 0;
  std::int64_t offset_ = 0;
  std::vector<RecordFileCamera> cameras_;
  std::vector<std::int64_t> last_frame_index_;
  std::array<std::uint8_t, kRecordHeadBytes> head_bytes_{};
  RecordHead head_;
  std::int64_t record_start_ = 0;
  std::int64_t record_index_ = 0;
  std::vector<std::uint8_t> payload_;
  std::int64_t record_count_ = 0;
};

}  // namespace opticap::io

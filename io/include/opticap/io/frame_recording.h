#pragma once
// Frame recordings (.ocfr): the raw frames of a capture, camera by camera,
// as `opticap synth --recording` and a live capture write them and
// `opticap detect` reads them. One little-endian binary file: a header
// naming the cameras, then one record per frame, each with its own CRC-32,
// pixels compressed losslessly by zero runs (suited to mostly dark marker
// images). Byte layout in docs/formats.md ("Frame recording").
//
// Both ends stream: the writer appends record after record, the reader holds
// one frame at a time, so a recording may be far larger than memory.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "opticap/core/camera.h"
#include "opticap/core/image.h"

namespace opticap::io {

class RecordFileReader;  // the framing both recordings share
class RecordFileWriter;

inline constexpr int kFrameRecordingVersion = 1;
// The limits a recording must keep to (checked on writing and reading).
inline constexpr int kFrameRecordingMaxCameras = 1024;
inline constexpr int kFrameRecordingMaxSide = 1 << 15;           // pixels, width and height
inline constexpr std::int64_t kFrameRecordingMaxPixels = 1 << 26;  // per frame (64 Mpx)

struct FrameRecordingCamera {
  std::string name;            // 1..255 bytes, unique in the recording
  core::ImageSize image_size;  // every frame of this camera has this size
  core::PixelFormat pixel_format = core::PixelFormat::kMono8;
  double frame_rate_hz = 0.0;  // 0 when unknown
};

struct FrameRecordingHeader {
  std::vector<FrameRecordingCamera> cameras;

  // Throws core::Error when the header breaks the limits above, a name is
  // empty, too long or repeated, or a rate is negative or not finite.
  void Check() const;
};

struct FrameRecord {
  int camera_index = 0;           // into FrameRecordingHeader::cameras
  std::int64_t frame_index = 0;   // from 0, increasing per camera
  std::int64_t timestamp_ns = -1; // the camera's timestamp; -1 when unknown
  bool dropped = false;           // the camera lost this frame: no pixels
  core::Image image;              // empty when dropped
};

// Writes a recording to "<path>.tmp" and renames it to `path` on Close(), so
// `path` only ever holds a complete recording. Destroying a writer that was
// not closed removes the temporary file.
class FrameRecordingWriter {
 public:
  // Throws core::FileError naming `path` when the header is invalid or the
  // temporary file cannot be created.
  FrameRecordingWriter(const std::filesystem::path& path, FrameRecordingHeader header);
  FrameRecordingWriter(const FrameRecordingWriter&) = delete;
  FrameRecordingWriter& operator=(const FrameRecordingWriter&) = delete;

  // Appends one record. Throws core::FileError when the camera index is out
  // of range, the frame index is negative or not above the camera's previous
  // one, the timestamp is below -1, the image's size or format differs from
  // the camera's (or a dropped frame carries pixels), or writing fails.
  void Write(const FrameRecord& record);

  // Flushes, syncs and renames the file into place. Throws core::FileError.
  void Close();

  const FrameRecordingHeader& Header() const { return header_; }
  std::int64_t RecordCount() const;

  ~FrameRecordingWriter();

 private:
  FrameRecordingHeader header_;
  std::unique_ptr<RecordFileWriter> file_;  // "<path>.tmp" until Close()
  std::vector<std::uint8_t> payload_;
};

// Reads a recording record by record. Every error — a wrong magic or
// version, a header or record that is cut short, a CRC that does not match,
// a size, index or count out of range — is a core::FileError naming the file
// and the byte offset (and the record) where it was found. Sizes read from
// the file are checked against the header and the file's length before
// anything is allocated.
class FrameRecordingReader {
 public:
  // Opens `path` and reads its header.
  explicit FrameRecordingReader(const std::filesystem::path& path);
  // Reads from `stream` (a whole recording, positioned at its start);
  // `path` only names the source in errors.
  FrameRecordingReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path);

  const FrameRecordingHeader& Header() const { return header_; }

  // The next record into `record` (its image buffer is reused when the size
  // and format allow); false at the end of the file.
  bool Next(FrameRecord& record);

  // Records read so far, and the byte offset of the next one.
  std::int64_t RecordCount() const;
  std::int64_t Offset() const;

  ~FrameRecordingReader();
  FrameRecordingReader(FrameRecordingReader&&) noexcept;
  FrameRecordingReader& operator=(FrameRecordingReader&&) noexcept;

 private:
  std::unique_ptr<RecordFileReader> file_;
  FrameRecordingHeader header_;
};

// What `opticap info` shows of a recording: read through once, every record
// checked.
struct FrameRecordingCameraSummary {
  std::int64_t frames = 0;   // records, dropped ones included
  std::int64_t dropped = 0;
  std::int64_t first_frame_index = -1;
  std::int64_t last_frame_index = -1;
};

struct FrameRecordingSummary {
  FrameRecordingHeader header;
  std::vector<FrameRecordingCameraSummary> cameras;  // one per header camera
  std::int64_t records = 0;
  std::int64_t file_bytes = 0;
  std::int64_t pixel_bytes = 0;  // the frames' size uncompressed
};

FrameRecordingSummary SummarizeFrameRecording(const std::filesystem::path& path);

}  // namespace opticap::io

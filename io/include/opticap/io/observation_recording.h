#pragma once
// Observation recordings (.ocob): the 2D centroids each camera saw in each
// frame, with their size, intensity and shape, and the camera timestamps, as
// `opticap detect` writes them and the later stages read them. One
// little-endian binary file: a header naming the cameras, then one record
// per camera frame, each with its own CRC-32. Byte layout in
// docs/formats.md ("Observation recording").
//
// Both ends stream: the writer appends record after record, the reader holds
// one camera frame at a time. WriteObservationCsv exports a recording as CSV.

#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "opticap/core/camera.h"
#include "opticap/core/observation.h"

namespace opticap::io {

class RecordFileReader;  // the framing both recordings share
class RecordFileWriter;

inline constexpr int kObservationRecordingVersion = 1;
// The limits a recording must keep to (checked on writing and reading).
inline constexpr int kObservationRecordingMaxCameras = 1024;
inline constexpr int kObservationRecordingMaxSide = 1 << 15;                 // pixels, width and height
inline constexpr std::int64_t kObservationRecordingMaxCentroids = 1 << 20;  // per camera frame

struct ObservationRecordingCamera {
  std::string name;            // 1..255 bytes, unique in the recording
  core::ImageSize image_size;  // the size of the images the centroids come from
  double frame_rate_hz = 0.0;  // 0 when unknown
};

struct ObservationRecordingHeader {
  std::vector<ObservationRecordingCamera> cameras;

  // Throws core::Error when the header breaks the limits above, a name is
  // empty, too long or repeated, or a rate is negative or not finite.
  void Check() const;
};

// Throws core::Error when a centroid cannot be stored: a position that is
// not finite, a diameter or intensity that is negative or not finite, a
// roundness outside [0, 1].
void CheckCentroid(const core::Centroid& centroid);

// Writes a recording to "<path>.tmp" and renames it to `path` on Close(), so
// `path` only ever holds a complete recording. Destroying a writer that was
// not closed removes the temporary file.
class ObservationRecordingWriter {
 public:
  // Throws core::FileError naming `path` when the header is invalid or the
  // temporary file cannot be created.
  ObservationRecordingWriter(const std::filesystem::path& path, ObservationRecordingHeader header);
  ObservationRecordingWriter(const ObservationRecordingWriter&) = delete;
  ObservationRecordingWriter& operator=(const ObservationRecordingWriter&) = delete;

  // Appends one camera frame (frame.camera indexes Header().cameras).
  // Throws core::FileError when the camera is out of range, the frame index
  // is negative or not above the camera's previous one, the timestamp is
  // below -1, a dropped frame has centroids, there are more than
  // kObservationRecordingMaxCentroids, a centroid fails CheckCentroid, or
  // writing fails.
  void Write(const core::CameraFrame& frame);

  // Flushes, syncs and renames the file into place. Throws core::FileError.
  void Close();

  const ObservationRecordingHeader& Header() const { return header_; }
  std::int64_t RecordCount() const;

  ~ObservationRecordingWriter();

 private:
  ObservationRecordingHeader header_;
  std::unique_ptr<RecordFileWriter> file_;  // "<path>.tmp" until Close()
  std::vector<std::uint8_t> payload_;
};

// Reads a recording record by record. Every error — a wrong magic or
// version, a header or record that is cut short, a CRC that does not match,
// an index, count or value out of range — is a core::FileError
// "<file>: byte <offset>: ..." naming the byte offset (and the record) where
// it was found. A centroid count is checked against the limit and the bytes
// left in the file before anything is allocated.
class ObservationRecordingReader {
 public:
  // Opens `path` and reads its header.
  explicit ObservationRecordingReader(const std::filesystem::path& path);
  // Reads from `stream` (a whole recording, positioned at its start);
  // `path` only names the source in errors.
  ObservationRecordingReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path);

  const ObservationRecordingHeader& Header() const { return header_; }
  const std::filesystem::path& Path() const;

  // The next camera frame into `frame` (its centroid vector is reused);
  // false at the end of the file.
  bool Next(core::CameraFrame& frame);

  // Records read so far, and the byte offset of the next one.
  std::int64_t RecordCount() const;
  std::int64_t Offset() const;

  ~ObservationRecordingReader();
  ObservationRecordingReader(ObservationRecordingReader&&) noexcept;
  ObservationRecordingReader& operator=(ObservationRecordingReader&&) noexcept;

 private:
  std::unique_ptr<RecordFileReader> file_;
  ObservationRecordingHeader header_;
};

// The rest of `reader`'s records as CSV:
//
//   camera,frame,timestamp_ns,u,v,diameter_px,intensity,roundness,merged
//   cam00,0,0,512.25,301.5,6.5,4180,0.97,0
//   cam01,0,-1,,,,,,
//
// One row per centroid, records in file order, centroids in record order;
// camera is the camera's name (quoted as RFC 4180 says when it holds a
// comma, quote or line break), frame the frame index from 0, timestamp_ns
// -1 when unknown; numbers in the shortest text that reads back to the same
// double; merged 0 or 1. A dropped frame is one row with u..merged empty; a
// delivered frame without centroids has no row. Lines end with "\n".
void WriteObservationCsv(ObservationRecordingReader& reader, std::ostream& stream);

// Reads the recording at `recording` and writes its CSV to `csv`
// atomically. Throws core::FileError naming the file at fault.
void WriteObservationCsv(const std::filesystem::path& recording, const std::filesystem::path& csv);

// What `opticap info` shows of a recording: read through once, every record
// checked.
struct ObservationRecordingCameraSummary {
  std::int64_t frames = 0;     // records, dropped ones included
  std::int64_t dropped = 0;
  std::int64_t centroids = 0;
  std::int64_t merged = 0;     // centroids flagged merged
  std::int64_t first_frame_index = -1;
  std::int64_t last_frame_index = -1;
};

struct ObservationRecordingSummary {
  ObservationRecordingHeader header;
  std::vector<ObservationRecordingCameraSummary> cameras;  // one per header camera
  std::int64_t records = 0;
  std::int64_t centroids = 0;
  std::int64_t file_bytes = 0;
};

ObservationRecordingSummary SummarizeObservationRecording(const std::filesystem::path& path);

}  // namespace opticap::io

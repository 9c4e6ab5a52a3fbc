#include "opticap/io/observation_recording.h"

#include <cmath>
#include <string>

#include "csv_text.h"
#include "little_endian.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "record_file.h"

namespace opticap::io {
namespace {

// The framing of docs/formats.md ("Observation recording"): cameras have no
// fields of their own, the head's format byte is reserved (0), its count is
// the number of centroids.
constexpr RecordFileFormat kObservationRecordingFormat{
    .name = "observation recording",
    .article = "an",
    .file_magic = {'O', 'P', 'T', 'C', 'O', 'B', 'S', '1'},
    .record_magic = {'O', 'B', 'S', 'V'},
    .version = kObservationRecordingVersion,
    .max_cameras = kObservationRecordingMaxCameras,
    .max_side_px = kObservationRecordingMaxSide,
    .max_pixels = std::int64_t{kObservationRecordingMaxSide} * kObservationRecordingMaxSide,
    .camera_field_bytes = 0,
};
constexpr std::size_t kCentroidBytes = 41;  // u, v, diameter, intensity, roundness (float64), flags
constexpr std::uint8_t kFlagMerged = 0x01;

std::vector<RecordFileCamera> FileCameras(const ObservationRecordingHeader& header) {
  std::vector<RecordFileCamera> cameras;
  for (const ObservationRecordingCamera& camera : header.cameras) {
    cameras.push_back({camera.name, camera.image_size, camera.frame_rate_hz, {}, 0});
  }
  return cameras;
}

}  // namespace

void ObservationRecordingHeader::Check() const { CheckRecordFileCameras(kObservationRecordingFormat, FileCameras(*this)); }

void CheckCentroid(const core::Centroid& centroid) {
  if (!std::isfinite(centroid.position_px.x()) || !std::isfinite(centroid.position_px.y())) {
    throw core::Error("centroid position is not finite");
  }
  if (!std::isfinite(centroid.diameter_px) || centroid.diameter_px < 0.0) {
    throw core::Error("centroid diameter must be finite and >= 0");
  }
  if (!std::isfinite(centroid.intensity) || centroid.intensity < 0.0) {
    throw core::Error("centroid intensity must be finite and >= 0");
  }
  if (!(centroid.roundness >= 0.0 && centroid.roundness <= 1.0)) {
    throw core::Error("centroid roundness must be in [0, 1]");
  }
}

// ---------------------------------------------------------------- writer

ObservationRecordingWriter::ObservationRecordingWriter(const std::filesystem::path& path,
                                                       ObservationRecordingHeader header)
    : header_(CheckedRecordFileHeader(path, std::move(header))),
      file_(std::make_unique<RecordFileWriter>(path, kObservationRecordingFormat, FileCameras(header_))) {}

ObservationRecordingWriter::~ObservationRecordingWriter() = default;

void ObservationRecordingWriter::Write(const core::CameraFrame& frame) {
  const RecordHead head{.camera_index = frame.camera.value(),
                        .frame_index = frame.frame,
                        .timestamp_ns = frame.timestamp_ns,
                        .dropped = frame.dropped,
                        .format_byte = 0,
                        .count = static_cast<std::uint32_t>(frame.centroids.size())};
  file_->CheckHead(head);
  if (frame.dropped && !frame.centroids.empty()) file_->Fail("a dropped frame carries no centroids");
  if (static_cast<std::int64_t>(frame.centroids.size()) > kObservationRecordingMaxCentroids) {
    file_->Fail(std::to_string(frame.centroids.size()) + " centroids, more than a record holds (" +
                std::to_string(kObservationRecordingMaxCentroids) + ")");
  }
  payload_.clear();
  payload_.reserve(frame.centroids.size() * kCentroidBytes);
  for (std::size_t i = 0; i < frame.centroids.size(); ++i) {
    const core::Centroid& centroid = frame.centroids[i];
    try {
      CheckCentroid(centroid);
    } catch (const core::Error& error) {
      file_->Fail("centroid " + std::to_string(i) + ": " + error.what());
    }
    PutLeDouble(payload_, centroid.position_px.x());
    PutLeDouble(payload_, centroid.position_px.y());
    PutLeDouble(payload_, centroid.diameter_px);
    PutLeDouble(payload_, centroid.intensity);
    PutLeDouble(payload_, centroid.roundness);
    PutLe8(payload_, centroid.merged ? kFlagMerged : 0);
  }
  file_->Write(head, payload_);
}

void ObservationRecordingWriter::Close() { file_->Close(); }

std::int64_t ObservationRecordingWriter::RecordCount() const { return file_->RecordCount(); }

// ---------------------------------------------------------------- reader

ObservationRecordingReader::ObservationRecordingReader(const std::filesystem::path& path)
    : ObservationRecordingReader(RecordFileReader::Open(path, kObservationRecordingFormat), path) {}

ObservationRecordingReader::ObservationRecordingReader(std::unique_ptr<std::istream> stream,
                                                       const std::filesystem::path& path)
    : file_(std::make_unique<RecordFileReader>(std::move(stream), path, kObservationRecordingFormat)) {
  for (const RecordFileCamera& read : file_->Cameras()) {
    header_.cameras.push_back({read.name, read.image_size, read.frame_rate_hz});
  }
  file_->CheckHeader(header_);
}

ObservationRecordingReader::~ObservationRecordingReader() = default;
ObservationRecordingReader::ObservationRecordingReader(ObservationRecordingReader&&) noexcept = default;
ObservationRecordingReader& ObservationRecordingReader::operator=(ObservationRecordingReader&&) noexcept = default;

const std::filesystem::path& ObservationRecordingReader::Path() const { return file_->Path(); }
std::int64_t ObservationRecordingReader::RecordCount() const { return file_->RecordCount(); }
std::int64_t ObservationRecordingReader::Offset() const { return file_->Offset(); }

bool ObservationRecordingReader::Next(core::CameraFrame& frame) {
  RecordHead head;
  if (!file_->NextHead(head)) return false;
  if (head.format_byte != 0) file_->FailRecord(25, "reserved bytes are not zero");
  if (head.dropped && head.count != 0) {
    file_->FailRecord(28, "a dropped frame with " + std::to_string(head.count) + " centroids");
  }
  if (head.count > static_cast<std::uint64_t>(kObservationRecordingMaxCentroids)) {
    file_->FailRecord(28, "centroid count " + std::to_string(head.count) + " is above the limit " +
                              std::to_string(kObservationRecordingMaxCentroids));
  }
  const std::span<const std::uint8_t> payload = file_->ReadPayload(head.count * kCentroidBytes);

  frame.camera = core::CameraId(static_cast<std::int32_t>(head.camera_index));
  frame.frame = head.frame_index;
  frame.timestamp_ns = head.timestamp_ns;
  frame.dropped = head.dropped;
  frame.centroids.resize(head.count);
  for (std::size_t i = 0; i < head.count; ++i) {
    const std::uint8_t* bytes = payload.data() + i * kCentroidBytes;
    const std::int64_t at = static_cast<std::int64_t>(kRecordHeadBytes + i * kCentroidBytes);
    core::Centroid& centroid = frame.centroids[i];
    centroid.position_px = {GetLeDouble(bytes), GetLeDouble(bytes + 8)};
    centroid.diameter_px = GetLeDouble(bytes + 16);
    centroid.intensity = GetLeDouble(bytes + 24);
    centroid.roundness = GetLeDouble(bytes + 32);
    const std::uint8_t centroid_flags = bytes[40];
    if ((centroid_flags & ~kFlagMerged) != 0) {
      file_->FailRecord(at + 40, "centroid " + std::to_string(i) + " has unknown flags " +
                                     std::to_string(centroid_flags));
    }
    centroid.merged = (centroid_flags & kFlagMerged) != 0;
    try {
      CheckCentroid(centroid);
    } catch (const core::Error& error) {
      file_->FailRecord(at, "centroid " + std::to_string(i) + ": " + error.what());
    }
  }
  return true;
}

// ---------------------------------------------------------------- CSV, summary

void WriteObservationCsv(ObservationRecordingReader& reader, std::ostream& stream) {
  std::vector<std::string> names;
  for (const ObservationRecordingCamera& camera : reader.Header().cameras) names.push_back(CsvField(camera.name));
  stream << "camera,frame,timestamp_ns,u,v,diameter_px,intensity,roundness,merged\n";
  core::CameraFrame frame;
  std::string line;
  while (reader.Next(frame)) {
    std::string start = names[static_cast<std::size_t>(frame.camera.value())];
    start += ',';
    AppendNumber(start, frame.frame);
    start += ',';
    AppendNumber(start, frame.timestamp_ns);
    if (frame.dropped) {
      stream << start << ",,,,,,\n";
      continue;
    }
    for (const core::Centroid& centroid : frame.centroids) {
      line = start;
      for (double value : {centroid.position_px.x(), centroid.position_px.y(), centroid.diameter_px,
                           centroid.intensity, centroid.roundness}) {
        line += ',';
        AppendNumber(line, value);
      }
      line += centroid.merged ? ",1\n" : ",0\n";
      stream << line;
    }
    if (!stream) throw core::Error("writing the observation CSV failed (disk full?)");
  }
}

void WriteObservationCsv(const std::filesystem::path& recording, const std::filesystem::path& csv) {
  ObservationRecordingReader reader(recording);
  AtomicFileStream file(csv);
  WriteObservationCsv(reader, file.Stream());
  if (!file.Stream()) throw core::FileError(csv, "writing failed (disk full?)");
  file.Commit();
}

ObservationRecordingSummary SummarizeObservationRecording(const std::filesystem::path& path) {
  ObservationRecordingReader reader(path);
  ObservationRecordingSummary summary;
  summary.header = reader.Header();
  summary.cameras.resize(summary.header.cameras.size());
  core::CameraFrame frame;
  while (reader.Next(frame)) {
    ObservationRecordingCameraSummary& camera = summary.cameras[static_cast<std::size_t>(frame.camera.value())];
    CountRecord(camera, frame.frame, frame.dropped);
    camera.centroids += static_cast<std::int64_t>(frame.centroids.size());
    for (const core::Centroid& centroid : frame.centroids) camera.merged += centroid.merged ? 1 : 0;
    summary.centroids += static_cast<std::int64_t>(frame.centroids.size());
  }
  summary.records = reader.RecordCount();
  summary.file_bytes = reader.Offset();
  return summary;
}

}  // namespace opticap::io

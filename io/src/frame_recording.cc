#include "opticap/io/frame_recording.h"

#include <string>

#include "frame_payload_codec.h"
#include "opticap/core/error.h"
#include "record_file.h"

namespace opticap::io {
namespace {

constexpr std::uint8_t kMono8Code = 0;
constexpr std::uint8_t kMono16Code = 1;

// The framing of docs/formats.md ("Frame recording"); a camera's own field
// is its pixel format, the head's format byte the pixel encoding, its count
// the payload size in bytes.
constexpr RecordFileFormat kFrameRecordingFormat{
    .name = "frame recording",
    .article = "a",
    .file_magic = {'O', 'P', 'T', 'C', 'F', 'R', 'M', '1'},
    .record_magic = {'F', 'R', 'M', 'E'},
    .version = kFrameRecordingVersion,
    .max_cameras = kFrameRecordingMaxCameras,
    .max_side_px = kFrameRecordingMaxSide,
    .max_pixels = kFrameRecordingMaxPixels,
    .camera_field_bytes = 1,
};

std::vector<RecordFileCamera> FileCameras(const FrameRecordingHeader& header) {
  std::vector<RecordFileCamera> cameras;
  for (const FrameRecordingCamera& camera : header.cameras) {
    const std::uint8_t format = camera.pixel_format == core::PixelFormat::kMono16 ? kMono16Code : kMono8Code;
    cameras.push_back({camera.name, camera.image_size, camera.frame_rate_hz, {format}, 0});
  }
  return cameras;
}

bool SameLayout(const core::Image& image, const FrameRecordingCamera& camera) {
  return image.Size() == camera.image_size && image.Format() == camera.pixel_format;
}

}  // namespace

void FrameRecordingHeader::Check() const {
  CheckRecordFileCameras(kFrameRecordingFormat, FileCameras(*this));
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].pixel_format != core::PixelFormat::kMono8 && cameras[i].pixel_format != core::PixelFormat::kMono16) {
      throw core::Error("camera " + std::to_string(i) + ": unknown pixel format");
    }
  }
}

// ---------------------------------------------------------------- writer

FrameRecordingWriter::FrameRecordingWriter(const std::filesystem::path& path, FrameRecordingHeader header)
    : header_(CheckedRecordFileHeader(path, std::move(header))),
      file_(std::make_unique<RecordFileWriter>(path, kFrameRecordingFormat, FileCameras(header_))) {}

FrameRecordingWriter::~FrameRecordingWriter() = default;

void FrameRecordingWriter::Write(const FrameRecord& record) {
  RecordHead head{.camera_index = record.camera_index,
                  .frame_index = record.frame_index,
                  .timestamp_ns = record.timestamp_ns,
                  .dropped = record.dropped};
  file_->CheckHead(head);
  const FrameRecordingCamera& camera = header_.cameras[static_cast<std::size_t>(record.camera_index)];
  FramePayloadEncoding encoding = FramePayloadEncoding::kRaw;
  if (record.dropped) {
    if (!record.image.Empty()) file_->Fail("a dropped frame carries no image");
    payload_.clear();
  } else {
    if (!SameLayout(record.image, camera)) {
      file_->Fail("image size or pixel format differs from camera '" + camera.name + "'");
    }
    encoding = EncodeFramePayload(record.image, payload_);
  }
  head.format_byte = static_cast<std::uint8_t>(encoding);
  head.count = static_cast<std::uint32_t>(payload_.size());
  file_->Write(head, payload_);
}

void FrameRecordingWriter::Close() { file_->Close(); }

std::int64_t FrameRecordingWriter::RecordCount() const { return file_->RecordCount(); }

// ---------------------------------------------------------------- reader

FrameRecordingReader::FrameRecordingReader(const std::filesystem::path& path)
    : FrameRecordingReader(RecordFileReader::Open(path, kFrameRecordingFormat), path) {}

FrameRecordingReader::FrameRecordingReader(std::unique_ptr<std::istream> stream, const std::filesystem::path& path)
    : file_(std::make_unique<RecordFileReader>(std::move(stream), path, kFrameRecordingFormat)) {
  for (const RecordFileCamera& read : file_->Cameras()) {
    const std::uint8_t format = read.fields[0];
    if (format != kMono8Code && format != kMono16Code) {
      file_->Fail(read.fields_offset, "camera " + std::to_string(header_.cameras.size()) +
                                          " has unknown pixel format " + std::to_string(format));
    }
    header_.cameras.push_back({read.name, read.image_size,
                               format == kMono16Code ? core::PixelFormat::kMono16 : core::PixelFormat::kMono8,
                               read.frame_rate_hz});
  }
  file_->CheckHeader(header_);
}

FrameRecordingReader::~FrameRecordingReader() = default;
FrameRecordingReader::FrameRecordingReader(FrameRecordingReader&&) noexcept = default;
FrameRecordingReader& FrameRecordingReader::operator=(FrameRecordingReader&&) noexcept = default;

std::int64_t FrameRecordingReader::RecordCount() const { return file_->RecordCount(); }
std::int64_t FrameRecordingReader::Offset() const { return file_->Offset(); }

bool FrameRecordingReader::Next(FrameRecord& record) {
  RecordHead head;
  if (!file_->NextHead(head)) return false;
  const FrameRecordingCamera& camera = header_.cameras[static_cast<std::size_t>(head.camera_index)];
  if (head.format_byte > static_cast<std::uint8_t>(FramePayloadEncoding::kZeroRuns)) {
    file_->FailRecord(25, "unknown pixel encoding " + std::to_string(head.format_byte));
  }
  const std::size_t raw_size = RawPayloadSize(camera.image_size, camera.pixel_format);
  if (head.dropped && (head.count != 0 || head.format_byte != 0)) {
    file_->FailRecord(28, "a dropped frame with pixel data");
  }
  if (!head.dropped && (head.count == 0 || head.count > raw_size)) {
    file_->FailRecord(28, "pixel data of " + std::to_string(head.count) + " bytes for a " +
                              std::to_string(camera.image_size.width_px) + " x " +
                              std::to_string(camera.image_size.height_px) + " frame (at most " +
                              std::to_string(raw_size) + ")");
  }
  const std::span<const std::uint8_t> payload = file_->ReadPayload(head.count);

  record.camera_index = static_cast<int>(head.camera_index);
  record.frame_index = head.frame_index;
  record.timestamp_ns = head.timestamp_ns;
  record.dropped = head.dropped;
  if (head.dropped) {
    record.image = core::Image();
    return true;
  }
  if (record.image.Empty() || !SameLayout(record.image, camera)) {
    record.image = core::Image(camera.image_size, camera.pixel_format);
  }
  try {
    DecodeFramePayload(static_cast<FramePayloadEncoding>(head.format_byte), payload, record.image);
  } catch (const core::Error& error) {
    file_->FailRecord(static_cast<std::int64_t>(kRecordHeadBytes), error.what());
  }
  return true;
}

FrameRecordingSummary SummarizeFrameRecording(const std::filesystem::path& path) {
  FrameRecordingReader reader(path);
  FrameRecordingSummary summary;
  summary.header = reader.Header();
  summary.cameras.resize(summary.header.cameras.size());
  FrameRecord record;
  while (reader.Next(record)) {
    const std::size_t camera = static_cast<std::size_t>(record.camera_index);
    CountRecord(summary.cameras[camera], record.frame_index, record.dropped);
    if (!record.dropped) {
      const FrameRecordingCamera& layout = summary.header.cameras[camera];
      summary.pixel_bytes += static_cast<std::int64_t>(RawPayloadSize(layout.image_size, layout.pixel_format));
    }
  }
  summary.records = reader.RecordCount();
  summary.file_bytes = reader.Offset();
  return summary;
}

}  // namespace opticap::io

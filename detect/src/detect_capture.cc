#include "opticap/detect/detect_capture.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>
#include <thread>

#include "opticap/core/error.h"
#include "opticap/core/observation.h"
#include "opticap/io/frame_recording.h"
#include "opticap/io/image_file.h"
#include "opticap/io/observation_recording.h"
#include "opticap/io/rig_file.h"

namespace opticap::detect {
namespace {

namespace fs = std::filesystem;

// One camera frame to detect: its image (decoded from a recording) or the
// file to read it from.
struct Job {
  core::CameraFrame frame;  // camera, frame, timestamp, dropped; centroids filled in
  fs::path image_path;      // image folders
  core::Image image;        // frame recordings
  core::ImageSize expected_size;
  BlobDetectionStats stats;
};

// Runs `body(i)` for i in [0, count) on up to `threads` threads; the first
// exception (lowest index among those thrown) is rethrown when all are done.
template <class Body>
void ParallelFor(int count, int threads, const Body& body) {
  const int workers = std::min(std::max(1, threads), count);
  std::vector<std::exception_ptr> failures(static_cast<std::size_t>(std::max(count, 0)));
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int i = next++; i < count; i = next++) {
      try {
        body(i);
      } catch (...) {
        failures[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& thread : pool) thread.join();
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
}

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// Detects every job of `jobs` (in parallel), then writes them in order.
class BatchDetector {
 public:
  BatchDetector(const DetectCaptureOptions& options, io::ObservationRecordingWriter& writer,
                DetectCaptureReport& report)
      : options_(options), threads_(ThreadCount(options.threads)), writer_(writer), report_(report) {}

  std::size_t BatchSize() const { return static_cast<std::size_t>(4 * threads_); }

  void Run(std::vector<Job>& jobs) {
    ParallelFor(static_cast<int>(jobs.size()), threads_, [&](int i) { Detect(jobs[static_cast<std::size_t>(i)]); });
    for (Job& job : jobs) {
      writer_.Write(job.frame);
      const std::size_t camera = static_cast<std::size_t>(job.frame.camera.value());
      ++report_.camera_frames;
      report_.frame_count = std::max(report_.frame_count, job.frame.frame + 1);
      if (job.frame.dropped) ++report_.dropped_frames;
      report_.centroids += static_cast<std::int64_t>(job.frame.centroids.size());
      report_.centroids_per_camera[camera] += static_cast<std::int64_t>(job.frame.centroids.size());
      for (const core::Centroid& centroid : job.frame.centroids) report_.merged += centroid.merged ? 1 : 0;
      BlobDetectionStats& total = report_.stats;
      total.components += job.stats.components;
      total.too_small += job.stats.too_small;
      total.too_large += job.stats.too_large;
      total.not_round += job.stats.not_round;
      total.merged += job.stats.merged;
      total.split += job.stats.split;
    }
    jobs.clear();
  }

 private:
  void Detect(Job& job) const {
    if (job.frame.dropped) return;
    if (!job.image_path.empty()) {
      job.image = io::ReadImageFile(job.image_path);
      if (job.image.Size() != job.expected_size) {
        throw core::FileError(job.image_path, "image is " + std::to_string(job.image.Width()) + " x " +
                                                  std::to_string(job.image.Height()) + ", the camera's are " +
                                                  std::to_string(job.expected_size.width_px) + " x " +
                                                  std::to_string(job.expected_size.height_px));
      }
    }
    job.frame.centroids = DetectBlobs(job.image, options_.blobs, &job.stats);
    job.image = core::Image();
  }

  const DetectCaptureOptions& options_;
  int threads_;
  io::ObservationRecordingWriter& writer_;
  DetectCaptureReport& report_;
};

// The frame index of an image file name "<digits>.png" (or .pgm).
std::optional<std::int64_t> FrameOfFileName(const fs::path& path) {
  const std::string extension = path.extension().string();
  if (extension != ".png" && extension != ".pgm") return std::nullopt;
  const std::string stem = path.stem().string();
  if (stem.empty() || stem.size() > 12) return std::nullopt;
  for (char c : stem) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
  }
  return std::stoll(stem);
}

struct FolderCamera {
  io::ObservationRecordingCamera layout;
  std::map<std::int64_t, fs::path> frames;
};

// The frames in images/<name>, by frame index.
std::map<std::int64_t, fs::path> ListFrames(const fs::path& folder) {
  std::map<std::int64_t, fs::path> frames;
  std::error_code error;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    if (!it->is_regular_file(error)) continue;
    if (const std::optional<std::int64_t> frame = FrameOfFileName(it->path())) frames[*frame] = it->path();
  }
  if (error) throw core::FileError(folder, "cannot be listed: " + error.message());
  return frames;
}

void ReportProgress(const DetectCaptureOptions& options, double fraction) {
  if (options.progress) options.progress(std::clamp(fraction, 0.0, 1.0));
}

void DetectImageFolder(const DetectCaptureOptions& options, DetectCaptureReport& report) {
  const fs::path images = options.input / "images";
  if (!fs::is_directory(images)) {
    throw core::FileError(options.input, "no images/ folder (images/<camera>/FFFFFF.png) and no frames.ocfr");
  }
  std::vector<FolderCamera> cameras;
  const fs::path rig_path = options.input / "rig.toml";
  if (fs::exists(rig_path)) {
    const core::Rig rig = io::ReadRigFile(rig_path);
    for (const core::Camera& camera : rig.cameras) {
      const fs::path folder = images / camera.name;
      if (!fs::is_directory(folder)) {
        throw core::FileError(folder, "missing: rig.toml names camera '" + camera.name + "'");
      }
      FolderCamera& added = cameras.emplace_back();
      added.layout.name = camera.name;
      added.layout.image_size = camera.image_size;
      added.layout.frame_rate_hz = rig.frame_rate_hz;
      added.frames = ListFrames(folder);
    }
  } else {
    std::vector<fs::path> folders;
    for (const fs::directory_entry& entry : fs::directory_iterator(images)) {
      if (entry.is_directory()) folders.push_back(entry.path());
    }
    std::sort(folders.begin(), folders.end());
    for (const fs::path& folder : folders) {
      std::map<std::int64_t, fs::path> frames = ListFrames(folder);
      if (frames.empty()) continue;
      FolderCamera& added = cameras.emplace_back();
      added.layout.name = folder.filename().string();
      added.layout.image_size = io::ReadImageFile(frames.begin()->second).Size();
      added.frames = std::move(frames);
    }
  }
  std::int64_t frame_count = 0;
  for (const FolderCamera& camera : cameras) {
    if (!camera.frames.empty()) frame_count = std::max(frame_count, camera.frames.rbegin()->first + 1);
  }
  if (cameras.empty() || frame_count == 0) {
    throw core::FileError(images, "holds no frames (images/<camera>/FFFFFF.png)");
  }

  io::ObservationRecordingHeader header;
  for (const FolderCamera& camera : cameras) header.cameras.push_back(camera.layout);
  io::ObservationRecordingWriter writer(options.output, header);
  report.camera_count = static_cast<int>(cameras.size());
  report.centroids_per_camera.assign(cameras.size(), 0);
  BatchDetector detector(options, writer, report);
  std::vector<Job> jobs;
  for (std::int64_t frame = 0; frame < frame_count; ++frame) {
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      Job job;
      job.frame.camera = core::CameraId(static_cast<std::int32_t>(c));
      job.frame.frame = frame;
      job.expected_size = cameras[c].layout.image_size;
      const auto found = cameras[c].frames.find(frame);
      job.frame.dropped = found == cameras[c].frames.end();
      if (!job.frame.dropped) job.image_path = found->second;
      jobs.push_back(std::move(job));
    }
    if (jobs.size() >= detector.BatchSize() || frame + 1 == frame_count) {
      detector.Run(jobs);
      ReportProgress(options, static_cast<double>(frame + 1) / static_cast<double>(frame_count));
    }
  }
  writer.Close();
}

void DetectFrameRecording(const DetectCaptureOptions& options, const fs::path& path, DetectCaptureReport& report) {
  io::FrameRecordingReader reader(path);
  std::error_code error;
  const double file_bytes = static_cast<double>(fs::file_size(path, error));
  io::ObservationRecordingHeader header;
  for (const io::FrameRecordingCamera& camera : reader.Header().cameras) {
    header.cameras.push_back({camera.name, camera.image_size, camera.frame_rate_hz});
  }
  io::ObservationRecordingWriter writer(options.output, header);
  report.camera_count = static_cast<int>(header.cameras.size());
  report.centroids_per_camera.assign(header.cameras.size(), 0);
  BatchDetector detector(options, writer, report);
  std::vector<Job> jobs;
  io::FrameRecord record;
  while (true) {
    const bool more = reader.Next(record);
    if (more) {
      Job job;
      job.frame.camera = core::CameraId(record.camera_index);
      job.frame.frame = record.frame_index;
      job.frame.timestamp_ns = record.timestamp_ns;
      job.frame.dropped = record.dropped;
      job.image = std::move(record.image);
      jobs.push_back(std::move(job));
    }
    if (jobs.size() >= detector.BatchSize() || (!more && !jobs.empty())) {
      detector.Run(jobs);
      if (file_bytes > 0.0) ReportProgress(options, static_cast<double>(reader.Offset()) / file_bytes);
    }
    if (!more) break;
  }
  ReportProgress(options, 1.0);
  writer.Close();
}

}  // namespace

void DetectCaptureOptions::Check() const {
  if (input.empty()) throw core::Error("detect: no input given");
  if (output.empty()) throw core::Error("detect: no output given");
  if (threads < 0) throw core::Error("detect: thread count must be >= 0");
  blobs.Check();
}

double DetectCaptureReport::MeanCentroidsPerFrame() const {
  const std::int64_t delivered = camera_frames - dropped_frames;
  return delivered > 0 ? static_cast<double>(centroids) / static_cast<double>(delivered) : 0.0;
}

DetectCaptureReport DetectCapture(const DetectCaptureOptions& options) {
  options.Check();
  std::error_code error;
  const fs::file_status status = fs::status(options.input, error);
  if (!fs::exists(status)) throw core::FileError(options.input, "no such file or folder");
  DetectCaptureReport report;
  if (fs::is_directory(status)) {
    const fs::path recording = options.input / "frames.ocfr";
    if (!fs::exists(options.input / "images") && fs::exists(recording)) {
      report.input_kind = CaptureInputKind::kFrameRecording;
      DetectFrameRecording(options, recording, report);
    } else {
      report.input_kind = CaptureInputKind::kImageFolder;
      DetectImageFolder(options, report);
    }
  } else {
    report.input_kind = CaptureInputKind::kFrameRecording;
    DetectFrameRecording(options, options.input, report);
  }
  if (!options.csv_path.empty()) io::WriteObservationCsv(options.output, options.csv_path);
  return report;
}

}  // namespace opticap::detect

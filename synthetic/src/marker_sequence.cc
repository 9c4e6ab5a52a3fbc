#include "marker_sequence.h"

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "capture_files.h"
#include "opticap/core/error.h"
#include "opticap/core/image.h"
#include "opticap/core/parallel_for.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/frame_recording.h"
#include "opticap/io/image_file.h"
#include "opticap/synthetic/seeded_random.h"
#include "recording_output.h"

namespace opticap::synthetic::internal {
namespace {

namespace fs = std::filesystem;

// Streams of the scene's seed, one per kind of randomness, so that turning
// one disturbance on or off leaves the others' numbers unchanged.
constexpr std::uint64_t kNoiseStream = 1;
constexpr std::uint64_t kDropStream = 2;
constexpr std::uint64_t kGhostStream = 3;

std::uint64_t CameraFrameStream(int camera, std::int64_t frame) {
  return (static_cast<std::uint64_t>(camera) << 40) ^ static_cast<std::uint64_t>(frame);
}

bool FrameDropped(const SeededRandom& drops, double probability, int camera, std::int64_t frame) {
  if (!(probability > 0.0)) return false;
  SeededRandom random = drops.Fork(CameraFrameStream(camera, frame));
  return random.Uniform() < probability;
}

bool AnyTimeOffset(const core::Rig& rig) {
  for (const core::Camera& camera : rig.cameras) {
    if (camera.time_offset_s != 0.0) return true;
  }
  return false;
}

// What one camera made of one frame: its rows of the truth files and its image.
struct CameraFrameResult {
  std::string truth_2d;
  std::string blobs;
  std::string ghosts;
  bool dropped = false;
  std::int64_t visible = 0;
  std::int64_t hidden = 0;
  core::Image image;
};

class SequenceRenderer {
 public:
  SequenceRenderer(const core::Rig& rig, const MarkerSequence& sequence, const SequenceImaging& imaging,
                   std::uint64_t seed, FrameOutput frames)
      : rig_(rig),
        sequence_(sequence),
        imaging_(imaging),
        frames_(frames),
        noise_(SeededRandom(seed).Fork(kNoiseStream)),
        drops_(SeededRandom(seed).Fork(kDropStream)),
        ghost_seed_(SeededRandom(seed).Fork(kGhostStream).NextU64()),
        offsets_(AnyTimeOffset(rig)) {}

  // The shared instant of frame f when no camera has a time offset.
  void SampleFrame(std::int64_t frame) {
    if (!offsets_) sequence_.sample(static_cast<double>(frame), shared_instant_);
  }

  void RenderCamera(int camera_index, std::int64_t frame, CameraFrameResult& result) const {
    const core::Camera& camera = rig_.cameras[static_cast<std::size_t>(camera_index)];
    SceneInstant own_instant;
    const SceneInstant* instant = &shared_instant_;
    if (offsets_) {
      sequence_.sample(static_cast<double>(frame) + camera.time_offset_s * sequence_.rate_hz, own_instant);
      instant = &own_instant;
    }
    result = CameraFrameResult{};
    result.dropped = FrameDropped(drops_, imaging_.dropped_frame_probability, camera_index, frame);

    // Present markers as spheres; missing ones get no sphere.
    const std::size_t marker_count = sequence_.marker_names.size();
    std::vector<MarkerSphere> spheres;
    std::vector<int> marker_of_sphere;
    spheres.reserve(marker_count);
    for (std::size_t m = 0; m < marker_count; ++m) {
      if (!instant->present[m]) continue;
      MarkerSphere sphere;
      sphere.p_in_world = instant->markers_in_world[m];
      sphere.radius_m = imaging_.marker_radius_m;
      spheres.push_back(sphere);
      marker_of_sphere.push_back(static_cast<int>(m));
    }
    const std::vector<MarkerVisibility> visibility =
        ComputeVisibility(camera, spheres, instant->capsules, imaging_.visibility);
    // Which spheres the image shows (std::vector<bool> has no span).
    std::unique_ptr<bool[]> sphere_visible(new bool[spheres.size() + 1]());

    std::size_t s = 0;
    for (std::size_t m = 0; m < marker_count; ++m) {
      const bool present = s < spheres.size() && marker_of_sphere[s] == static_cast<int>(m);
      AppendRowStart(result.truth_2d, camera, frame, m);
      AppendRowStart(result.blobs, camera, frame, m);
      if (!present) {
        result.truth_2d += ",,,0\n";
        result.blobs += ",,,missing\n";
        continue;
      }
      const MarkerSphere& sphere = spheres[s];
      const MarkerVisibility seen = visibility[s];
      const std::optional<Eigen::Vector2d> uv = camera.ProjectToPixel(sphere.p_in_world);
      const bool visible = seen == MarkerVisibility::kVisible && !result.dropped;
      sphere_visible[s] = seen == MarkerVisibility::kVisible;
      result.truth_2d += ',';
      if (uv) {
        AppendNumber(result.truth_2d, uv->x());
        result.truth_2d += ',';
        AppendNumber(result.truth_2d, uv->y());
      } else {
        result.truth_2d += ',';
      }
      result.truth_2d += visible ? ",1\n" : ",0\n";
      result.blobs += ',';
      if (uv) {
        const Eigen::Vector2d centroid = SphereImageCentroidPx(camera, sphere);
        AppendNumber(result.blobs, centroid.x());
        result.blobs += ',';
        AppendNumber(result.blobs, centroid.y());
        result.blobs += ',';
        AppendNumber(result.blobs, SphereImageDiameterPx(camera, sphere));
      } else {
        result.blobs += ",,";
      }
      result.blobs += ',';
      result.blobs += result.dropped && seen == MarkerVisibility::kVisible ? std::string_view("dropped_frame")
                                                                           : ToString(seen);
      result.blobs += '\n';
      if (visible) {
        ++result.visible;
      } else {
        ++result.hidden;
      }
      ++s;
    }

    const std::vector<GhostSpot> ghosts =
        imaging_.ghosts.enabled
            ? GhostSpotsAt(imaging_.ghosts, camera_index, camera.image_size, frame, ghost_seed_)
            : std::vector<GhostSpot>{};
    if (!result.dropped) {
      for (const GhostSpot& ghost : ghosts) {
        result.ghosts += camera.name;
        result.ghosts += ',';
        AppendInteger(result.ghosts, frame);
        result.ghosts += ',';
        AppendNumber(result.ghosts, ghost.centre_px.x());
        result.ghosts += ',';
        AppendNumber(result.ghosts, ghost.centre_px.y());
        result.ghosts += ',';
        AppendNumber(result.ghosts, ghost.radius_px);
        result.ghosts += '\n';
      }
    }
    if (frames_ == FrameOutput::kNone || result.dropped) return;

    SeededRandom noise = noise_.Fork(CameraFrameStream(camera_index, frame));
    RenderMarkerImage(camera, spheres, std::span<const bool>(sphere_visible.get(), spheres.size()),
                      imaging_.imaging, noise, result.image);
    DrawSpots(ghosts, imaging_.imaging, result.image);
    ApplyCameraThreshold(imaging_.imaging, result.image);
  }

 private:
  void AppendRowStart(std::string& line, const core::Camera& camera, std::int64_t frame,
                      std::size_t marker) const {
    line += camera.name;
    line += ',';
    AppendInteger(line, frame);
    line += ',';
    line += sequence_.marker_names[marker];
  }

  const core::Rig& rig_;
  const MarkerSequence& sequence_;
  const SequenceImaging& imaging_;
  FrameOutput frames_;
  SeededRandom noise_;
  SeededRandom drops_;
  std::uint64_t ghost_seed_;
  bool offsets_;
  SceneInstant shared_instant_;
};

}  // namespace

SequenceReport RenderMarkerSequence(const core::Rig& rig, const MarkerSequence& sequence,
                                    const SequenceImaging& imaging, std::uint64_t seed,
                                    const fs::path& folder, FrameOutput frames, int threads,
                                    const std::function<void(double)>& progress) {
  fs::create_directories(folder);
  SequenceReport report;
  const int camera_count = static_cast<int>(rig.cameras.size());

  io::AtomicFileStream truth_2d(folder / "truth_2d.csv");
  io::AtomicFileStream blobs(folder / "truth_blobs.csv");
  io::AtomicFileStream ghosts(folder / "truth_ghosts.csv");
  io::AtomicFileStream dropped(folder / "dropped_frames.csv");
  truth_2d.Stream() << "camera,frame,marker,u,v,visible\n";
  blobs.Stream() << "camera,frame,marker,centroid_u,centroid_v,diameter_px,state\n";
  ghosts.Stream() << "camera,frame,u,v,radius_px\n";
  dropped.Stream() << "camera,frame\n";

  std::optional<io::FrameRecordingWriter> recording;
  if (frames == FrameOutput::kPngImages) {
    for (const core::Camera& camera : rig.cameras) fs::create_directories(folder / "images" / camera.name);
  } else if (frames == FrameOutput::kRecording) {
    recording.emplace(folder / "frames.ocfr", RecordingHeader(rig, imaging.imaging.format));
  }

  SequenceRenderer renderer(rig, sequence, imaging, seed, frames);
  std::vector<CameraFrameResult> results(static_cast<std::size_t>(camera_count));
  for (int frame = 0; frame < sequence.frame_count; ++frame) {
    renderer.SampleFrame(frame);
    core::ParallelFor(camera_count, threads, [&](int c) {
      CameraFrameResult& result = results[static_cast<std::size_t>(c)];
      renderer.RenderCamera(c, frame, result);
      if (frames == FrameOutput::kPngImages && !result.dropped) {
        io::WritePng(result.image, folder / "images" / rig.cameras[static_cast<std::size_t>(c)].name /
                                       FrameFileName(frame, "png"));
      }
    });
    for (int c = 0; c < camera_count; ++c) {
      CameraFrameResult& result = results[static_cast<std::size_t>(c)];
      truth_2d.Stream() << result.truth_2d;
      blobs.Stream() << result.blobs;
      ghosts.Stream() << result.ghosts;
      report.visible_samples += result.visible;
      report.hidden_samples += result.hidden;
      if (result.dropped) {
        dropped.Stream() << rig.cameras[static_cast<std::size_t>(c)].name << ',' << frame << '\n';
        ++report.dropped_frames;
      } else if (frames != FrameOutput::kNone) {
        ++report.frames_written;
      }
      if (recording) {
        WriteRecord(*recording, c, frame,
                    ExposureTimestampNs(frame, sequence.rate_hz, rig.cameras[static_cast<std::size_t>(c)]),
                    result.dropped, result.image);
      }
    }
    if (progress) progress(static_cast<double>(frame + 1) / sequence.frame_count);
  }
  truth_2d.Commit();
  blobs.Commit();
  ghosts.Commit();
  dropped.Commit();
  report.files = {"truth_2d.csv", "truth_blobs.csv", "truth_ghosts.csv", "dropped_frames.csv"};
  if (recording) {
    recording->Close();
    report.files.push_back("frames.ocfr");
  } else if (frames == FrameOutput::kPngImages) {
    report.files.push_back("images");
  }
  return report;
}

}  // namespace opticap::synthetic::internal

#include "calibration_capture.h"

#include <optional>
#include <string>

#include "capture_files.h"
#include "marker_sequence.h"
#include "opticap/core/error.h"
#include "opticap/core/parallel_for.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/board_file.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/io/calibration_object_file.h"
#include "opticap/io/frame_recording.h"
#include "opticap/io/image_file.h"
#include "opticap/io/rig_file.h"
#include "opticap/synthetic/board_poses.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/lframe.h"
#include "opticap/synthetic/scene_file.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/wand.h"
#include "recording_output.h"

namespace opticap::synthetic::internal {
namespace {

namespace fs = std::filesystem;

// Streams of the scene's seed for the calibration objects.
constexpr std::uint64_t kBoardPoseStream = 11;
constexpr std::uint64_t kBoardNoiseStream = 12;
constexpr std::uint64_t kWandStream = 13;
constexpr std::uint64_t kWandImagingStream = 14;
constexpr std::uint64_t kLFrameImagingStream = 15;
constexpr std::uint64_t kFloorBoardNoiseStream = 16;

// The board at each of `world_from_board` in turn, one frame each, in
// `folder` (`relative` to the session): truth_corners.csv, board_poses.csv
// and the images or frames.ocfr. A camera delivers an image for a frame
// when it sees some of the board. Progress runs from progress_from to
// progress_to.
void CaptureBoardFrames(const Scene& scene, const core::Rig& rig, const std::vector<core::Rigid3>& world_from_boards,
                        std::uint64_t noise_stream, const CaptureOptions& options, int threads,
                        const fs::path& folder, const fs::path& relative, double progress_from, double progress_to,
                        CaptureReport& report) {
  const CalibrationSceneOptions& calibration = scene.calibration;
  const SeededRandom noise = SeededRandom(scene.seed).Fork(noise_stream);
  fs::create_directories(folder);

  io::AtomicFileStream corners(folder / "truth_corners.csv");
  io::AtomicFileStream poses(folder / "board_poses.csv");
  corners.Stream() << "camera,frame,tag,corner,u,v,visible\n";
  poses.Stream() << "frame,qw,qx,qy,qz,x,y,z\n";
  const int camera_count = static_cast<int>(rig.cameras.size());
  std::optional<io::FrameRecordingWriter> recording;
  if (options.frames == FrameOutput::kPngImages) {
    for (const core::Camera& camera : rig.cameras) fs::create_directories(folder / "images" / camera.name);
  } else if (options.frames == FrameOutput::kRecording) {
    recording.emplace(folder / "frames.ocfr",
                      RecordingHeader(rig, calibration.board_imaging.format));
  }

  struct CameraView {
    std::string rows;
    bool sees_board = false;
    core::Image image;
  };
  std::vector<CameraView> results(static_cast<std::size_t>(camera_count));
  for (std::size_t v = 0; v < world_from_boards.size(); ++v) {
    const core::Rigid3& world_from_board = world_from_boards[v];
    std::string pose_line;
    AppendInteger(pose_line, static_cast<std::int64_t>(v));
    const Eigen::Quaterniond& q = world_from_board.rotation;
    for (double value : {q.w(), q.x(), q.y(), q.z(), world_from_board.translation.x(),
                         world_from_board.translation.y(), world_from_board.translation.z()}) {
      pose_line += ',';
      AppendNumber(pose_line, value);
    }
    poses.Stream() << pose_line << '\n';

    core::ParallelFor(camera_count, threads, [&](int c) {
      const core::Camera& camera = rig.cameras[static_cast<std::size_t>(c)];
      CameraView& result = results[static_cast<std::size_t>(c)];
      result = CameraView{};
      for (const ProjectedCorner& corner : ProjectBoardCorners(camera, calibration.board, world_from_board)) {
        result.rows += camera.name;
        result.rows += ',';
        AppendInteger(result.rows, static_cast<std::int64_t>(v));
        result.rows += ',';
        AppendInteger(result.rows, corner.tag_id);
        result.rows += ',';
        AppendInteger(result.rows, corner.corner);
        result.rows += ',';
        if (std::isfinite(corner.uv_px.x()) && std::isfinite(corner.uv_px.y())) {
          AppendNumber(result.rows, corner.uv_px.x());
          result.rows += ',';
          AppendNumber(result.rows, corner.uv_px.y());
        } else {
          result.rows += ',';
        }
        result.rows += corner.visible ? ",1\n" : ",0\n";
        result.sees_board |= corner.visible;
      }
      if (options.frames == FrameOutput::kNone || !result.sees_board) return;
      SeededRandom random = noise.Fork((static_cast<std::uint64_t>(c) << 40) ^ v);
      RenderBoardImage(camera, calibration.board, world_from_board, calibration.board_imaging, random, result.image);
      if (options.frames == FrameOutput::kPngImages) {
        io::WritePng(result.image, folder / "images" / camera.name / FrameFileName(static_cast<std::int64_t>(v), "png"));
      }
    });
    for (int c = 0; c < camera_count; ++c) {
      CameraView& result = results[static_cast<std::size_t>(c)];
      corners.Stream() << result.rows;
      if (result.sees_board && options.frames != FrameOutput::kNone) ++report.frames_written;
      if (recording) {
        const core::Camera& camera = rig.cameras[static_cast<std::size_t>(c)];
        // A camera that does not see the board delivers an empty frame
        // (marked dropped) so that every camera has a record per view.
        WriteRecord(*recording, c, static_cast<std::int64_t>(v),
                    ExposureTimestampNs(static_cast<std::int64_t>(v), rig.frame_rate_hz, camera), !result.sees_board,
                    result.image);
      }
    }
    if (options.progress) {
      options.progress(progress_from + (progress_to - progress_from) * static_cast<double>(v + 1) /
                                           static_cast<double>(world_from_boards.size()));
    }
  }
  corners.Commit();
  poses.Commit();
  if (recording) recording->Close();
  for (const char* name : {"truth_corners.csv", "board_poses.csv"}) report.files.push_back(relative / name);
  report.files.push_back(relative / (recording ? "frames.ocfr" : "images"));
}

// board/: the board seen from many poses (board_poses.h).
void CaptureBoardViews(const Scene& scene, const core::Rig& rig, const CaptureOptions& options, int threads,
                       const fs::path& folder, CaptureReport& report) {
  const CalibrationSceneOptions& calibration = scene.calibration;
  SeededRandom pose_random = SeededRandom(scene.seed).Fork(kBoardPoseStream);
  std::vector<core::Rigid3> world_from_boards;
  for (const BoardView& view : GenerateBoardViews(rig, calibration.board, calibration.board_poses, pose_random)) {
    world_from_boards.push_back(view.world_from_board);
  }
  CaptureBoardFrames(scene, rig, world_from_boards, kBoardNoiseStream, options, threads, folder, "board", 0.0, 0.5,
                     report);
}

SequenceImaging CalibrationMarkerImaging(const Scene& scene) {
  SequenceImaging imaging;
  imaging.imaging = scene.imaging;
  imaging.marker_radius_m = 0.5 * scene.marker_diameter_m;
  imaging.visibility = scene.visibility;
  imaging.visibility.body_occlusion = false;  // nobody in the volume
  imaging.ghosts = scene.ghosts;
  imaging.dropped_frame_probability = scene.dropped_frame_probability;
  return imaging;
}

// A fixed set of markers replayed as a sequence (the wand's trajectory, or
// the L-frame standing still).
MarkerSequence SequenceOf(const core::MarkerTrajectories& trajectories) {
  MarkerSequence sequence;
  sequence.marker_names = trajectories.Names();
  sequence.frame_count = trajectories.FrameCount();
  sequence.rate_hz = trajectories.RateHz();
  sequence.sample = [&trajectories](double frame_position, SceneInstant& instant) {
    const int last = trajectories.FrameCount() - 1;
    const double clamped = std::clamp(frame_position, 0.0, static_cast<double>(last));
    const int before = std::min(static_cast<int>(std::floor(clamped)), last);
    const int after = std::min(before + 1, last);
    const double fraction = clamped - before;
    const int markers = trajectories.MarkerCount();
    instant.markers_in_world.resize(static_cast<std::size_t>(markers));
    instant.present.assign(static_cast<std::size_t>(markers), 1);
    instant.capsules.clear();
    for (int m = 0; m < markers; ++m) {
      instant.markers_in_world[static_cast<std::size_t>(m)] =
          (1.0 - fraction) * trajectories.At(before, m).p_in_world + fraction * trajectories.At(after, m).p_in_world;
    }
  };
  return sequence;
}

void CaptureMarkers(const Scene& scene, const core::Rig& rig, const core::MarkerTrajectories& truth,
                    std::uint64_t imaging_stream, const CaptureOptions& options, int threads,
                    const fs::path& folder, const fs::path& relative, CaptureReport& report) {
  fs::create_directories(folder);
  io::WriteC3d(io::C3dFromTrajectories(truth, "mm"), folder / "truth.c3d");
  report.files.push_back(relative / "truth.c3d");
  const MarkerSequence sequence = SequenceOf(truth);
  const SequenceReport rendered = RenderMarkerSequence(
      rig, sequence, CalibrationMarkerImaging(scene), SeededRandom(scene.seed).Fork(imaging_stream).NextU64(),
      folder, options.frames, threads, {});
  report.frames_written += rendered.frames_written;
  report.dropped_frames += rendered.dropped_frames;
  report.visible_samples += rendered.visible_samples;
  report.hidden_samples += rendered.hidden_samples;
  for (const fs::path& file : rendered.files) report.files.push_back(relative / file);
}

core::MarkerTrajectories StaticTrajectories(const LFrame& lframe, int frame_count, double rate_hz) {
  core::MarkerTrajectories trajectories(lframe.marker_names, frame_count, rate_hz);
  for (int f = 0; f < frame_count; ++f) {
    for (std::size_t m = 0; m < lframe.marker_names.size(); ++m) {
      core::MarkerSample& sample = trajectories.At(f, static_cast<int>(m));
      sample.p_in_world = lframe.p_in_world[m];
      sample.state = core::SampleState::kMeasured;
    }
  }
  return trajectories;
}

}  // namespace

CaptureReport SynthesizeCalibrationCapture(const Scene& scene, const CaptureOptions& options, int threads) {
  const CalibrationSceneOptions& calibration = scene.calibration;
  const core::Rig rig = SceneRig(scene);

  CaptureReport report;
  report.camera_count = static_cast<int>(rig.cameras.size());
  io::WriteRigFile(rig, options.out_dir / "rig.toml");
  WriteSceneFile(scene, options.out_dir / "scene.toml");
  io::WriteBoardFile(calibration.board, options.out_dir / "board.toml");
  report.files = {"rig.toml", "scene.toml", "board.toml"};

  CaptureBoardViews(scene, rig, options, threads, options.out_dir / "board", report);

  const Wand wand = calibration.wand_marker_count == 5 ? MakeWand5() : MakeWand3();
  WandWaveOptions wave = calibration.wand_wave;
  if (options.frame_count) wave.frame_count = *options.frame_count;
  wave.rate_hz = rig.frame_rate_hz;
  wave.volume = scene.rig.volume;
  SeededRandom wand_random = SeededRandom(scene.seed).Fork(kWandStream);
  const core::MarkerTrajectories wand_truth = WaveWand(wand, wave, wand_random);
  io::WriteWandFile(wand, options.out_dir / "wand.toml");
  report.files.push_back("wand.toml");
  CaptureMarkers(scene, rig, wand_truth, kWandImagingStream, options, threads, options.out_dir / "wand", "wand", report);
  if (options.progress) options.progress(0.9);

  const LFrame lframe = MakeLFrame(calibration.lframe_marker_count);
  // The L-frame lies at the world's origin, axes along the world's: its
  // markers' places in the world are their places in its own frame.
  io::WriteLFrameFile(core::CalibrationLFrame{lframe.marker_names, lframe.p_in_world}, options.out_dir / "lframe.toml");
  report.files.push_back("lframe.toml");
  const core::MarkerTrajectories lframe_truth =
      StaticTrajectories(lframe, calibration.lframe_frame_count, rig.frame_rate_hz);
  CaptureMarkers(scene, rig, lframe_truth, kLFrameImagingStream, options, threads, options.out_dir / "lframe", "lframe",
                 report);
  if (calibration.floor_board) {
    // floorboard/: the board lying flat on the floor, printed face up, its
    // board frame the world's (frame 0).
    CaptureBoardFrames(scene, rig, {core::Rigid3::Identity()}, kFloorBoardNoiseStream, options, threads,
                       options.out_dir / "floorboard", "floorboard", 0.95, 1.0, report);
  }
  if (options.progress) options.progress(1.0);
  report.frame_count = wand_truth.FrameCount();
  report.marker_count = wand_truth.MarkerCount();
  return report;
}

}  // namespace opticap::synthetic::internal

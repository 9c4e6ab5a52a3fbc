#include "opticap/calib/session_calibration.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>
#include <unistd.h>

#include "opticap/calib/session_layout.h"
#include "opticap/core/error.h"
#include "opticap/core/parallel_for.h"
#include "opticap/detect/detect_capture.h"
#include "opticap/io/board_file.h"
#include "opticap/io/calibration_object_file.h"
#include "opticap/io/frame_recording.h"
#include "opticap/io/image_file.h"
#include "opticap/io/observation_recording.h"

namespace opticap::calib {
namespace {

namespace fs = std::filesystem;

void Report(const SessionCalibrationOptions& options, std::string_view stage, double fraction) {
  if (options.progress) options.progress(stage, std::clamp(fraction, 0.0, 1.0));
}

// An error about one camera: "<camera>: <what>".
[[noreturn]] void FailCamera(const std::string& camera, const std::string& problem) {
  throw core::Error(camera + ": " + problem);
}

// One camera of the session with its board views.
struct SessionCamera {
  SessionCameraReport report;
  std::vector<BoardView> views;
};

BoardView ViewOf(std::int64_t frame, std::string source, const std::vector<core::BoardCorner>& corners,
                 const std::vector<detect::DetectedCorner>& found) {
  BoardView view;
  view.frame = frame;
  view.source = std::move(source);
  for (const detect::DetectedCorner& corner : found) {
    view.corner_index.push_back(corner.index);
    view.p_in_board.push_back(corners[static_cast<std::size_t>(corner.index)].p_in_board);
    view.position_px.push_back(corner.position_px);
  }
  return view;
}

// The images of the board part, detected camera by camera: board/images/<camera>/*
// (or floorboard/images/<camera>/*, progress reported as `stage`).
std::vector<SessionCamera> DetectBoardImages(const fs::path& images_dir, const core::CalibrationBoard& board,
                                             const SessionCalibrationOptions& options,
                                             std::string_view stage = "board") {
  const std::vector<CameraImages> listed = ListCameraImages(images_dir);
  const std::vector<core::BoardCorner> corners = board.Corners();
  std::vector<SessionCamera> cameras(listed.size());
  struct Job {
    std::size_t camera;
    std::size_t image;
  };
  std::vector<Job> jobs;
  for (std::size_t c = 0; c < listed.size(); ++c) {
    cameras[c].report.name = listed[c].camera;
    cameras[c].views.resize(listed[c].frames.size());
    for (std::size_t i = 0; i < listed[c].frames.size(); ++i) jobs.push_back({c, i});
  }
  std::vector<core::ImageSize> sizes(jobs.size());
  std::atomic<int> done{0};
  core::ParallelFor(static_cast<int>(jobs.size()), core::ThreadCount(options.threads), [&](int j) {
    const Job& job = jobs[static_cast<std::size_t>(j)];
    const CameraImages::Frame& frame = listed[job.camera].frames[job.image];
    const core::Image image = io::ReadGreyImageFile(frame.path);
    sizes[static_cast<std::size_t>(j)] = image.Size();
    cameras[job.camera].views[job.image] = ViewOf(frame.frame, frame.path.string(), corners,
                                                  detect::DetectBoardCorners(image, board, options.board_detection));
    Report(options, stage, static_cast<double>(++done) / static_cast<double>(jobs.size()));
  });
  // One image size per camera: the intrinsics are those of one sensor mode.
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    SessionCamera& camera = cameras[jobs[j].camera];
    const fs::path& path = listed[jobs[j].camera].frames[jobs[j].image].path;
    if (camera.report.image_size == core::ImageSize{}) {
      camera.report.image_size = sizes[j];
    } else if (sizes[j] != camera.report.image_size) {
      throw core::FileError(path, "is " + std::to_string(sizes[j].width_px) + " x " +
                                      std::to_string(sizes[j].height_px) + " px, but " + camera.report.name +
                                      "'s first board image is " + std::to_string(camera.report.image_size.width_px) +
                                      " x " + std::to_string(camera.report.image_size.height_px) +
                                      ": one camera's images must have one size");
    }
  }
  return cameras;
}

// The board part as one frame recording: board/frames.ocfr (or floorboard/frames.ocfr).
std::vector<SessionCamera> DetectBoardRecording(const fs::path& path, const core::CalibrationBoard& board,
                                                const SessionCalibrationOptions& options) {
  io::FrameRecordingReader reader(path);
  const std::vector<core::BoardCorner> corners = board.Corners();
  std::vector<SessionCamera> cameras;
  for (const io::FrameRecordingCamera& camera : reader.Header().cameras) {
    SessionCamera session_camera;
    session_camera.report.name = camera.name;
    session_camera.report.image_size = camera.image_size;
    cameras.push_back(std::move(session_camera));
  }
  // Records are read in batches and each batch detected over threads: a
  // whole session's frames would not fit in memory.
  const int threads = core::ThreadCount(options.threads);
  const std::size_t batch_size = static_cast<std::size_t>(4 * threads);
  std::vector<io::FrameRecord> batch;
  std::vector<BoardView> views;
  bool more = true;
  while (more) {
    batch.clear();
    io::FrameRecord record;
    while (batch.size() < batch_size && (more = reader.Next(record))) {
      if (!record.dropped) batch.push_back(std::move(record));
      record = io::FrameRecord{};
    }
    views.assign(batch.size(), BoardView{});
    core::ParallelFor(static_cast<int>(batch.size()), threads, [&](int i) {
      const io::FrameRecord& frame = batch[static_cast<std::size_t>(i)];
      views[static_cast<std::size_t>(i)] =
          ViewOf(frame.frame_index,
                 path.string() + " record of " + cameras[static_cast<std::size_t>(frame.camera_index)].report.name +
                     " frame " + std::to_string(frame.frame_index),
                 corners, detect::DetectBoardCorners(frame.image, board, options.board_detection));
    });
    for (std::size_t i = 0; i < batch.size(); ++i) {
      cameras[static_cast<std::size_t>(batch[i].camera_index)].views.push_back(std::move(views[i]));
    }
  }
  return cameras;
}

// Views with no corner are no views; count what is left.
void CountBoardViews(std::vector<SessionCamera>& cameras) {
  for (SessionCamera& camera : cameras) {
    camera.report.board_images = static_cast<int>(camera.views.size());
    std::erase_if(camera.views, [](const BoardView& view) { return view.CornerCount() == 0; });
    camera.report.board_views = static_cast<int>(camera.views.size());
    camera.report.board_corners = 0;
    for (const BoardView& view : camera.views) camera.report.board_corners += view.CornerCount();
  }
}

// The centroids of a marker part (wand/ or lframe/): its obs.ocob, or its
// images or frames.ocfr detected now.
struct MarkerPart {
  std::vector<io::ObservationRecordingCamera> cameras;
  std::vector<core::CameraFrame> frames;  // frame.camera indexes `cameras`
};

MarkerPart ReadMarkerPart(const fs::path& folder, const SessionCalibrationOptions& options, std::string_view stage) {
  fs::path recording = folder / "obs.ocob";
  fs::path temporary;
  if (!fs::exists(recording)) {
    temporary = fs::temp_directory_path() /
                ("opticap_calibrate_" + std::to_string(::getpid()) + "_" + folder.filename().string() + ".ocob");
    detect::DetectCaptureOptions detect_options;
    detect_options.input = folder;
    detect_options.output = temporary;
    detect_options.blobs = options.blob_detection;
    detect_options.threads = options.threads;
    detect_options.progress = [&options, stage](double fraction) { Report(options, stage, 0.8 * fraction); };
    detect::DetectCapture(detect_options);
    recording = temporary;
  }
  MarkerPart part;
  try {
    io::ObservationRecordingReader reader(recording);
    part.cameras = reader.Header().cameras;
    core::CameraFrame frame;
    while (reader.Next(frame)) part.frames.push_back(frame);
  } catch (...) {
    if (!temporary.empty()) fs::remove(temporary);
    throw;
  }
  if (!temporary.empty()) fs::remove(temporary);
  return part;
}

// The part's frames with their cameras renumbered to the rig's ids (by
// name). A camera of the part the rig does not have is an error.
std::vector<core::CameraFrame> FramesInRig(const MarkerPart& part, const std::vector<core::Camera>& cameras,
                                           const fs::path& folder) {
  std::vector<core::CameraId> id_of(part.cameras.size());
  for (std::size_t c = 0; c < part.cameras.size(); ++c) {
    const auto found = std::find_if(cameras.begin(), cameras.end(),
                                    [&](const core::Camera& camera) { return camera.name == part.cameras[c].name; });
    if (found == cameras.end()) {
      throw core::FileError(folder, "camera " + part.cameras[c].name +
                                        " has no intrinsics (no board images of it, and none given with --intrinsics)");
    }
    if (part.cameras[c].image_size != core::ImageSize{} && part.cameras[c].image_size != found->image_size) {
      throw core::FileError(folder, part.cameras[c].name + "'s frames are " +
                                        std::to_string(part.cameras[c].image_size.width_px) + " x " +
                                        std::to_string(part.cameras[c].image_size.height_px) +
                                        " px, its intrinsics are for " + std::to_string(found->image_size.width_px) +
                                        " x " + std::to_string(found->image_size.height_px));
    }
    id_of[c] = found->id;
  }
  std::vector<core::CameraFrame> frames = part.frames;
  for (core::CameraFrame& frame : frames) frame.camera = id_of[static_cast<std::size_t>(frame.camera.value())];
  return frames;
}

// The floor board's views (floorboard/) per camera of the rig (by name),
// each camera's images checked to have its intrinsics' size.
std::vector<std::vector<BoardView>> FloorBoardViews(std::vector<SessionCamera> found,
                                                    const std::vector<core::Camera>& cameras,
                                                    const fs::path& folder) {
  std::vector<std::vector<BoardView>> views(cameras.size());
  for (SessionCamera& camera : found) {
    const auto in_rig = std::find_if(cameras.begin(), cameras.end(),
                                     [&](const core::Camera& c) { return c.name == camera.report.name; });
    if (in_rig == cameras.end()) {
      throw core::FileError(folder, "camera " + camera.report.name + " is not one of the calibrated cameras");
    }
    if (camera.report.image_size != core::ImageSize{} && camera.report.image_size != in_rig->image_size) {
      throw core::FileError(folder, camera.report.name + "'s images are " +
                                        std::to_string(camera.report.image_size.width_px) + " x " +
                                        std::to_string(camera.report.image_size.height_px) +
                                        " px, its intrinsics are for " + std::to_string(in_rig->image_size.width_px) +
                                        " x " + std::to_string(in_rig->image_size.height_px));
    }
    views[static_cast<std::size_t>(in_rig - cameras.begin())] = std::move(camera.views);
  }
  return views;
}

core::Camera CameraWithIntrinsics(const std::string& name, core::CameraId id, core::ImageSize size,
                                  const core::Intrinsics& intrinsics, const core::Distortion& distortion) {
  core::Camera camera;
  camera.id = id;
  camera.name = name;
  camera.image_size = size;
  camera.intrinsics = intrinsics;
  camera.distortion = distortion;
  return camera;
}

// The board calibration's estimate as a prior for the wand's adjustment.
IntrinsicPrior IntrinsicPriorOf(const std::string& camera, const IntrinsicCalibrationReport& intrinsics) {
  IntrinsicPrior prior;
  prior.camera = camera;
  prior.names = intrinsics.parameter_names;
  prior.covariance = intrinsics.covariance;
  prior.pixel_sigma_px = intrinsics.residual_sigma_px;
  const core::Intrinsics& k = intrinsics.intrinsics;
  const core::Distortion& d = intrinsics.distortion;
  const std::map<std::string, double> values = {{"fx", k.fx_px}, {"fy", k.fy_px}, {"cx", k.cx_px}, {"cy", k.cy_px},
                                                {"k1", d.k1},    {"k2", d.k2},    {"p1", d.p1},    {"p2", d.p2},
                                                {"k3", d.k3},    {"k4", d.k4},    {"k5", d.k5},    {"k6", d.k6}};
  prior.mean.resize(static_cast<Eigen::Index>(prior.names.size()));
  for (std::size_t p = 0; p < prior.names.size(); ++p) prior.mean[static_cast<Eigen::Index>(p)] = values.at(prior.names[p]);
  return prior;
}

// The corners of the views the intrinsic calibration used, each against
// its reprojection through that view's pose, outliers left out.
CameraResiduals BoardResiduals(const core::Camera& camera, const std::vector<BoardView>& views,
                               const IntrinsicCalibrationReport& intrinsics) {
  CameraResiduals residuals;
  residuals.camera = camera.name;
  residuals.image_size = camera.image_size;
  for (std::size_t v = 0; v < views.size() && v < intrinsics.views.size(); ++v) {
    const IntrinsicViewResult& result = intrinsics.views[v];
    if (!result.used) continue;
    const std::set<int> outliers(result.outliers.begin(), result.outliers.end());
    for (int i = 0; i < views[v].CornerCount(); ++i) {
      if (outliers.count(i) != 0) continue;
      const Eigen::Vector3d p_in_cam = result.cam_from_board * views[v].p_in_board[static_cast<std::size_t>(i)];
      if (p_in_cam.z() <= 0.0) continue;
      const Eigen::Vector2d& observed = views[v].position_px[static_cast<std::size_t>(i)];
      residuals.position_px.push_back(observed);
      residuals.residual_px.push_back(observed - camera.PixelFromCamera(p_in_cam));
    }
  }
  return residuals;
}

struct PoseSigma {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d orientation_deg = Eigen::Vector3d::Zero();
};

// 1 sigma along the world's axes from the wand calibration's covariance,
// whose rotation tangent is in the camera's frame and whose centre is in
// the rig's (wand_calibration.h): each block turned into the world's axes.
// The gauge camera's covariance is zero: its sigmas are relative to itself.
PoseSigma PoseSigmaInWorld(const Eigen::Matrix<double, 6, 6>& covariance, const core::Rigid3& cam_from_world,
                           const core::Rigid3& rig_from_world) {
  PoseSigma sigma;
  if (!covariance.allFinite()) {
    sigma.position_mm.setConstant(std::nan(""));
    sigma.orientation_deg.setConstant(std::nan(""));
    return sigma;
  }
  const Eigen::Matrix3d world_from_cam = cam_from_world.RotationMatrix().transpose();
  const Eigen::Matrix3d world_from_rig = rig_from_world.RotationMatrix().transpose();
  const Eigen::Matrix3d orientation = world_from_cam * covariance.topLeftCorner<3, 3>() * world_from_cam.transpose();
  const Eigen::Matrix3d position = world_from_rig * covariance.bottomRightCorner<3, 3>() * world_from_rig.transpose();
  for (int axis = 0; axis < 3; ++axis) {
    sigma.orientation_deg[axis] = std::sqrt(std::max(0.0, orientation(axis, axis))) * 180.0 / M_PI;
    sigma.position_mm[axis] = 1e3 * std::sqrt(std::max(0.0, position(axis, axis)));
  }
  return sigma;
}

}  // namespace

void SessionCalibrationOptions::Check() const {
  if (from.empty()) throw core::Error("calibration: no session folder given");
  if (intrinsics_only && intrinsics) {
    throw core::Error("calibration: --intrinsics-only calibrates intrinsics; it cannot take them from a rig too");
  }
  if (threads < 0) throw core::Error("calibration: threads must not be negative");
  board_detection.Check();
  blob_detection.Check();
  intrinsic.Check();
  wand.Check();
  board_extrinsics.Check();
  floor.Check();
  floor_board.Check();
}

SessionCalibrationReport CalibrateSession(const SessionCalibrationOptions& options) {
  options.Check();
  const fs::path& from = options.from;
  if (!fs::is_directory(from)) throw core::FileError(from, "is not a folder (a calibration session folder)");

  // Board views.
  std::vector<SessionCamera> cameras;
  const bool has_board_part = fs::exists(from / "board" / "images") || fs::exists(from / "board" / "frames.ocfr");
  if (has_board_part) {
    const core::CalibrationBoard board = io::ReadBoardFile(from / "board.toml");
    cameras = fs::exists(from / "board" / "images") ? DetectBoardImages(from / "board" / "images", board, options)
                                                    : DetectBoardRecording(from / "board" / "frames.ocfr", board, options);
    CountBoardViews(cameras);
  }

  SessionCalibrationReport report;
  // Intrinsics: given, or from each camera's board views.
  std::vector<core::Camera> rig_cameras;
  if (options.intrinsics) {
    for (const core::Camera& given : options.intrinsics->cameras) {
      const core::CameraId id(static_cast<std::int32_t>(rig_cameras.size()));
      rig_cameras.push_back(CameraWithIntrinsics(given.name, id, given.image_size, given.intrinsics, given.distortion));
      SessionCameraReport camera_report;
      camera_report.name = given.name;
      camera_report.image_size = given.image_size;
      for (const SessionCamera& camera : cameras) {
        if (camera.report.name == given.name) camera_report = camera.report;
      }
      report.cameras.push_back(camera_report);
    }
  } else {
    if (cameras.empty()) {
      throw core::FileError(from, "has no board images (board/images/<camera>/ or board/frames.ocfr) to calibrate "
                                  "intrinsics from; give them with --intrinsics RIG.toml");
    }
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      SessionCamera& camera = cameras[c];
      Report(options, "intrinsics", static_cast<double>(c) / static_cast<double>(cameras.size()));
      try {
        camera.report.intrinsics = CalibrateIntrinsics(camera.report.image_size, camera.views, options.intrinsic);
        for (const BoardView& view : camera.views) {
          camera.report.view_sources.push_back(view.source);
          camera.report.view_frames.push_back(view.frame);
        }
      } catch (const core::Error& error) {
        FailCamera(camera.report.name, error.what());
      }
      for (const std::string& warning : camera.report.intrinsics->warnings) {
        report.warnings.push_back(camera.report.name + ": " + warning);
      }
      const core::CameraId id(static_cast<std::int32_t>(c));
      rig_cameras.push_back(CameraWithIntrinsics(camera.report.name, id, camera.report.image_size,
                                                 camera.report.intrinsics->intrinsics,
                                                 camera.report.intrinsics->distortion));
      report.board_residuals.push_back(BoardResiduals(rig_cameras.back(), camera.views, *camera.report.intrinsics));
      report.cameras.push_back(camera.report);
    }
    Report(options, "intrinsics", 1.0);
  }
  for (std::size_t c = 0; c < rig_cameras.size(); ++c) {
    const SessionCameraReport& camera_report = report.cameras[c];
    if (camera_report.intrinsics) {
      core::CameraCalibrationQuality quality;
      quality.image_rms_px = camera_report.intrinsics->rms_px;
      quality.observations = camera_report.intrinsics->corners_used;
      quality.coverage = camera_report.intrinsics->grid_coverage;
      rig_cameras[c].calibration = quality;
    }
  }

  report.rig.frame_rate_hz = 0.0;
  if (options.intrinsics_only) {
    report.rig.cameras = rig_cameras;
    report.warnings.push_back("intrinsics only: the rig has no extrinsics (every camera at the world origin)");
    return report;
  }

  // Extrinsics: from the wand when the session has one (its scale is the
  // wand's), else from the boards seen by several cameras at once.
  std::vector<IntrinsicPrior> priors;
  if (!options.intrinsics && options.refine_intrinsics_with_wand) {
    for (const SessionCameraReport& camera : report.cameras) priors.push_back(IntrinsicPriorOf(camera.name, *camera.intrinsics));
  }
  // Per camera (by name) what its extrinsic calibration measured.
  struct PoseQuality {
    std::string name;
    double image_rms_px = 0.0;
    double world_rms_mm = 0.0;
    std::int64_t observations = 0;
    Eigen::Matrix<double, 6, 6> covariance;
  };
  std::vector<PoseQuality> pose_quality;
  std::vector<core::Camera> calibrated;  // cam_from_world: cam_from_rig
  std::string gauge_camera;
  const fs::path wand_dir = from / "wand";
  if (fs::is_directory(wand_dir)) {
    const core::CalibrationWand wand = io::ReadWandFile(from / "wand.toml");
    const MarkerPart wand_part = ReadMarkerPart(wand_dir, options, "wand");
    for (const io::ObservationRecordingCamera& camera : wand_part.cameras) {
      if (camera.frame_rate_hz > 0.0) report.rig.frame_rate_hz = camera.frame_rate_hz;
    }
    const std::vector<core::CameraFrame> wand_frames = FramesInRig(wand_part, rig_cameras, wand_dir);
    Report(options, "wand", 0.8);
    WandCalibrationOptions wand_options = options.wand;
    if (!priors.empty()) {
      wand_options.refine_intrinsics = true;
      wand_options.intrinsic_priors = priors;
    }
    report.wand = CalibrateWithWand(rig_cameras, wand, wand_frames, wand_options);
    Report(options, "wand", 1.0);
    calibrated = CamerasInRig(*report.wand);
    gauge_camera = report.wand->gauge_camera;
    for (const WandCameraCalibration& camera : report.wand->cameras) {
      pose_quality.push_back({camera.name, camera.image_rms_px, camera.world_rms_mm,
                              static_cast<std::int64_t>(camera.wand_frames_used) * wand.MarkerCount(),
                              camera.covariance});
    }
  } else if (!cameras.empty()) {
    std::vector<std::vector<BoardView>> views;
    for (const core::Camera& camera : rig_cameras) {
      const auto found = std::find_if(cameras.begin(), cameras.end(),
                                      [&](const SessionCamera& c) { return c.report.name == camera.name; });
      views.push_back(found != cameras.end() ? found->views : std::vector<BoardView>{});
    }
    Report(options, "extrinsics", 0.0);
    BoardExtrinsicsOptions board_options = options.board_extrinsics;
    if (!priors.empty()) {
      board_options.refine_intrinsics = true;
      board_options.intrinsic_priors = priors;
    }
    report.board_extrinsics = CalibrateBoardExtrinsics(rig_cameras, views, board_options);
    Report(options, "extrinsics", 1.0);
    calibrated = CamerasInRig(*report.board_extrinsics);
    gauge_camera = report.board_extrinsics->gauge_camera;
    for (const BoardExtrinsicsCamera& camera : report.board_extrinsics->cameras) {
      pose_quality.push_back({camera.name, camera.image_rms_px, std::nan(""),
                              static_cast<std::int64_t>(camera.corners_used), camera.covariance});
    }
  } else {
    throw core::FileError(from, "has no wand/ part and no board images: extrinsics come from a wand wave or from "
                                "boards seen by several cameras at once (or use --intrinsics-only)");
  }
  for (core::Camera& camera : calibrated) {
    // The reports order cameras by name; the rig keeps the session's order.
    const auto original = std::find_if(rig_cameras.begin(), rig_cameras.end(),
                                       [&](const core::Camera& c) { return c.name == camera.name; });
    camera.id = original->id;
    camera.calibration = original->calibration;
  }
  std::sort(calibrated.begin(), calibrated.end(),
            [](const core::Camera& a, const core::Camera& b) { return a.id.value() < b.id.value(); });

  // The world frame: from a board lying on the floor (floorboard/), else
  // from the L-frame.
  const fs::path lframe_dir = from / "lframe";
  const fs::path floorboard_dir = from / "floorboard";
  core::Rigid3 rig_from_world = core::Rigid3::Identity();
  if (fs::exists(floorboard_dir / "images") || fs::exists(floorboard_dir / "frames.ocfr")) {
    const core::CalibrationBoard board = io::ReadBoardFile(from / "board.toml");
    std::vector<SessionCamera> found =
        fs::exists(floorboard_dir / "images") ? DetectBoardImages(floorboard_dir / "images", board, options, "floor")
                                              : DetectBoardRecording(floorboard_dir / "frames.ocfr", board, options);
    CountBoardViews(found);
    const std::vector<std::vector<BoardView>> views = FloorBoardViews(std::move(found), calibrated, floorboard_dir);
    report.floor_board = CalibrateFloorFromBoard(calibrated, board, views, options.floor_board);
    rig_from_world = report.floor_board->board_from_rig.Inverse();
    if (fs::is_directory(lframe_dir)) {
      report.warnings.push_back("the world frame is the floor board's (floorboard/); the L-frame (lframe/) was not used");
    }
    Report(options, "floor", 1.0);
  } else if (fs::is_directory(lframe_dir)) {
    const core::CalibrationLFrame lframe = io::ReadLFrameFile(from / "lframe.toml");
    const MarkerPart lframe_part = ReadMarkerPart(lframe_dir, options, "floor");
    const std::vector<core::CameraFrame> lframe_frames = FramesInRig(lframe_part, calibrated, lframe_dir);
    report.floor = CalibrateFloor(calibrated, lframe, lframe_frames, options.floor);
    rig_from_world = report.floor->lframe_from_rig.Inverse();
    Report(options, "floor", 1.0);
  } else {
    report.warnings.push_back("no floorboard/ or lframe/ part: the world frame is " + gauge_camera +
                              "'s camera frame, not the floor");
  }
  for (core::Camera& camera : calibrated) camera.cam_from_world = camera.cam_from_world * rig_from_world;
  for (const PoseQuality& pose : pose_quality) {
    const auto camera = std::find_if(calibrated.begin(), calibrated.end(),
                                     [&](const core::Camera& c) { return c.name == pose.name; });
    core::CameraCalibrationQuality quality = camera->calibration.value_or(core::CameraCalibrationQuality{});
    quality.image_rms_px = pose.image_rms_px;
    // Boards give no world RMS of their own: their corners' rays meet
    // only the board, which the adjustment solved for.
    quality.world_rms_mm = std::isfinite(pose.world_rms_mm) ? pose.world_rms_mm : 0.0;
    quality.observations = pose.observations;
    const PoseSigma sigma = PoseSigmaInWorld(pose.covariance, camera->cam_from_world, rig_from_world);
    quality.position_sigma_mm = sigma.position_mm;
    quality.orientation_sigma_deg = sigma.orientation_deg;
    camera->calibration = quality;
  }
  report.rig.cameras = std::move(calibrated);
  report.rig.Check();
  return report;
}

}  // namespace opticap::calib

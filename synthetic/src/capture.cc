#include "opticap/synthetic/capture.h"

#include <cmath>
#include <memory>
#include <string>

#include "calibration_capture.h"
#include "capture_files.h"
#include "marker_sequence.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/parallel_for.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_writer.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/io/rig_file.h"
#include "opticap/synthetic/bvh_motion_binding.h"
#include "opticap/synthetic/scene_file.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::synthetic {
namespace {

namespace fs = std::filesystem;

// A pose between two frames of a motion: rotations slerped, translations
// interpolated linearly; clamped to the first and last frame.
core::Pose InterpolatePose(const core::Motion& motion, double frame_position) {
  const int last = motion.FrameCount() - 1;
  if (!(frame_position > 0.0)) return motion.frames.front();
  if (frame_position >= last) return motion.frames.back();
  const int before = static_cast<int>(std::floor(frame_position));
  const double fraction = frame_position - before;
  const core::Pose& a = motion.frames[static_cast<std::size_t>(before)];
  if (fraction == 0.0) return a;
  const core::Pose& b = motion.frames[static_cast<std::size_t>(before + 1)];
  core::Pose pose = a;
  for (std::size_t j = 0; j < pose.local_rotations.size(); ++j) {
    pose.local_rotations[j] = a.local_rotations[j].slerp(fraction, b.local_rotations[j]);
    pose.local_translations[j] = (1.0 - fraction) * a.local_translations[j] + fraction * b.local_translations[j];
  }
  return pose;
}

void FillFromPose(const Subject& subject, const core::Pose& pose, internal::SceneInstant& instant) {
  PosedSubject posed = PoseSubject(subject, pose);
  instant.markers_in_world = std::move(posed.markers_in_world);
  instant.present.assign(instant.markers_in_world.size(), 1);
  instant.capsules = std::move(posed.capsules_in_world);
}

std::vector<std::string> MarkerNames(const Subject& subject) {
  std::vector<std::string> names;
  for (const core::MarkerAttachment& marker : subject.marker_set.markers) names.push_back(marker.name);
  return names;
}

// truth_joints.csv: frame,joint,x,y,z, world joint positions in mm (Z up).
void WriteJointPositionsCsv(const core::Skeleton& skeleton, const core::Motion& motion, const fs::path& path) {
  io::WriteFileAtomically(path, [&](std::ostream& out) {
    out << "frame,joint,x,y,z\n";
    std::string line;
    core::WorldPose world;
    for (int frame = 0; frame < motion.FrameCount(); ++frame) {
      core::ForwardKinematics(skeleton, motion.frames[static_cast<std::size_t>(frame)], world);
      for (int j = 0; j < skeleton.JointCount(); ++j) {
        line.clear();
        internal::AppendInteger(line, frame);
        line += ',';
        line += skeleton.joint(j).name;
        for (int axis = 0; axis < 3; ++axis) {
          line += ',';
          internal::AppendNumber(line, world.joint_in_world[static_cast<std::size_t>(j)][axis] * 1000.0);
        }
        line += '\n';
        out << line;
      }
    }
  });
}

// What a subject scene moves: the true markers per frame, and the instant
// the cameras see at any (fractional) frame.
// The sequence's sampler shares the subject, motion and trajectories it
// reads, so a take can be moved.
struct SubjectTake {
  std::shared_ptr<const Subject> subject;           // null for C3D replays
  std::shared_ptr<const core::Motion> motion;       // skeletal scenes
  std::shared_ptr<const core::MarkerTrajectories> truth;  // per frame, metres
  std::optional<io::C3dFile> replayed;              // the C3D file replayed, for exact truth
  internal::MarkerSequence sequence;
};

SubjectTake ProceduralTake(const Scene& scene, int frame_count) {
  SubjectTake take;
  auto subject = std::make_shared<const Subject>(MakeCmu41Subject(scene.subject));
  ProceduralMotionOptions options = scene.motion.procedural;
  options.frame_count = frame_count;
  options.rate_hz = scene.rig.frame_rate_hz;
  options.Check();
  take.subject = subject;
  take.motion = std::make_shared<const core::Motion>(MakeProceduralMotion(*subject, options));
  take.truth = std::make_shared<const core::MarkerTrajectories>(MarkerTrajectoriesFromMotion(*subject, *take.motion));
  take.sequence.marker_names = MarkerNames(*subject);
  take.sequence.frame_count = frame_count;
  take.sequence.rate_hz = options.rate_hz;
  take.sequence.sample = [subject, options](double frame_position, internal::SceneInstant& instant) {
    FillFromPose(*subject, ProceduralPoseAt(*subject, options, frame_position / options.rate_hz), instant);
  };
  return take;
}

SubjectTake BvhTake(const Scene& scene, std::optional<int> frame_limit) {
  SubjectTake take;
  auto subject = std::make_shared<const Subject>(MakeCmu41Subject(scene.subject));
  const io::BvhFile bvh = io::ReadBvh(scene.motion.file);
  core::Motion bound = MotionForSubject(*subject, bvh, scene.motion.file, scene.motion.bvh_metres_per_unit);
  if (bound.FrameCount() == 0) throw core::FileError(scene.motion.file, "has no frames");
  if (frame_limit && *frame_limit < bound.FrameCount()) bound.frames.resize(static_cast<std::size_t>(*frame_limit));
  auto motion = std::make_shared<const core::Motion>(std::move(bound));
  take.subject = subject;
  take.motion = motion;
  take.truth = std::make_shared<const core::MarkerTrajectories>(MarkerTrajectoriesFromMotion(*subject, *motion));
  take.sequence.marker_names = MarkerNames(*subject);
  take.sequence.frame_count = motion->FrameCount();
  take.sequence.rate_hz = motion->rate_hz;
  take.sequence.sample = [subject, motion](double frame_position, internal::SceneInstant& instant) {
    FillFromPose(*subject, InterpolatePose(*motion, frame_position), instant);
  };
  return take;
}

SubjectTake ReplayTake(const Scene& scene, std::optional<int> frame_limit) {
  SubjectTake take;
  const fs::path& path = scene.motion.file;
  io::C3dFile file = io::ReadC3d(path);
  if (file.data.point_count == 0) throw core::FileError(path, "holds no 3D points to replay");
  bool labelled = false;
  for (const std::string& label : file.PointLabels()) labelled |= label.find_first_not_of(' ') != std::string::npos;
  if (!labelled) throw core::FileError(path, "has no labelled points (POINT:LABELS is missing or blank)");
  if (frame_limit && *frame_limit < file.data.frame_count) {
    file.data.frame_count = *frame_limit;
    file.data.points.resize(static_cast<std::size_t>(*frame_limit) * static_cast<std::size_t>(file.data.point_count));
    file.data.analog.clear();
    file.data.analog_channel_count = 0;
  }
  if (file.data.frame_count == 0) throw core::FileError(path, "has no frames to replay");
  auto trajectories = std::make_shared<const core::MarkerTrajectories>(io::TrajectoriesFromC3d(file));
  take.truth = trajectories;
  take.replayed = std::move(file);
  take.sequence.marker_names = trajectories->Names();
  take.sequence.frame_count = trajectories->FrameCount();
  take.sequence.rate_hz = trajectories->RateHz();
  take.sequence.sample = [trajectories](double frame_position, internal::SceneInstant& instant) {
    const core::MarkerTrajectories& truth = *trajectories;
    const int markers = truth.MarkerCount();
    instant.markers_in_world.assign(static_cast<std::size_t>(markers), Eigen::Vector3d::Zero());
    instant.present.assign(static_cast<std::size_t>(markers), 0);
    instant.capsules.clear();
    const int last = truth.FrameCount() - 1;
    const double clamped = std::clamp(frame_position, 0.0, static_cast<double>(last));
    const int before = std::min(static_cast<int>(std::floor(clamped)), last);
    const int after = std::min(before + 1, last);
    const double fraction = clamped - before;
    for (int m = 0; m < markers; ++m) {
      const core::MarkerSample& a = truth.At(before, m);
      if (fraction == 0.0) {
        if (!a.Present()) continue;
        instant.markers_in_world[static_cast<std::size_t>(m)] = a.p_in_world;
      } else {
        // Between two frames a marker is there only when it is in both.
        const core::MarkerSample& b = truth.At(after, m);
        if (!a.Present() || !b.Present()) continue;
        instant.markers_in_world[static_cast<std::size_t>(m)] = (1.0 - fraction) * a.p_in_world + fraction * b.p_in_world;
      }
      instant.present[static_cast<std::size_t>(m)] = 1;
    }
  };
  return take;
}

// truth.c3d: the true markers in mm. For a replay the file's own samples are
// copied as they are, so the truth holds exactly what the file held.
void WriteTruthC3d(const SubjectTake& take, const fs::path& path) {
  io::C3dFile truth = io::C3dFromTrajectories(*take.truth, "mm");
  // A replay of a file in mm keeps the file's very floats (the conversion
  // to metres and back may move the last bit).
  if (take.replayed && io::CanonicalC3dUnit(take.replayed->PointUnits()) == "mm") {
    const io::C3dFile& original = *take.replayed;
    for (std::size_t i = 0; i < truth.data.points.size(); ++i) {
      const io::C3dPointSample& from = original.data.points[i];
      io::C3dPointSample& to = truth.data.points[i];
      if (!to.valid) continue;
      to.x = from.x;
      to.y = from.y;
      to.z = from.z;
    }
  }
  io::WriteC3d(truth, path);
}

}  // namespace

void CaptureOptions::Check() const {
  if (out_dir.empty()) throw core::Error("no output folder given");
  if (frame_count && *frame_count <= 0) throw core::Error("frame count must be positive");
  if (threads < 0) throw core::Error("thread count must be >= 0");
}

CaptureReport SynthesizeCapture(const Scene& scene_in, const CaptureOptions& options) {
  options.Check();
  Scene scene = scene_in;
  if (options.frame_count && scene.motion.source == MotionSource::kProcedural) {
    scene.motion.procedural.frame_count = *options.frame_count;
  }
  scene.Check();
  fs::create_directories(options.out_dir);
  const int threads = core::ThreadCount(options.threads);

  if (scene.kind == SceneKind::kCalibration) {
    return internal::SynthesizeCalibrationCapture(scene, options, threads);
  }

  SubjectTake take;
  switch (scene.motion.source) {
    case MotionSource::kProcedural:
      take = ProceduralTake(scene, scene.motion.procedural.frame_count);
      break;
    case MotionSource::kBvh:
      take = BvhTake(scene, options.frame_count);
      break;
    case MotionSource::kC3dReplay:
      take = ReplayTake(scene, options.frame_count);
      break;
  }
  // The cameras run at the take's rate (a replay's or a BVH file's own).
  CaptureReport report;
  scene.rig.frame_rate_hz = take.sequence.rate_hz;
  core::Rig rig = SceneRig(scene);
  if (rig.frame_rate_hz != take.sequence.rate_hz) {
    report.warnings.push_back(scene.rig_file.string() + " says " + std::to_string(rig.frame_rate_hz) +
                              " Hz; the cameras run at the take's " + std::to_string(take.sequence.rate_hz) + " Hz");
    rig.frame_rate_hz = take.sequence.rate_hz;
  }

  report.camera_count = static_cast<int>(rig.cameras.size());
  report.frame_count = take.sequence.frame_count;
  report.marker_count = static_cast<int>(take.sequence.marker_names.size());

  io::WriteRigFile(rig, options.out_dir / "rig.toml");
  WriteSceneFile(scene, options.out_dir / "scene.toml");
  WriteTruthC3d(take, options.out_dir / "truth.c3d");
  report.files = {"rig.toml", "scene.toml", "truth.c3d"};
  if (take.subject) {
    io::WriteBvh(options.out_dir / "truth.bvh", take.subject->skeleton, *take.motion);
    WriteJointPositionsCsv(take.subject->skeleton, *take.motion, options.out_dir / "truth_joints.csv");
    report.files.push_back("truth.bvh");
    report.files.push_back("truth_joints.csv");
  }

  internal::SequenceImaging imaging;
  imaging.imaging = scene.imaging;
  imaging.marker_radius_m = 0.5 * scene.marker_diameter_m;
  imaging.visibility = scene.visibility;
  imaging.ghosts = scene.ghosts;
  imaging.dropped_frame_probability = scene.dropped_frame_probability;
  const internal::SequenceReport sequence = internal::RenderMarkerSequence(
      rig, take.sequence, imaging, scene.seed, options.out_dir, options.frames, threads, options.progress);
  report.frames_written = sequence.frames_written;
  report.dropped_frames = sequence.dropped_frames;
  report.visible_samples = sequence.visible_samples;
  report.hidden_samples = sequence.hidden_samples;
  report.files.insert(report.files.end(), sequence.files.begin(), sequence.files.end());
  return report;
}

}  // namespace opticap::synthetic

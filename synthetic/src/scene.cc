#include "opticap/synthetic/scene.h"

#include <cmath>
#include <string>

#include "opticap/core/error.h"
#include "opticap/io/rig_file.h"

namespace opticap::synthetic {
namespace {

// What every built-in scene shares: the default rig (8 cameras around a
// 4 m × 4 m × 2.5 m volume, 1280×1024, 120 Hz), 14 mm markers, noise,
// occlusion by the body and by other markers, and ghost reflections.
// Cameras send thresholded greyscale, as mocap cameras do by default: the
// threshold sits 10 noise deviations above the dark level, so the noise of
// the background never passes it while the markers' own noise stays.
Scene DefaultScene(std::string name) {
  Scene scene;
  scene.name = std::move(name);
  scene.imaging.camera_threshold = scene.imaging.background_level + 10.0 * scene.imaging.noise_sigma;
  return scene;
}

Scene SubjectScene(std::string name, MotionKind kind, int frame_count) {
  Scene scene = DefaultScene(std::move(name));
  scene.kind = SceneKind::kSubject;
  scene.motion.source = MotionSource::kProcedural;
  scene.motion.procedural.kind = kind;
  scene.motion.procedural.frame_count = frame_count;
  scene.motion.procedural.rate_hz = scene.rig.frame_rate_hz;
  return scene;
}

}  // namespace

std::string_view ToString(MotionSource source) {
  switch (source) {
    case MotionSource::kProcedural: return "procedural";
    case MotionSource::kBvh: return "bvh";
    case MotionSource::kC3dReplay: return "c3d";
  }
  return "unknown";
}

void Scene::Check() const {
  if (name.empty()) throw core::Error("scene has no name");
  subject.Check();
  rig.Check();
  imaging.Check();
  ghosts.Check();
  if (!(marker_diameter_m > 0.0) || !std::isfinite(marker_diameter_m) || marker_diameter_m > 0.1) {
    throw core::Error("scene '" + name + "': marker diameter must be in (0, 100] mm");
  }
  if (!(dropped_frame_probability >= 0.0 && dropped_frame_probability < 1.0)) {
    throw core::Error("scene '" + name + "': dropped-frame probability must be in [0, 1)");
  }
  if (kind == SceneKind::kCalibration) {
    calibration.board.Check();
    calibration.board_imaging.Check();
    calibration.board_poses.Check();
    calibration.wand_wave.Check();
    if (calibration.wand_marker_count != 3 && calibration.wand_marker_count != 5) {
      throw core::Error("scene '" + name + "': the wand has 3 or 5 markers");
    }
    if (calibration.lframe_marker_count != 3 && calibration.lframe_marker_count != 4) {
      throw core::Error("scene '" + name + "': the L-frame has 3 or 4 markers");
    }
    if (calibration.lframe_frame_count <= 0) {
      throw core::Error("scene '" + name + "': the L-frame needs at least one frame");
    }
    return;
  }
  switch (motion.source) {
    case MotionSource::kProcedural:
      motion.procedural.Check();
      break;
    case MotionSource::kBvh:
    case MotionSource::kC3dReplay:
      if (motion.file.empty()) {
        throw core::Error("scene '" + name + "': a " + std::string(ToString(motion.source)) +
                          " motion needs a file");
      }
      if (motion.bvh_metres_per_unit < 0.0 || !std::isfinite(motion.bvh_metres_per_unit)) {
        throw core::Error("scene '" + name + "': BVH metres per unit must be >= 0 (0: guess)");
      }
      break;
  }
}

core::Rig SceneRig(const Scene& scene) {
  if (scene.rig_file.empty()) {
    const core::Rig rig = GenerateRig(scene.rig, scene.seed);
    CheckRigSeesVolume(rig, scene.rig.volume);
    return rig;
  }
  core::Rig rig = io::ReadRigFile(scene.rig_file);
  if (rig.cameras.empty()) throw core::FileError(scene.rig_file, "holds no cameras");
  if (!(rig.frame_rate_hz > 0.0)) rig.frame_rate_hz = scene.rig.frame_rate_hz;
  try {
    CheckRigSeesVolume(rig, scene.rig.volume);
  } catch (const core::FileError&) {
    throw;
  } catch (const core::Error& error) {
    throw core::FileError(scene.rig_file, error.what());
  }
  return rig;
}

std::vector<std::string_view> BuiltInSceneNames() {
  return {"walk", "rom", "jog", "jump", "tpose", "calibration"};
}

Scene BuiltInScene(std::string_view name) {
  if (name == "walk") return SubjectScene("walk", MotionKind::kWalk, 240);
  if (name == "rom") return SubjectScene("rom", MotionKind::kRangeOfMotion, 3600);
  if (name == "jog") return SubjectScene("jog", MotionKind::kJog, 240);
  if (name == "jump") return SubjectScene("jump", MotionKind::kJump, 180);
  if (name == "tpose") return SubjectScene("tpose", MotionKind::kTPose, 60);
  if (name == "calibration") {
    Scene scene = DefaultScene("calibration");
    scene.kind = SceneKind::kCalibration;
    return scene;
  }
  std::string known;
  for (std::string_view builtin : BuiltInSceneNames()) {
    if (!known.empty()) known += ", ";
    known += builtin;
  }
  throw core::Error("unknown scene '" + std::string(name) + "' (built in: " + known +
                    "; or give a scene file ending in .toml)");
}

Scene ReplayScene(const std::filesystem::path& c3d_path) {
  Scene scene = DefaultScene("replay");
  scene.kind = SceneKind::kSubject;
  scene.motion.source = MotionSource::kC3dReplay;
  scene.motion.file = c3d_path;
  return scene;
}

}  // namespace opticap::synthetic

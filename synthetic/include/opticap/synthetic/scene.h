#pragma once
// A synthetic scene: everything `opticap synth` needs to render a capture
// with exact ground truth. Built in by name (BuiltInScene) or read from a
// TOML file (scene_file.h). docs/synthetic.md lists the built-in scenes and
// every parameter.
//
// Two kinds:
// - a subject scene: a subject (skeleton, markers, body) moving (procedural,
//   a BVH file) or a C3D take's markers replayed, seen by a rig;
// - the calibration scene: board views, a wand wave and an L-frame on the
//   floor, seen by the same rig (same rig options and seed) as the subject
//   scenes.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/calibration_board.h"
#include "opticap/core/rig.h"
#include "opticap/synthetic/board_poses.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/marker_imaging.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/subject.h"
#include "opticap/synthetic/visibility.h"
#include "opticap/synthetic/wand.h"

namespace opticap::synthetic {

enum class SceneKind { kSubject, kCalibration };

enum class MotionSource {
  kProcedural,  // ProceduralMotionOptions
  kBvh,         // a BVH file driving the subject
  kC3dReplay,   // a C3D take's labelled markers, replayed as they are (no body)
};
std::string_view ToString(MotionSource source);

struct SceneMotion {
  MotionSource source = MotionSource::kProcedural;
  ProceduralMotionOptions procedural;
  std::filesystem::path file;          // the BVH or C3D file
  double bvh_metres_per_unit = 0.0;    // 0: guessed from the skeleton's size (io/bvh_units.h)
};

struct CalibrationSceneOptions {
  core::CalibrationBoard board;
  BoardImagingOptions board_imaging;
  BoardPoseOptions board_poses;
  int wand_marker_count = 3;  // 3 or 5
  WandWaveOptions wand_wave;
  int lframe_marker_count = 4;  // 3 or 4
  int lframe_frame_count = 120;
  // Also render floorboard/: one frame of `board` lying flat on the floor,
  // printed face up, its board frame the world's (calib/floor_board_calibration.h).
  bool floor_board = false;
};

struct Scene {
  std::string name;
  SceneKind kind = SceneKind::kSubject;
  std::uint64_t seed = 1;
  SubjectOptions subject;
  SceneMotion motion;
  RigOptions rig;
  // A rig given explicitly (io/rig_file.h) instead of one generated from
  // `rig` and the seed; `rig.volume` still says where the cameras must look.
  std::filesystem::path rig_file;
  ImagingOptions imaging;
  double marker_diameter_m = 0.014;
  VisibilityOptions visibility;
  GhostOptions ghosts;
  // Chance that a camera delivers nothing for a frame (drawn per camera and
  // frame from the seed).
  double dropped_frame_probability = 0.0;
  CalibrationSceneOptions calibration;

  void Check() const;  // throws core::Error
};

// The scene's rig: read from rig_file, or generated from the rig options and
// the seed; checked to see the capture volume (CheckRigSeesVolume). Throws
// core::Error / core::FileError.
core::Rig SceneRig(const Scene& scene);

// The built-in scenes: "walk" (the default), "rom", "jog", "jump", "tpose",
// "calibration". Throws core::Error for any other name, listing them.
Scene BuiltInScene(std::string_view name);
std::vector<std::string_view> BuiltInSceneNames();

// A replay of a C3D take through the default rig and imaging (the short form
// `opticap synth --replay FILE.c3d`).
Scene ReplayScene(const std::filesystem::path& c3d_path);

}  // namespace opticap::synthetic

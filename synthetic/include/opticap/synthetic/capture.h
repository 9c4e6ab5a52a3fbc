#pragma once
// Rendering a scene into a capture folder with its exact ground truth, as
// `opticap synth` does. docs/synthetic.md describes every file; in short,
// for a subject scene:
//   rig.toml            the true rig (io/rig_file.h)
//   scene.toml          the scene as run, with every parameter (scene_file.h)
//   truth.c3d           true marker positions, mm, Z-up world, labelled
//   truth.bvh           true motion (skeletal scenes), ZXY, cm, Y-up
//   truth_joints.csv    frame,joint,x,y,z: world joint positions, mm, Z-up
//   truth_2d.csv        camera,frame,marker,u,v,visible: projected centres
//   truth_blobs.csv     what each camera's image of each marker is: the
//                       expected blob centroid, diameter, why hidden
//   truth_ghosts.csv    the ghost spots drawn in the images
//   dropped_frames.csv  camera,frame of frames a camera did not deliver
//   images/camNN/FFFFFF.png, or frames.ocfr with `recording`
// and for the calibration scene board/, wand/ and lframe/ folders of the
// same kind plus board.toml. Frames are numbered from 0 everywhere.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "opticap/synthetic/scene.h"

namespace opticap::synthetic {

enum class FrameOutput {
  kNone,        // truth only
  kPngImages,   // images/camNN/FFFFFF.png
  kRecording,   // one frame recording (io/frame_recording.h)
};

struct CaptureOptions {
  std::filesystem::path out_dir;
  std::optional<int> frame_count;      // overrides the scene's
  FrameOutput frames = FrameOutput::kPngImages;
  int threads = 0;                     // rendering threads; 0: the machine's cores
  // Called now and then with the fraction done (0..1); may be empty.
  std::function<void(double)> progress;

  void Check() const;  // throws core::Error
};

struct CaptureReport {
  int camera_count = 0;
  int frame_count = 0;
  int marker_count = 0;
  std::int64_t frames_written = 0;      // camera frames rendered and written
  std::int64_t dropped_frames = 0;
  std::int64_t visible_samples = 0;     // (camera, frame, marker) seen
  std::int64_t hidden_samples = 0;      // present markers a camera does not see
  std::vector<std::filesystem::path> files;  // what was written, relative to out_dir
  std::vector<std::string> warnings;
};

// Renders `scene` into options.out_dir (created if missing; files of the same
// names are replaced atomically, one by one). Same scene and seed ⇒ the same
// bytes in every file. Throws core::Error / core::FileError.
CaptureReport SynthesizeCapture(const Scene& scene, const CaptureOptions& options);

}  // namespace opticap::synthetic

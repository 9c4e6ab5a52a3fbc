#pragma once
// A whole take from 2D observations to 3D trajectories: per frame,
// correspondence and triangulation guided by the tracker's predictions
// (reconstruct_frame.h, tracker.h); at the end, labelling against a marker
// set (label_tracks.h) and gap filling (gap_filling.h). What
// `opticap reconstruct` runs; docs/triangulation.md describes each step.
//
//   TakeReconstructor reconstructor(rig, options);
//   for each frame: reconstructor.AddFrame(frames);   // one CameraFrame per rig camera
//   TakeReconstruction result = reconstructor.Finish(&labelling_template);

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/core/trajectories.h"
#include "opticap/triangulate/frame_reconstruction_stats.h"
#include "opticap/triangulate/gap_filling.h"
#include "opticap/triangulate/label_tracks.h"
#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/reconstruct_frame.h"
#include "opticap/triangulate/tracker.h"
#include "opticap/triangulate/triangulation_options.h"

namespace opticap::triangulate {

// How each frame's points are found.
enum class FrameCorrespondence {
  kGuided,      // ReconstructFrame with the tracker's predictions (reconstruct_frame.h)
  kBruteForce,  // BruteForceReconstructFrame, no predictions (brute_force_reconstruct.h):
                // the baseline bench/reconstruction_pipeline_bench.cc measures against
};

struct TakeReconstructionOptions {
  FrameCorrespondence correspondence = FrameCorrespondence::kGuided;
  TriangulationOptions triangulation;
  // rate_hz is replaced by the rig's frame rate when the rig has one.
  TrackerOptions tracking;
  LabellingOptions labelling;
  GapFillOptions gap_filling;
  // With a marker set, also write the tracks no label fits, as "*<n>"
  // columns after the labelled ones (Vicon's and HDM05's name for
  // unlabelled trajectories). Without one, every track is written so.
  bool keep_unlabelled = false;

  void Check() const;  // throws core::Error naming the option
};

struct TakeReconstructionReport {
  std::int64_t frames = 0;
  int camera_count = 0;
  FrameReconstructionStats frame_stats;  // summed over the frames
  TrackerReport tracking;
  LabellingReport labelling;             // empty without a marker set
  GapFillReport gap_filling;
  int markers = 0;                       // columns written
  int labelled_markers = 0;              // marker-set columns with at least one sample
  std::int64_t measured_samples = 0;
  std::int64_t filled_samples = 0;
  std::int64_t missing_samples = 0;
  double mean_residual_m = 0.0;          // over measured samples
  // Problems with the input that did not stop the take (dropped cameras,
  // centroids outside the image or not finite, template markers never
  // found), one line each.
  std::vector<std::string> warnings;
};

struct TakeReconstruction {
  core::MarkerTrajectories take;
  TakeReconstructionReport report;
};

class TakeReconstructor {
 public:
  // Throws core::Error when the rig or the options are invalid.
  TakeReconstructor(const core::Rig& rig, const TakeReconstructionOptions& options);

  // One frame: frames[i] is rig camera i's (frames[i].camera == CameraId(i)),
  // every one with the same frame index, above the previous frame's (frame
  // indices may skip). Throws core::Error when the frames do not fit the rig.
  void AddFrame(std::span<const core::CameraFrame> frames);

  // Labels the tracks with `marker_set` (nullptr: no labelling), fills gaps
  // and returns the take: frame 0 is the first frame given, at the rig's
  // rate. Call once.
  TakeReconstruction Finish(const LabellingTemplate* marker_set);

 private:
  PreparedRig rig_;
  TakeReconstructionOptions options_;
  Tracker tracker_;
  FrameReconstructionWorkspace workspace_;
  FrameReconstructionStats frame_stats_;
  std::int64_t first_frame_ = -1;
  std::int64_t last_frame_ = -1;
  std::int64_t frames_ = 0;
};

}  // namespace opticap::triangulate

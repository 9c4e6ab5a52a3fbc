#pragma once
// A sequence of markers seen by a rig, rendered frame by frame into a
// capture folder (internal to synthetic): the part that subject scenes, the
// wand wave and the L-frame share.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/rig.h"
#include "opticap/synthetic/capsule.h"
#include "opticap/synthetic/capture.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/marker_imaging.h"
#include "opticap/synthetic/visibility.h"

namespace opticap::synthetic::internal {

// What the cameras see at one instant.
struct SceneInstant {
  std::vector<Eigen::Vector3d> markers_in_world;  // one per marker name
  std::vector<char> present;                      // 0: the marker is missing (replays)
  std::vector<Capsule> capsules;                  // the body; empty without one
};

struct MarkerSequence {
  std::vector<std::string> marker_names;
  int frame_count = 0;
  double rate_hz = 0.0;
  // The scene at `frame_position` (frames from 0, fractional for cameras
  // with a time offset), filled into `instant`.
  std::function<void(double frame_position, SceneInstant& instant)> sample;
};

struct SequenceImaging {
  ImagingOptions imaging;
  double marker_radius_m = 0.007;
  VisibilityOptions visibility;
  GhostOptions ghosts;
  double dropped_frame_probability = 0.0;
};

struct SequenceReport {
  std::int64_t frames_written = 0;
  std::int64_t dropped_frames = 0;
  std::int64_t visible_samples = 0;
  std::int64_t hidden_samples = 0;
  std::vector<std::filesystem::path> files;  // relative to the folder
};

// Writes truth_2d.csv, truth_blobs.csv, truth_ghosts.csv, dropped_frames.csv
// and the frames (images/camNN/FFFFFF.png or frames.ocfr) into `folder`.
// `seed` fixes noise, ghosts and drops; the output does not depend on the
// thread count.
SequenceReport RenderMarkerSequence(const core::Rig& rig, const MarkerSequence& sequence,
                                    const SequenceImaging& imaging, std::uint64_t seed,
                                    const std::filesystem::path& folder, FrameOutput frames,
                                    int threads, const std::function<void(double)>& progress);

}  // namespace opticap::synthetic::internal

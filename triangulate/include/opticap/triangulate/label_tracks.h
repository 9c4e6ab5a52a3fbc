#pragma once
// Labelling: which marker of a template each unlabelled track is.
//
//   1. Identification from the frames where the subject stands (a T-pose,
//      arms down, ...): the template's reference pose, scaled to the
//      subject's height and turned about the vertical, is fitted to each
//      such frame's points and bent joint by joint down the segment tree;
//      the fits vote, and a track takes the label most of them gave it.
//      Where no standing frame names anything, and for what is left, in a
//      window of a few seconds without a known pose: the template's segments with three or more markers that no other
//      segment mirrors (pelvis, thorax, head) are matched to groups of
//      mutually rigid tracks whose distances fit the template's up to a
//      common scale, the reference pose kept upright (world Z up) to tell
//      left from right; then, down and up the segment tree, each segment's
//      markers are the tracks that keep their distance to the joint it
//      turns about (placed by the fitted neighbour segment) and to its other
//      markers, on the side of the body the template puts them.
//   2. Growth over the whole take: every other track is given the free label
//      (at most one track per label at a time) whose distances to the
//      labelled tracks present at the same time, learned from the take,
//      and whose continuity with the label's previous and next tracks fit
//      it best, unambiguously; tracks that fit no label stay unlabelled.
//   3. Swap detection: a labelled track whose distances to its segment-mates
//      break rigidity mid-track is split there and its parts labelled again.
// Identification runs again in another window while markers are still
// missing or long tracks are left unlabelled. See docs/triangulation.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "opticap/core/trajectories.h"
#include "opticap/triangulate/labelling_template.h"
#include "opticap/triangulate/track.h"

namespace opticap::triangulate {

struct LabellingOptions {
  // Identification windows: their length, and how many may be used.
  double identification_window_s = 1.5;
  int max_identification_windows = 8;
  // The subject's size against the template's (one scale for the whole
  // body; the marker placement may differ more than that pair by pair).
  double min_scale = 0.8;
  double max_scale = 1.25;
  // Two tracks are rigid (candidates for one segment) when the standard
  // deviation of their distance over the window is below this.
  double rigid_sd_m = 0.012;
  // Two tracks closer than this all the time they overlap are one marker
  // reported twice; the shorter is never labelled.
  double duplicate_distance_m = 0.002;
  // Growth: a track takes the best label when the mean squared normalised
  // residual of its distances and continuity is at most accept_cost and the
  // second best label's is at least ambiguity_ratio times larger.
  double accept_cost = 4.0;
  double ambiguity_ratio = 2.0;
  // Continuity with the label's neighbouring tracks is used across gaps up
  // to this long.
  double max_continuity_gap_s = 0.5;
  // Tracks with fewer measured samples than this stay unlabelled.
  int min_track_samples = 1;
  // Swap detection: a labelled track whose distances to its segment-mates
  // are, for at least min_swap_frames frames in a row, more than swap_z
  // robust standard deviations (plus swap_tolerance_m) off is split.
  double swap_z = 8.0;
  double swap_tolerance_m = 0.01;
  int min_swap_frames = 12;

  void Check() const;  // throws core::Error
};

// The labels one input track was given: a track split by swap detection has
// several parts.
struct TrackLabelPart {
  std::int64_t first_frame = 0;
  std::int64_t end_frame = 0;  // one past the last frame
  int marker = -1;             // index into the template; -1 unlabelled
};

struct LabellingReport {
  int tracks_labelled = 0;    // input tracks with at least one labelled part
  int tracks_unlabelled = 0;  // input tracks left wholly unlabelled (ghosts, duplicates, too short)
  int duplicate_tracks = 0;   // of those, tracks that repeated another track
  std::int64_t samples_labelled = 0;
  std::int64_t samples_unlabelled = 0;
  std::vector<std::string> markers_never_found;  // template names no track was given
  int splits = 0;         // places a track was cut by swap detection
  int swaps_detected = 0; // of those, cuts whose two sides ended with different labels
  int identification_windows = 0;
  double scale = 1.0;     // subject size / template size, as estimated
  std::vector<std::vector<TrackLabelPart>> track_labels;  // per input track, its parts in time order
};

// Labels `tracks` against `labelling_template`. The result has one column
// per template marker (template names, in template order), frame_count
// frames at rate_hz (first frame 1); each labelled track's measured samples
// are copied in as kMeasured with their residual and camera mask, every
// other sample is kMissing. Tracks may reach outside [0, frame_count); the
// samples outside are dropped. `report` may be null. Throws core::Error for
// invalid options, a frame count outside [0, 2³¹) or a non-positive rate.
core::MarkerTrajectories LabelTracks(std::span<const Track> tracks, const LabellingTemplate& labelling_template,
                                     std::int64_t frame_count, double rate_hz, const LabellingOptions& options = {},
                                     LabellingReport* report = nullptr);

}  // namespace opticap::triangulate

#pragma once
// Test data for labelling: labelled trajectories cut into unlabelled tracks
// (gaps, cuts, shuffled order, ghosts), and the score of a labelling
// against the trajectories it came from.

#include <cstdint>
#include <string>
#include <vector>

#include "opticap/core/trajectories.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/triangulate/labelling_template.h"
#include "opticap/triangulate/track.h"

namespace opticap::triangulate {

struct TrackCutting {
  // Gaps made on purpose: a run of min..max_run_frames measured frames,
  // then min..max_gap_frames unmeasured ones (max_run_frames 0: none).
  int min_run_frames = 0;
  int max_run_frames = 0;
  int min_gap_frames = 1;
  int max_gap_frames = 30;
  // Cuts without a gap (a tracker starting a new track): every
  // min..max_cut_frames frames (max_cut_frames 0: none).
  int min_cut_frames = 0;
  int max_cut_frames = 0;
};

struct TestTracks {
  std::vector<Track> tracks;
  std::vector<int> truth_column;  // per track: the column of the trajectories it came from; -1 a ghost
};

// One track per run of measured samples of every column, cut further as
// `cutting` says. Track ids count from 0.
TestTracks CutIntoTracks(const core::MarkerTrajectories& truth, const TrackCutting& cutting,
                         synthetic::SeededRandom& random);

// Appends `count` ghost tracks of three kinds in turn: a still point near
// the floor, a point a few centimetres off a marker following it for a
// moment, a point wandering near the body.
void AddGhostTracks(const core::MarkerTrajectories& truth, int count, synthetic::SeededRandom& random,
                    TestTracks& tracks);

void ShuffleTracks(synthetic::SeededRandom& random, TestTracks& tracks);

// CutIntoTracks, then `ghosts` ghost tracks, then shuffled.
TestTracks ShuffledTracksWithGhosts(const core::MarkerTrajectories& truth, const TrackCutting& cutting, int ghosts,
                                    synthetic::SeededRandom& random);

// The truth as far as the tracks hold it: the samples the cutting dropped
// (its gaps) missing.
core::MarkerTrajectories TrackedTruth(const core::MarkerTrajectories& truth, const TestTracks& tracks);

struct LabellingScore {
  std::int64_t truth_samples = 0;  // samples of the template's markers in the truth
  std::int64_t right = 0;          // of those, found under their own name
  std::int64_t wrong = 0;          // labelled samples that are not their label's truth
  std::vector<std::int64_t> wrong_by_marker;  // per template marker
  double RightFraction() const { return truth_samples > 0 ? static_cast<double>(right) / truth_samples : 1.0; }
};

// Truth columns are matched to template markers by name, ignoring a
// "subject:" prefix; columns the template lacks are ghosts.
LabellingScore ScoreLabelling(const core::MarkerTrajectories& truth, const core::MarkerTrajectories& labelled,
                              const LabellingTemplate& labelling_template);

// The labelling template of a built-in body template ("cmu41", "hdm05").
LabellingTemplate BuiltInLabellingTemplate(const std::string& name);

// A test name from a data file's name: up to its first '.', every other
// character than a letter or digit made '_' ("HDM_bd_05-01.c3d" →
// "HDM_bd_05_01").
std::string TestNameOfFile(const std::string& file);

}  // namespace opticap::triangulate

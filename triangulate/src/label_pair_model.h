#pragma once
// What the labelled part of a take says about each pair of labels: the
// median and robust spread of their distance. Labelling learns it from the
// tracks identified so far and judges every other track against it, so a
// subject whose markers sit elsewhere than the template's is judged by its
// own geometry.

#include <vector>

#include "labelling_workspace.h"
#include "track_distances.h"

namespace opticap::triangulate {

class LabelPairModel {
 public:
  // From the labelled samples of `workspace` at up to `max_frames` frames
  // spread evenly over the take.
  static LabelPairModel Learn(const LabellingWorkspace& workspace, int max_frames = 2000);

  int MarkerCount() const { return marker_count_; }
  const RobustStats& Pair(int a, int b) const { return pairs_[Index(a, b)]; }
  // Up to kMaxPartners labels whose distance to `marker` varies least
  // (robust sd at most kMaxPartnerSdM, learned from at least
  // kMinPairSamples frames), best first.
  const std::vector<int>& Partners(int marker) const { return partners_[marker]; }
  // Whether anything was learned about `marker`.
  bool Knows(int marker) const { return !partners_[marker].empty(); }

  static constexpr int kMaxPartners = 8;
  static constexpr double kMaxPartnerSdM = 0.03;
  static constexpr int kMinPairSamples = 20;

 private:
  std::size_t Index(int a, int b) const {
    return static_cast<std::size_t>(a) * static_cast<std::size_t>(marker_count_) + static_cast<std::size_t>(b);
  }

  int marker_count_ = 0;
  std::vector<RobustStats> pairs_;  // symmetric, marker_count² entries
  std::vector<std::vector<int>> partners_;
};

}  // namespace opticap::triangulate

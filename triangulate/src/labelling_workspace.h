#pragma once
// The labeller's working state: its own copies of the tracks (swap
// detection splits them), the label of each and, per label and frame, the
// track holding it, so that a label is held by at most one track at a time.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/triangulate/track.h"

namespace opticap::triangulate {

class LabellingWorkspace {
 public:
  LabellingWorkspace(std::span<const Track> tracks, int marker_count, std::int64_t frame_count, double rate_hz);

  int TrackCount() const { return static_cast<int>(tracks_.size()); }
  int MarkerCount() const { return marker_count_; }
  std::int64_t FrameCount() const { return frame_count_; }
  double RateHz() const { return rate_hz_; }

  const Track& track(int t) const { return tracks_[t]; }
  int source(int t) const { return source_[t]; }  // index of the input track it came from
  int label(int t) const { return label_[t]; }
  int present_count(int t) const { return present_count_[t]; }  // measured samples within the take

  // A duplicate repeats another track and is never labelled.
  bool duplicate(int t) const { return duplicate_[t]; }
  void MarkDuplicate(int t) { duplicate_[t] = true; }

  // Where a track was identified (a frame it covers), or -1: swap detection
  // keeps the label on the part holding it.
  std::int64_t anchor_frame(int t) const { return anchor_[t]; }
  void SetAnchorFrame(int t, std::int64_t frame) { anchor_[t] = frame; }

  // The frames a track covers, clipped to the take: [first, end).
  std::int64_t First(int t) const;
  std::int64_t End(int t) const;

  // Whether no track but `ignore` holds `marker` anywhere in [first, end).
  bool LabelFree(int marker, std::int64_t first, std::int64_t end, int ignore = -1) const;
  // Gives track t the label (which must be free over its frames).
  void Assign(int t, int marker);
  void Unassign(int t);

  // The track holding `marker` at `frame`, or -1.
  int HolderAt(int marker, std::int64_t frame) const {
    return frame < 0 || frame >= frame_count_ ? -1 : holder_[Index(marker, frame)];
  }
  // The measured position of `marker` at `frame`, or nullptr.
  const Eigen::Vector3d* LabelledAt(int marker, std::int64_t frame) const;

  // Cuts track t at `frame` (first < frame < end): t keeps [first, frame),
  // a new track (returned, same source, unlabelled) takes the rest. t's
  // label stays on its part.
  int Split(int t, std::int64_t frame);

 private:
  std::size_t Index(int marker, std::int64_t frame) const {
    return static_cast<std::size_t>(marker) * static_cast<std::size_t>(frame_count_) +
           static_cast<std::size_t>(frame);
  }
  void SetHolder(int t, int marker, int holder);
  static int CountPresent(const Track& track, std::int64_t frame_count);

  std::vector<Track> tracks_;
  std::vector<int> source_;
  std::vector<int> label_;
  std::vector<int> present_count_;
  std::vector<bool> duplicate_;
  std::vector<std::int64_t> anchor_;
  int marker_count_ = 0;
  std::int64_t frame_count_ = 0;
  double rate_hz_ = 0.0;
  std::vector<int> holder_;  // marker-major, frame_count_ per marker
};

}  // namespace opticap::triangulate

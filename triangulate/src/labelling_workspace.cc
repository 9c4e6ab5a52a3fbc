#include "labelling_workspace.h"

#include <algorithm>

#include "opticap/core/error.h"

namespace opticap::triangulate {

LabellingWorkspace::LabellingWorkspace(std::span<const Track> tracks, int marker_count, std::int64_t frame_count,
                                       double rate_hz)
    : tracks_(tracks.begin(), tracks.end()),
      marker_count_(marker_count),
      frame_count_(frame_count),
      rate_hz_(rate_hz),
      holder_(static_cast<std::size_t>(marker_count) * static_cast<std::size_t>(frame_count), -1) {
  const std::size_t count = tracks_.size();
  source_.resize(count);
  for (std::size_t i = 0; i < count; ++i) source_[i] = static_cast<int>(i);
  label_.assign(count, -1);
  duplicate_.assign(count, false);
  anchor_.assign(count, -1);
  present_count_.resize(count);
  for (std::size_t i = 0; i < count; ++i) present_count_[i] = CountPresent(tracks_[i], frame_count_);
}

int LabellingWorkspace::CountPresent(const Track& track, std::int64_t frame_count) {
  int count = 0;
  const std::int64_t first = std::max<std::int64_t>(track.first_frame, 0);
  const std::int64_t end = std::min(track.EndFrame(), frame_count);
  for (std::int64_t f = first; f < end; ++f) count += track.At(f) != nullptr;
  return count;
}

std::int64_t LabellingWorkspace::First(int t) const {
  return std::clamp<std::int64_t>(tracks_[t].first_frame, 0, frame_count_);
}

std::int64_t LabellingWorkspace::End(int t) const {
  return std::clamp<std::int64_t>(tracks_[t].EndFrame(), First(t), frame_count_);
}

bool LabellingWorkspace::LabelFree(int marker, std::int64_t first, std::int64_t end, int ignore) const {
  first = std::max<std::int64_t>(first, 0);
  end = std::min(end, frame_count_);
  for (std::int64_t f = first; f < end; ++f) {
    const int holder = holder_[Index(marker, f)];
    if (holder >= 0 && holder != ignore) return false;
  }
  return true;
}

void LabellingWorkspace::SetHolder(int t, int marker, int holder) {
  const std::int64_t end = End(t);
  for (std::int64_t f = First(t); f < end; ++f) holder_[Index(marker, f)] = holder;
}

void LabellingWorkspace::Assign(int t, int marker) {
  if (label_[t] == marker) return;
  if (label_[t] >= 0) Unassign(t);
  if (!LabelFree(marker, First(t), End(t))) throw core::Error("labelling: label given twice at once");
  label_[t] = marker;
  SetHolder(t, marker, t);
}

void LabellingWorkspace::Unassign(int t) {
  if (label_[t] < 0) return;
  SetHolder(t, label_[t], -1);
  label_[t] = -1;
}

const Eigen::Vector3d* LabellingWorkspace::LabelledAt(int marker, std::int64_t frame) const {
  const int holder = HolderAt(marker, frame);
  if (holder < 0) return nullptr;
  const TrackSample* sample = tracks_[holder].At(frame);
  return sample != nullptr ? &sample->p_in_world : nullptr;
}

int LabellingWorkspace::Split(int t, std::int64_t frame) {
  Track& original = tracks_[t];
  if (frame <= original.first_frame || frame >= original.EndFrame()) {
    throw core::Error("labelling: split outside the track");
  }
  const int marker = label_[t];
  Unassign(t);
  Track tail;
  tail.id = original.id;
  tail.first_frame = frame;
  const auto cut = original.samples.begin() + (frame - original.first_frame);
  tail.samples.assign(cut, original.samples.end());
  original.samples.erase(cut, original.samples.end());

  const int index = TrackCount();
  tracks_.push_back(std::move(tail));
  source_.push_back(source_[t]);
  label_.push_back(-1);
  duplicate_.push_back(duplicate_[t]);
  const std::int64_t anchor = anchor_[t];
  anchor_[t] = anchor >= 0 && anchor < frame ? anchor : -1;
  anchor_.push_back(anchor >= frame ? anchor : -1);
  present_count_[t] = CountPresent(tracks_[t], frame_count_);
  present_count_.push_back(CountPresent(tracks_[index], frame_count_));
  if (marker >= 0) Assign(t, marker);
  return index;
}

}  // namespace opticap::triangulate

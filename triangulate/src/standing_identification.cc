#include "standing_identification.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "pose_identification.h"
#include "track_distances.h"

namespace opticap::triangulate {
namespace {

// Frames tried: one every kFrameStepS, at most kMaxFrames, among the frames
// where at least kMinPresentShare of the template's markers could be seen.
constexpr double kFrameStepS = 0.25;
constexpr int kMaxFrames = 48;
constexpr double kMinPresentShare = 0.85;
// A track takes a label given by at least kMinVotes fits, by at least
// kMinAgreement of the fits that saw it, and kMinLead times as often as any
// other label.
constexpr int kMinVotes = 2;
constexpr double kMinAgreement = 0.5;
constexpr double kMinLead = 2.0;
// Rigidity of two tracks: the spread of their distance over this time on
// either side of the frame, sampled every kSpreadStride frames, from at
// least kMinSpreadSamples frames.
constexpr double kSpreadWindowS = 1.0;
constexpr int kSpreadStride = 3;
constexpr int kMinSpreadSamples = 8;

// Per pair of `tracks`, the spread of their distance around `frame`; −1
// where they share too few frames.
Eigen::MatrixXd DistanceSpreads(const LabellingWorkspace& workspace, const std::vector<int>& tracks,
                                std::int64_t frame) {
  const auto window = static_cast<std::int64_t>(std::llround(kSpreadWindowS * workspace.RateHz()));
  const std::int64_t first = std::max<std::int64_t>(0, frame - window);
  const std::int64_t end = std::min(workspace.FrameCount(), frame + window + 1);
  const auto n = static_cast<Eigen::Index>(tracks.size());
  Eigen::MatrixXd spread = Eigen::MatrixXd::Constant(n, n, -1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Track& a = workspace.track(tracks[static_cast<std::size_t>(i)]);
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const Track& b = workspace.track(tracks[static_cast<std::size_t>(j)]);
      DistanceAccumulator distances;
      for (std::int64_t f = first; f < end; f += kSpreadStride) {
        const TrackSample* p = a.At(f);
        const TrackSample* q = b.At(f);
        if (p != nullptr && q != nullptr) distances.Add((p->p_in_world - q->p_in_world).norm());
      }
      const DistanceStats stats = distances.Stats();
      if (stats.count >= kMinSpreadSamples) spread(i, j) = spread(j, i) = stats.sd;
    }
  }
  return spread;
}

}  // namespace

int IdentifyFromStandingPoses(const LabellingTemplate& labelling_template, const LabellingOptions& options,
                              LabellingWorkspace& workspace) {
  const auto usable = [&](int t) {
    return !workspace.duplicate(t) && workspace.present_count(t) >= options.min_track_samples;
  };
  // Frames where most markers can be seen and an unlabelled track is.
  const std::int64_t step = std::max<std::int64_t>(1, std::llround(kFrameStepS * workspace.RateHz()));
  std::vector<std::int64_t> frames;
  std::vector<std::vector<int>> present;
  for (std::int64_t f = 0; f < workspace.FrameCount(); f += step) {
    std::vector<int> here;
    bool unlabelled = false;
    for (int t = 0; t < workspace.TrackCount(); ++t) {
      if (!usable(t) || workspace.track(t).At(f) == nullptr) continue;
      here.push_back(t);
      unlabelled = unlabelled || workspace.label(t) < 0;
    }
    if (!unlabelled || here.size() < kMinPresentShare * labelling_template.MarkerCount()) continue;
    frames.push_back(f);
    present.push_back(std::move(here));
  }
  // Evenly thinned to kMaxFrames.
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::size_t slot = i * kMaxFrames / frames.size();
    if (chosen.empty() || slot != chosen.back() * kMaxFrames / frames.size()) chosen.push_back(i);
  }

  // Labelled tracks take part in the fits (they hold points the unlabelled
  // ones must not take) but only unlabelled ones are voted for.
  std::map<std::pair<int, int>, int> votes;  // (track, marker) → fits
  std::map<int, int> seen;                    // track → fits that saw it
  std::map<int, std::int64_t> anchor;         // track → a frame a fit labelled it at
  for (const std::size_t i : chosen) {
    std::vector<Eigen::Vector3d> points;
    for (const int t : present[i]) points.push_back(workspace.track(t).At(frames[i])->p_in_world);
    const Eigen::MatrixXd spread = DistanceSpreads(workspace, present[i], frames[i]);
    const std::optional<PoseIdentification> fit = IdentifyStandingPose(labelling_template, points, &spread);
    if (!fit) continue;
    for (const int t : present[i]) ++seen[t];
    for (int m = 0; m < labelling_template.MarkerCount(); ++m) {
      const int j = fit->point_of_marker[static_cast<std::size_t>(m)];
      if (j < 0) continue;
      const int t = present[i][static_cast<std::size_t>(j)];
      if (workspace.label(t) >= 0) continue;
      ++votes[{t, m}];
      anchor.emplace(t, frames[i]);
    }
  }

  // Strongest votes first; a label goes to a track only where it is free.
  std::vector<std::tuple<int, int, int>> ranked;  // (votes, track, marker)
  for (const auto& [key, count] : votes) ranked.emplace_back(count, key.first, key.second);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::map<int, std::pair<int, int>> top_two;  // track → its two largest vote counts
  for (const auto& [key, count] : votes) {
    std::pair<int, int>& top = top_two[key.first];
    if (count > top.first) {
      top = {count, top.first};
    } else if (count > top.second) {
      top.second = count;
    }
  }
  int labelled = 0;
  for (const auto& [count, t, marker] : ranked) {
    if (workspace.label(t) >= 0 || count < kMinVotes || count < kMinAgreement * seen[t]) continue;
    if (count < top_two[t].first || count < kMinLead * top_two[t].second) continue;
    if (!workspace.LabelFree(marker, workspace.First(t), workspace.End(t))) continue;
    workspace.Assign(t, marker);
    workspace.SetAnchorFrame(t, anchor[t]);
    ++labelled;
  }
  return labelled;
}

}  // namespace opticap::triangulate

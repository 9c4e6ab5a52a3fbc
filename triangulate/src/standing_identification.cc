#include "standing_identification.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "pose_identification.h"
#include "track_distances.h"

namespace opticap::triangulate {
namespace {

// Frames tried: one every kFrameStepS, at most kMaxFrames, among the frames
// where at least kMinPresentShare of the template's markers could be seen.
// (200 quarter seconds: a take of 50 s is tried all through.)
constexpr double kFrameStepS = 0.25;
constexpr int kMaxFrames = 200;
constexpr double kMinPresentShare = 0.85;
// A track takes a label given by at least kMinVotes fits, by at least
// kMinAgreement of the fits that saw it, and kMinLead times as often as any
// other label: a fit in a pose far from standing may name a marker wrong,
// rarely the same way three times. (A higher agreement or lead would keep
// more wrong labels out, but also a track that changes marker mid-take,
// whose votes split in time: swap detection needs it labelled.)
constexpr int kMinVotes = 3;
constexpr double kMinAgreement = 0.5;
constexpr double kMinLead = 2.0;
// Rigidity of two tracks: the spread of their distance over this time on
// either side of the frame, sampled every kSpreadStride frames, from at
// least kMinSpreadSamples frames.
constexpr double kSpreadWindowS = 1.0;
constexpr int kSpreadStride = 3;
constexpr int kMinSpreadSamples = 8;
// Frames are not fitted for a track whose label is decided: it passes the
// tests with kDecisiveVotes fits or more, or kDecisiveVotes fits have seen
// it and none named it (a ghost); see TrackTally::Decided.
constexpr int kDecisiveVotes = 3;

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

// The indices 0 … n − 1 coarse to fine: the ends, the middle, then the
// middles of the halves, of the quarters, …
std::vector<std::size_t> CoarseToFine(std::size_t n) {
  std::vector<std::size_t> order;
  if (n == 0) return order;
  order.push_back(0);
  if (n == 1) return order;
  order.push_back(n - 1);
  std::vector<std::pair<std::size_t, std::size_t>> spans{{0, n - 1}};
  for (std::size_t next = 0; next < spans.size(); ++next) {
    const auto [first, last] = spans[next];
    if (last - first < 2) continue;
    const std::size_t middle = first + (last - first) / 2;
    order.push_back(middle);
    spans.emplace_back(first, middle);
    spans.emplace_back(middle, last);
  }
  return order;
}

// Whether a label that `count` fits gave a track passes the tests, `seen`
// fits having seen the track and no other label having more than `rival`.
bool WinsVote(int count, int seen, int rival) {
  return count >= kMinVotes && count >= kMinAgreement * seen && count >= rival && count >= kMinLead * rival;
}

// What the fits so far said of one unlabelled track, and how many of the
// frames still to try hold it.
struct TrackTally {
  int seen = 0;                 // fits that saw it
  std::map<int, int> votes;     // marker → fits that gave it
  std::int64_t anchor = -1;     // the first frame a fit labelled it at
  int frames_left = 0;

  std::pair<int, int> TopTwo() const {  // the two largest vote counts
    std::pair<int, int> top{0, 0};
    for (const auto& [marker, count] : votes) {
      if (count > top.first) {
        top = {count, top.first};
      } else if (count > top.second) {
        top.second = count;
      }
    }
    return top;
  }

  // More fits are not needed when they cannot change whether the track
  // takes a label or which (each frame left adds at most one fit that sees
  // it and one vote): the leader passes the tests even if every fit left
  // votes for its strongest rival, or no label passes them even if every
  // fit left votes for it. They are not needed either, by judgement, when
  // kDecisiveVotes fits or more already pass the tests (the frames are
  // tried coarse to fine, so these fits lie far apart in the take, and a
  // track whose marker changes midway shows it in them), or when
  // kDecisiveVotes fits have seen the track and none named it: a ghost, or
  // a marker the fits keep missing, which would need as many votes from the
  // frames left as there were fits that passed it by.
  bool Decided() const {
    const auto [top, second] = TopTwo();
    if (top >= kDecisiveVotes && WinsVote(top, seen, second)) return true;
    if (top == 0 && seen >= kDecisiveVotes) return true;
    const int left = frames_left;
    if (top > 0 && WinsVote(top, seen + left, second + left)) return true;
    if (WinsVote(left, seen + left, top)) return false;  // a label without votes yet
    for (const auto& [marker, count] : votes) {
      if (WinsVote(count + left, seen + left, count == top ? second : top)) return false;
    }
    return true;
  }
};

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
  // ones must not take) but only unlabelled ones are voted for. The frames
  // go coarse to fine through the take, and a frame whose unlabelled tracks
  // are all decided is not fitted.
  std::map<int, TrackTally> tallies;  // per unlabelled track
  for (const std::size_t i : chosen) {
    for (const int t : present[i]) {
      if (workspace.label(t) < 0) ++tallies[t].frames_left;
    }
  }
  for (const std::size_t c : CoarseToFine(chosen.size())) {
    const std::size_t i = chosen[c];
    bool needed = false;
    for (const int t : present[i]) {
      if (workspace.label(t) >= 0) continue;
      TrackTally& tally = tallies[t];
      needed = needed || !tally.Decided();
      --tally.frames_left;
    }
    if (!needed) continue;
    std::vector<Eigen::Vector3d> points;
    for (const int t : present[i]) points.push_back(workspace.track(t).At(frames[i])->p_in_world);
    const Eigen::MatrixXd spread = DistanceSpreads(workspace, present[i], frames[i]);
    const std::optional<PoseIdentification> fit = IdentifyStandingPose(labelling_template, points, &spread);
    if (!fit) continue;
    for (const int t : present[i]) {
      if (workspace.label(t) < 0) ++tallies[t].seen;
    }
    for (int m = 0; m < labelling_template.MarkerCount(); ++m) {
      const int j = fit->point_of_marker[static_cast<std::size_t>(m)];
      if (j < 0) continue;
      const int t = present[i][static_cast<std::size_t>(j)];
      if (workspace.label(t) >= 0) continue;
      TrackTally& tally = tallies[t];
      ++tally.votes[m];
      if (tally.anchor < 0 || frames[i] < tally.anchor) tally.anchor = frames[i];
    }
  }

  // Strongest votes first; a label goes to a track only where it is free.
  std::vector<std::tuple<int, int, int>> ranked;  // (votes, track, marker)
  for (const auto& [t, tally] : tallies) {
    for (const auto& [marker, count] : tally.votes) ranked.emplace_back(count, t, marker);
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  int labelled = 0;
  for (const auto& [count, t, marker] : ranked) {
    const TrackTally& tally = tallies[t];
    const auto [top, second] = tally.TopTwo();
    if (workspace.label(t) >= 0 || !WinsVote(count, tally.seen, count == top ? second : top)) continue;
    if (!workspace.LabelFree(marker, workspace.First(t), workspace.End(t))) continue;
    workspace.Assign(t, marker);
    workspace.SetAnchorFrame(t, tally.anchor);
    ++labelled;
  }
  return labelled;
}

}  // namespace opticap::triangulate

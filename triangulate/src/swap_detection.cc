#include "swap_detection.h"

#include <algorithm>
#include <cmath>


namespace opticap::triangulate {
namespace {

constexpr int kMinPartners = 2;
constexpr int kMaxPartners = 4;
constexpr double kSpreadFloorM = 0.002;

enum class FrameFit : std::uint8_t { kUnknown, kGood, kBad };

// The labels a marker's distances are checked against: its segment-mates
// (second = true), or for a marker alone on its segment the labels whose
// distance to it varies least.
std::vector<std::pair<int, bool>> SegmentMates(const LabellingTemplate& labelling_template,
                                               const LabelPairModel& model, int marker) {
  std::vector<int> mates;
  const LabellingSegment& segment = labelling_template.segments[labelling_template.segment_of_marker[marker]];
  for (const int other : segment.markers) {
    if (other != marker && model.Pair(marker, other).count >= LabelPairModel::kMinPairSamples) mates.push_back(other);
  }
  std::sort(mates.begin(), mates.end(),
            [&](int a, int b) { return model.Pair(marker, a).sd < model.Pair(marker, b).sd; });
  if (mates.size() > static_cast<std::size_t>(kMaxPartners)) mates.resize(kMaxPartners);
  std::vector<std::pair<int, bool>> result;
  for (const int mate : mates) result.push_back({mate, true});
  if (!result.empty()) return result;
  for (const int partner : model.Partners(marker)) {
    if (result.size() >= static_cast<std::size_t>(kMinPartners)) break;
    result.push_back({partner, false});
  }
  return result;
}

// Per frame of track t: whether its distances to the partners fit.
std::vector<FrameFit> FrameFits(const LabelPairModel& model, const LabellingOptions& options,
                                const LabellingWorkspace& workspace, int t, int marker,
                                const std::vector<std::pair<int, bool>>& partners) {
  const Track& track = workspace.track(t);
  const std::int64_t first = workspace.First(t);
  std::vector<FrameFit> fits(static_cast<std::size_t>(workspace.End(t) - first), FrameFit::kUnknown);
  std::vector<double> z;
  for (std::int64_t f = first; f < workspace.End(t); ++f) {
    const TrackSample* sample = track.At(f);
    if (sample == nullptr) continue;
    z.clear();
    for (const auto& [partner, mate] : partners) {
      const Eigen::Vector3d* q = workspace.LabelledAt(partner, f);
      if (q == nullptr) continue;
      // A segment-mate keeps its distance: its robust spread measures it.
      // Another label's distance wanders now and then: its whole spread.
      const RobustStats& stats = model.Pair(marker, partner);
      const double spread = mate ? stats.sd : std::max(stats.sd, stats.plain_sd);
      const double off = std::abs((sample->p_in_world - *q).norm() - stats.median) - options.swap_tolerance_m;
      z.push_back(std::max(0.0, off) / (spread + kSpreadFloorM));
    }
    if (z.empty()) continue;
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
    // With an even count the lower middle decides, so that one broken
    // partner of two does not condemn the track.
    const auto middle = z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2);
    const double median = z.size() % 2 == 1 ? *middle : *std::max_element(z.begin(), middle);
    fits[static_cast<std::size_t>(f - first)] = median > options.swap_z ? FrameFit::kBad : FrameFit::kGood;
  }
  return fits;
}

}  // namespace

std::vector<TrackCut> SplitSwappedTracks(const LabellingTemplate& labelling_template, const LabelPairModel& model,
                                         const LabellingOptions& options, LabellingWorkspace& workspace) {
  std::vector<TrackCut> cuts;
  const int count = workspace.TrackCount();
  for (int t = 0; t < count; ++t) {
    const int marker = workspace.label(t);
    if (marker < 0 || workspace.present_count(t) < 2 * options.min_swap_frames) continue;
    const std::vector<std::pair<int, bool>> partners = SegmentMates(labelling_template, model, marker);
    if (partners.empty()) continue;
    const std::vector<FrameFit> fits = FrameFits(model, options, workspace, t, marker, partners);
    // Runs of bad frames (unknown frames neither break nor count), at least
    // min_swap_frames long.
    const std::int64_t first = workspace.First(t);
    std::vector<std::pair<std::int64_t, std::int64_t>> runs;  // [start, end) frames
    std::int64_t run_start = -1, run_last = -1;
    int run_bad = 0;
    const auto close_run = [&]() {
      if (run_start >= 0 && run_bad >= options.min_swap_frames) runs.push_back({run_start, run_last + 1});
      run_start = -1;
      run_bad = 0;
    };
    for (std::size_t i = 0; i < fits.size(); ++i) {
      const std::int64_t f = first + static_cast<std::int64_t>(i);
      if (fits[i] == FrameFit::kBad) {
        if (run_start < 0) run_start = f;
        run_last = f;
        ++run_bad;
      } else if (fits[i] == FrameFit::kGood) {
        close_run();
      }
    }
    close_run();
    if (runs.empty()) continue;

    // Cut at the runs' ends; parts alternate between fitting and not.
    std::vector<std::int64_t> cut_frames;
    for (const auto& [start, end] : runs) {
      if (start > first) cut_frames.push_back(start);
      if (end < workspace.End(t)) cut_frames.push_back(end);
    }
    std::vector<int> parts = {t};
    std::vector<char> bad = {0};
    for (const std::int64_t frame : cut_frames) {
      const int tail = workspace.Split(parts.back(), frame);
      cuts.push_back({workspace.source(t), frame});
      parts.push_back(tail);
      bad.push_back(0);
    }
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::int64_t start = workspace.First(parts[p]);
      bad[p] = std::any_of(runs.begin(), runs.end(), [&](const auto& run) { return run.first == start; });
      if (p == 0 && runs.front().first == first) bad[p] = 1;
    }
    // The label stays with the part the track was identified by, when it
    // is known; it is the fit that is in doubt, not the identification.
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (workspace.anchor_frame(parts[p]) >= 0 && bad[p]) {
        for (char& b : bad) b = !b;
        break;
      }
    }
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (bad[p]) {
        workspace.Unassign(parts[p]);
      } else if (workspace.label(parts[p]) != marker) {
        workspace.Assign(parts[p], marker);
      }
    }
  }
  return cuts;
}

}  // namespace opticap::triangulate

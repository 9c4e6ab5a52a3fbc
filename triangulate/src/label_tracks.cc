#include "opticap/triangulate/label_tracks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "label_pair_model.h"
#include "labelling_workspace.h"
#include "opticap/core/error.h"
#include "standing_identification.h"
#include "swap_detection.h"
#include "template_geometry.h"
#include "track_reidentification.h"
#include "window_identification.h"

namespace opticap::triangulate {
namespace {

// Growth and swap detection alternate until no track is cut.
constexpr int kMaxSwapRounds = 3;
// Identification goes on while an unlabelled track at least this long is
// left.
constexpr double kLongTrackS = 1.0;
// Two tracks are one marker twice when this share of the frames both are
// measured in has them within the duplicate distance.
constexpr double kDuplicateShare = 0.9;

void Require(bool condition, const std::string& message) {
  if (!condition) throw core::Error("labelling options: " + message);
}

// Marks the shorter of two tracks that stay within `distance_m` of each
// other over every frame both are measured in.
int MarkDuplicates(LabellingWorkspace& workspace, double distance_m) {
  std::map<std::pair<int, int>, int> close;
  std::vector<std::vector<int>> present(static_cast<std::size_t>(workspace.FrameCount()));
  for (int t = 0; t < workspace.TrackCount(); ++t) {
    for (std::int64_t f = workspace.First(t); f < workspace.End(t); ++f) {
      if (workspace.track(t).At(f) != nullptr) present[static_cast<std::size_t>(f)].push_back(t);
    }
  }
  const double distance2 = distance_m * distance_m;
  for (std::int64_t f = 0; f < workspace.FrameCount(); ++f) {
    const std::vector<int>& here = present[static_cast<std::size_t>(f)];
    for (std::size_t i = 0; i < here.size(); ++i) {
      const Eigen::Vector3d& p = workspace.track(here[i]).At(f)->p_in_world;
      for (std::size_t j = i + 1; j < here.size(); ++j) {
        if ((workspace.track(here[j]).At(f)->p_in_world - p).squaredNorm() <= distance2) {
          ++close[{here[i], here[j]}];
        }
      }
    }
  }
  int marked = 0;
  for (const auto& [pair, count] : close) {
    const auto [a, b] = pair;
    if (workspace.duplicate(a) || workspace.duplicate(b)) continue;
    int both = 0;
    for (std::int64_t f = std::max(workspace.First(a), workspace.First(b));
         f < std::min(workspace.End(a), workspace.End(b)); ++f) {
      both += workspace.track(a).At(f) != nullptr && workspace.track(b).At(f) != nullptr;
    }
    if (count < kDuplicateShare * both) continue;
    workspace.MarkDuplicate(workspace.present_count(a) >= workspace.present_count(b) ? b : a);
    ++marked;
  }
  return marked;
}

bool NeedsAnotherWindow(const LabellingWorkspace& workspace, const LabellingOptions& options) {
  std::vector<char> found(workspace.MarkerCount(), 0);
  const double long_track = kLongTrackS * workspace.RateHz();
  bool long_unlabelled = false;
  for (int t = 0; t < workspace.TrackCount(); ++t) {
    if (workspace.label(t) >= 0) {
      found[workspace.label(t)] = 1;
    } else if (!workspace.duplicate(t) && workspace.present_count(t) >= options.min_track_samples &&
               workspace.present_count(t) >= long_track) {
      long_unlabelled = true;
    }
  }
  return long_unlabelled || std::find(found.begin(), found.end(), 0) != found.end();
}

void FillReport(const LabellingWorkspace& workspace, const LabellingTemplate& labelling_template,
                std::size_t input_count, const std::vector<TrackCut>& cuts, LabellingReport& report) {
  report.track_labels.assign(input_count, {});
  std::vector<std::vector<int>> parts(input_count);
  for (int t = 0; t < workspace.TrackCount(); ++t) parts[static_cast<std::size_t>(workspace.source(t))].push_back(t);
  std::vector<char> found(workspace.MarkerCount(), 0);
  for (std::size_t i = 0; i < input_count; ++i) {
    std::sort(parts[i].begin(), parts[i].end(),
              [&](int a, int b) { return workspace.track(a).first_frame < workspace.track(b).first_frame; });
    bool labelled = false, duplicate = false;
    for (const int t : parts[i]) {
      const int marker = workspace.label(t);
      report.track_labels[i].push_back({workspace.track(t).first_frame, workspace.track(t).EndFrame(), marker});
      (marker >= 0 ? report.samples_labelled : report.samples_unlabelled) += workspace.present_count(t);
      if (marker >= 0) found[marker] = 1;
      labelled = labelled || marker >= 0;
      duplicate = duplicate || workspace.duplicate(t);
    }
    (labelled ? report.tracks_labelled : report.tracks_unlabelled) += 1;
    report.duplicate_tracks += !labelled && duplicate;
  }
  for (int m = 0; m < workspace.MarkerCount(); ++m) {
    if (!found[m]) report.markers_never_found.push_back(labelling_template.names[m]);
  }
  report.splits = static_cast<int>(cuts.size());
  for (const TrackCut& cut : cuts) {
    int before = -1, after = -1;
    for (const TrackLabelPart& part : report.track_labels[static_cast<std::size_t>(cut.source)]) {
      if (part.end_frame == cut.frame) before = part.marker;
      if (part.first_frame == cut.frame) after = part.marker;
    }
    report.swaps_detected += before != after;
  }
}

}  // namespace

void LabellingOptions::Check() const {
  Require(identification_window_s > 0.0 && std::isfinite(identification_window_s),
          "identification_window_s must be positive");
  Require(max_identification_windows >= 1, "max_identification_windows must be at least 1");
  Require(min_scale > 0.0 && min_scale <= 1.0 && max_scale >= 1.0 && std::isfinite(max_scale),
          "the scale range must hold 1 and be positive");
  Require(rigid_sd_m > 0.0 && std::isfinite(rigid_sd_m), "rigid_sd_m must be positive");
  Require(duplicate_distance_m >= 0.0 && std::isfinite(duplicate_distance_m), "duplicate_distance_m must be >= 0");
  Require(accept_cost > 0.0 && std::isfinite(accept_cost), "accept_cost must be positive");
  Require(ambiguity_ratio >= 1.0 && std::isfinite(ambiguity_ratio), "ambiguity_ratio must be at least 1");
  Require(max_continuity_gap_s >= 0.0 && std::isfinite(max_continuity_gap_s), "max_continuity_gap_s must be >= 0");
  Require(min_track_samples >= 1, "min_track_samples must be at least 1");
  Require(swap_z > 0.0 && std::isfinite(swap_z), "swap_z must be positive");
  Require(swap_tolerance_m >= 0.0 && std::isfinite(swap_tolerance_m), "swap_tolerance_m must be >= 0");
  Require(min_swap_frames >= 1, "min_swap_frames must be at least 1");
}

core::MarkerTrajectories LabelTracks(std::span<const Track> tracks, const LabellingTemplate& labelling_template,
                                     std::int64_t frame_count, double rate_hz, const LabellingOptions& options,
                                     LabellingReport* report) {
  options.Check();
  if (frame_count < 0 || frame_count > std::numeric_limits<int>::max()) {
    throw core::Error("labelling: frame count " + std::to_string(frame_count) + " out of range");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw core::Error("labelling: the rate must be positive");
  if (labelling_template.MarkerCount() == 0) throw core::Error("labelling: the template has no markers");

  LabellingWorkspace workspace(tracks, labelling_template.MarkerCount(), frame_count, rate_hz);
  MarkDuplicates(workspace, options.duplicate_distance_m);
  const TemplateGeometry geometry = AnalyseTemplate(labelling_template);

  double scale = 0.0;
  std::vector<IdentificationWindow> used;
  std::vector<TrackCut> cuts;
  // Standing poses first; windows of distances for what they leave.
  const bool standing = IdentifyFromStandingPoses(labelling_template, options, workspace) > 0;
  const auto window_length = static_cast<std::int64_t>(std::llround(options.identification_window_s * rate_hz));
  for (int w = 0; w < options.max_identification_windows; ++w) {
    if (w > 0 && !NeedsAnotherWindow(workspace, options)) break;
    if (w > 0 || !standing) {
      const std::optional<IdentificationWindow> window = ChooseIdentificationWindow(workspace, used, window_length);
      if (!window) break;
      used.push_back(*window);
      IdentifyInWindow(labelling_template, geometry, *window, options, workspace, scale);
    }
    for (int round = 0; round < kMaxSwapRounds; ++round) {
      GrowLabels(LabelPairModel::Learn(workspace), options, workspace);
      const std::vector<TrackCut> new_cuts =
          SplitSwappedTracks(labelling_template, LabelPairModel::Learn(workspace), options, workspace);
      if (new_cuts.empty()) break;
      cuts.insert(cuts.end(), new_cuts.begin(), new_cuts.end());
    }
  }

  core::MarkerTrajectories result(labelling_template.names, static_cast<int>(frame_count), rate_hz, 1);
  for (int t = 0; t < workspace.TrackCount(); ++t) {
    const int marker = workspace.label(t);
    if (marker < 0) continue;
    for (std::int64_t f = workspace.First(t); f < workspace.End(t); ++f) {
      const TrackSample* sample = workspace.track(t).At(f);
      if (sample == nullptr) continue;
      core::MarkerSample& out = result.At(static_cast<int>(f), marker);
      out.p_in_world = sample->p_in_world;
      out.residual_m = sample->residual_m;
      out.camera_mask = sample->camera_mask;
      out.state = core::SampleState::kMeasured;
    }
  }
  if (report != nullptr) {
    *report = LabellingReport{};
    report->identification_windows = static_cast<int>(used.size());
    report->scale = scale > 0.0 ? scale : 1.0;
    FillReport(workspace, labelling_template, tracks.size(), cuts, *report);
  }
  return result;
}

}  // namespace opticap::triangulate

#include "opticap/triangulate/take_reconstruction.h"

#include <algorithm>
#include <string>
#include <utility>

#include "opticap/core/error.h"
#include "opticap/triangulate/brute_force_reconstruct.h"

namespace opticap::triangulate {
namespace {

// Copies every measured sample of `track` with frames in [0, frame_count)
// into column `marker` of `take`.
void CopyTrack(const Track& track, std::int64_t first, std::int64_t end, int marker, core::MarkerTrajectories& take) {
  for (std::int64_t frame = std::max<std::int64_t>(first, 0); frame < std::min<std::int64_t>(end, take.FrameCount());
       ++frame) {
    const TrackSample* sample = track.At(frame);
    if (sample == nullptr) continue;
    core::MarkerSample& out = take.At(static_cast<int>(frame), marker);
    out.p_in_world = sample->p_in_world;
    out.residual_m = sample->residual_m;
    out.camera_mask = sample->camera_mask;
    out.state = core::SampleState::kMeasured;
  }
}

// The labelled columns of `labelled` followed by one "*<n>" column per
// unlabelled track part (or whole track without a labelling), n from 0.
core::MarkerTrajectories WithUnlabelled(const core::MarkerTrajectories& labelled, std::span<const Track> tracks,
                                        const std::vector<std::vector<TrackLabelPart>>& parts_of_track) {
  struct Part {
    std::size_t track;
    TrackLabelPart part;
  };
  std::vector<Part> unlabelled;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (t >= parts_of_track.size() || parts_of_track[t].empty()) {
      unlabelled.push_back({t, {tracks[t].first_frame, tracks[t].EndFrame(), -1}});
      continue;
    }
    for (const TrackLabelPart& part : parts_of_track[t]) {
      if (part.marker < 0) unlabelled.push_back({t, part});
    }
  }
  std::vector<std::string> names = labelled.Names();
  for (std::size_t i = 0; i < unlabelled.size(); ++i) {
    std::string name = "*";  // (appended, not "*" + …: gcc 12 warns falsely about the latter)
    name += std::to_string(i);
    names.push_back(std::move(name));
  }
  core::MarkerTrajectories take(std::move(names), labelled.FrameCount(), labelled.RateHz(), labelled.FirstFrame());
  for (int frame = 0; frame < labelled.FrameCount(); ++frame) {
    for (int marker = 0; marker < labelled.MarkerCount(); ++marker) take.At(frame, marker) = labelled.At(frame, marker);
  }
  for (std::size_t i = 0; i < unlabelled.size(); ++i) {
    const Part& part = unlabelled[i];
    CopyTrack(tracks[part.track], part.part.first_frame, part.part.end_frame, labelled.MarkerCount() + static_cast<int>(i),
              take);
  }
  return take;
}

}  // namespace

void TakeReconstructionOptions::Check() const {
  triangulation.Check();
  tracking.Check();
  labelling.Check();
  gap_filling.Check();
}

namespace {

TakeReconstructionOptions WithRigRate(TakeReconstructionOptions options, const core::Rig& rig) {
  if (rig.frame_rate_hz > 0.0) options.tracking.rate_hz = rig.frame_rate_hz;
  options.Check();
  return options;
}

}  // namespace

TakeReconstructor::TakeReconstructor(const core::Rig& rig, const TakeReconstructionOptions& options)
    : rig_(rig), options_(WithRigRate(options, rig)), tracker_(options_.tracking) {}

void TakeReconstructor::AddFrame(std::span<const core::CameraFrame> frames) {
  if (frames.size() != static_cast<std::size_t>(rig_.CameraCount())) {
    throw core::Error("reconstruction: a frame has " + std::to_string(frames.size()) + " camera frames, the rig " +
                      std::to_string(rig_.CameraCount()) + " cameras");
  }
  const std::int64_t frame = frames.front().frame;
  if (frames_ > 0 && frame <= last_frame_) {
    throw core::Error("reconstruction: frame " + std::to_string(frame) + " comes after frame " +
                      std::to_string(last_frame_));
  }
  if (frames_ == 0) first_frame_ = frame;
  last_frame_ = frame;
  ++frames_;
  const std::span<const Eigen::Vector3d> predictions = tracker_.Predict(frame);
  const FramePoints points = options_.correspondence == FrameCorrespondence::kBruteForce
                                 ? BruteForceReconstructFrame(rig_, frames, options_.triangulation)
                                 : ReconstructFrame(rig_, frames, predictions, options_.triangulation, &workspace_);
  frame_stats_ += points.stats;
  tracker_.Update(points);
}

TakeReconstruction TakeReconstructor::Finish(const LabellingTemplate* marker_set) {
  TakeReconstruction result;
  TakeReconstructionReport& report = result.report;
  report.frames = frames_ > 0 ? last_frame_ - first_frame_ + 1 : 0;
  report.camera_count = rig_.CameraCount();
  report.frame_stats = frame_stats_;

  // Tracks in frames from the first frame given.
  std::vector<Track> tracks = tracker_.Finish();
  report.tracking = tracker_.Report();
  for (Track& track : tracks) track.first_frame -= first_frame_;
  const double rate_hz = options_.tracking.rate_hz;

  if (marker_set != nullptr) {
    core::MarkerTrajectories labelled =
        LabelTracks(tracks, *marker_set, report.frames, rate_hz, options_.labelling, &report.labelling);
    std::vector<std::vector<int>> rigid_groups;
    for (const LabellingSegment& segment : marker_set->segments) rigid_groups.push_back(segment.markers);
    report.gap_filling = FillGaps(labelled, rigid_groups, options_.gap_filling);
    for (int marker = 0; marker < labelled.MarkerCount(); ++marker) {
      for (int frame = 0; frame < labelled.FrameCount(); ++frame) {
        if (labelled.At(frame, marker).Present()) {
          ++report.labelled_markers;
          break;
        }
      }
    }
    for (const std::string& name : report.labelling.markers_never_found) {
      report.warnings.push_back("marker " + name + " of the marker set was never found");
    }
    result.take = options_.keep_unlabelled ? WithUnlabelled(labelled, tracks, report.labelling.track_labels)
                                           : std::move(labelled);
  } else {
    core::MarkerTrajectories empty({}, static_cast<int>(report.frames), rate_hz);
    core::MarkerTrajectories unlabelled = WithUnlabelled(empty, tracks, {});
    report.gap_filling = FillGaps(unlabelled, {}, options_.gap_filling);
    result.take = std::move(unlabelled);
  }

  report.markers = result.take.MarkerCount();
  double residual_sum_m = 0.0;
  for (int frame = 0; frame < result.take.FrameCount(); ++frame) {
    for (int marker = 0; marker < result.take.MarkerCount(); ++marker) {
      const core::MarkerSample& sample = result.take.At(frame, marker);
      switch (sample.state) {
        case core::SampleState::kMeasured:
          ++report.measured_samples;
          residual_sum_m += sample.residual_m;
          break;
        case core::SampleState::kFilled:
          ++report.filled_samples;
          break;
        case core::SampleState::kMissing:
          ++report.missing_samples;
          break;
      }
    }
  }
  report.mean_residual_m = report.measured_samples > 0 ? residual_sum_m / report.measured_samples : 0.0;

  const FrameReconstructionStats& stats = report.frame_stats;
  if (stats.dropped_cameras > 0) {
    report.warnings.push_back(std::to_string(stats.dropped_cameras) + " camera frames were dropped");
  }
  if (stats.non_finite_centroids > 0) {
    report.warnings.push_back(std::to_string(stats.non_finite_centroids) +
                              " centroids with a position that is not finite were skipped");
  }
  if (stats.outside_image_centroids > 0) {
    report.warnings.push_back(std::to_string(stats.outside_image_centroids) +
                              " centroids outside their camera's image were skipped");
  }
  return result;
}

}  // namespace opticap::triangulate

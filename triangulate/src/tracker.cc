#include "opticap/triangulate/tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "opticap/core/error.h"
#include "opticap/triangulate/min_cost_assignment.h"

#include "polynomial_fit.h"

namespace opticap::triangulate {
namespace {

void CheckRange(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high)) {
    throw core::Error(std::string("tracker options: ") + name + " = " + std::to_string(value) + " is not in [" +
                      std::to_string(low) + ", " + std::to_string(high) + "]");
  }
}

// Displacement, per unit of acceleration, after k frames of an acceleration
// decaying with time constant tau frames: ∫∫ e^(−s/τ) = τ² (k/τ − 1 + e^(−k/τ)).
double DecayedAccelerationDisplacement(double k, double tau) {
  if (tau <= 0.0) return 0.0;
  const double x = k / tau;
  // For small x the closed form loses digits; its series is x²/2 − x³/6 + x⁴/24.
  if (x < 1e-3) return tau * tau * x * x * (0.5 - x / 6.0 + x * x / 24.0);
  return tau * tau * (x - 1.0 + std::exp(-x));
}

constexpr double kMetresPerMm = 1e-3;

}  // namespace

void TrackerOptions::Check() const {
  CheckRange("rate_hz", rate_hz, 1e-3, 1e6);
  CheckRange("fit_samples", fit_samples, 1, 1000);
  CheckRange("acceleration_decay_s", acceleration_decay_s, 0.0, 1e3);
  CheckRange("max_unseen_frames", max_unseen_frames, 0, 1e6);
  CheckRange("gate_mm", gate_mm, 1e-3, 1e4);
  CheckRange("gate_growth_mm_per_frame", gate_growth_mm_per_frame, 0.0, 1e4);
  CheckRange("max_speed_mps", max_speed_mps, 0.0, 1e3);
  CheckRange("max_acceleration_mps2", max_acceleration_mps2, 0.0, 1e6);
  CheckRange("jump_floor_mm", jump_floor_mm, 0.0, 1e4);
  CheckRange("min_track_samples", min_track_samples, 1, 1e9);
}

Tracker::Tracker(const TrackerOptions& options) : options_(options) { options_.Check(); }

Eigen::Vector3d Tracker::PredictAt(const LiveTrack& live, std::int64_t frame) const {
  const double k = static_cast<double>(frame - live.last_frame);
  const double tau = options_.acceleration_decay_s * options_.rate_hz;
  return live.p_in_world + live.velocity * k + live.acceleration * DecayedAccelerationDisplacement(k, tau);
}

double Tracker::GateM(const LiveTrack& live, std::int64_t frame) const {
  const double k = static_cast<double>(frame - live.last_frame);
  double gate_m = (options_.gate_mm + options_.gate_growth_mm_per_frame * (k - 1.0)) * kMetresPerMm;
  if (live.measured_count < 2) gate_m += options_.max_speed_mps * k / options_.rate_hz;
  return gate_m;
}

double Tracker::JumpLimitM(const LiveTrack& live, std::int64_t frame) const {
  const double t = static_cast<double>(frame - live.last_frame) / options_.rate_hz;
  double limit_m = options_.jump_floor_mm * kMetresPerMm + 0.5 * options_.max_acceleration_mps2 * t * t;
  if (live.measured_count < 2) limit_m += options_.max_speed_mps * t;
  return limit_m;
}

void Tracker::Fit(LiveTrack& live) {
  // The last fit_samples measured samples, newest first, at frame offsets
  // k ≤ 0 from the last one.
  const std::vector<TrackSample>& samples = live.track.samples;
  const int wanted = std::min(options_.fit_samples, live.measured_count);
  std::vector<double>& offsets = fit_offsets_;
  std::vector<Eigen::Vector3d>& positions = fit_positions_;
  offsets.clear();
  positions.clear();
  for (std::size_t i = samples.size(); i-- > 0 && static_cast<int>(offsets.size()) < wanted;) {
    if (!samples[i].present) continue;
    offsets.push_back(static_cast<double>(i) - static_cast<double>(samples.size() - 1));
    positions.push_back(samples[i].p_in_world);
  }
  // A line until there are 4 samples: a quadratic through three noisy
  // points gives an acceleration too noisy to use.
  const int n = static_cast<int>(offsets.size());
  const int degree = n >= 4 ? 2 : (n >= 2 ? 1 : 0);
  const PolynomialFit fit = FitPolynomial(offsets, positions, degree);
  live.p_in_world = fit.At(0.0);
  live.velocity = fit.Derivative(0.0);
  live.acceleration = fit.SecondDerivative(0.0);
}

void Tracker::Append(LiveTrack& live, const FramePoint& point, std::int64_t frame) {
  std::vector<TrackSample>& samples = live.track.samples;
  // Frames missed since the last measurement become gaps.
  samples.resize(static_cast<std::size_t>(frame - live.track.first_frame));
  samples.push_back(TrackSample{point.p_in_world, point.residual_m, point.camera_mask, true});
  live.last_frame = frame;
  ++live.measured_count;
  Fit(live);
}

void Tracker::StartTrack(const FramePoint& point, std::int64_t frame) {
  LiveTrack live;
  live.track.id = next_id_++;
  live.track.first_frame = frame;
  Append(live, point, frame);
  live_.push_back(std::move(live));
  ++report_.tracks_started;
}

std::span<const Eigen::Vector3d> Tracker::Predict(std::int64_t frame) {
  if (has_updated_ && frame <= last_update_frame_) {
    throw core::Error("tracker: frame " + std::to_string(frame) + " asked for after frame " +
                      std::to_string(last_update_frame_) + "; frames must increase");
  }
  if (has_prediction_ && frame == predicted_frame_) return predictions_;
  // End the tracks that have been unseen for longer than allowed by `frame`.
  // A track with one measurement may not coast: with no velocity its gate
  // would grow by max_speed_mps every frame and catch the points of others.
  const auto ends = std::stable_partition(live_.begin(), live_.end(), [&](const LiveTrack& live) {
    const std::int64_t max_unseen = live.measured_count < 2 ? 0 : options_.max_unseen_frames;
    return frame - live.last_frame <= max_unseen + 1;
  });
  for (auto it = ends; it != live_.end(); ++it) ended_.push_back(std::move(it->track));
  live_.erase(ends, live_.end());

  predictions_.clear();
  prediction_track_ids_.clear();
  for (const LiveTrack& live : live_) {
    predictions_.push_back(PredictAt(live, frame));
    prediction_track_ids_.push_back(live.track.id);
  }
  has_prediction_ = true;
  predicted_frame_ = frame;
  return predictions_;
}

void Tracker::Update(const FramePoints& points) {
  const std::int64_t frame = points.frame;
  if (has_updated_ && frame <= last_update_frame_) {
    throw core::Error("tracker: frame " + std::to_string(frame) + " given after frame " +
                      std::to_string(last_update_frame_) + "; frames must increase");
  }
  const bool predicted = has_prediction_ && predicted_frame_ == frame;
  if (!predicted) {
    for (const FramePoint& point : points.points) {
      if (point.prediction >= 0) {
        throw core::Error("tracker: a point of frame " + std::to_string(frame) +
                          " names a prediction, but no prediction was made for that frame");
      }
    }
    Predict(frame);
  }
  const std::size_t track_count = live_.size();
  for (const FramePoint& point : points.points) {
    if (point.prediction >= 0 && static_cast<std::size_t>(point.prediction) >= track_count) {
      throw core::Error("tracker: a point of frame " + std::to_string(frame) + " names prediction " +
                        std::to_string(point.prediction) + " of " + std::to_string(track_count));
    }
  }
  ++report_.frames;
  report_.points += static_cast<std::int64_t>(points.points.size());

  // Claims: the closest point naming each prediction continues its track.
  std::vector<int> claim(track_count, -1);
  std::vector<double> claim_distance_m(track_count, 0.0);
  std::vector<int> unclaimed;
  for (std::size_t i = 0; i < points.points.size(); ++i) {
    const FramePoint& point = points.points[i];
    if (!point.p_in_world.allFinite()) {
      ++report_.non_finite_points;
      continue;
    }
    if (point.prediction < 0) {
      unclaimed.push_back(static_cast<int>(i));
      continue;
    }
    const auto t = static_cast<std::size_t>(point.prediction);
    const double distance_m = (point.p_in_world - predictions_[t]).norm();
    if (claim[t] >= 0) {
      ++report_.duplicate_claims;
      if (distance_m >= claim_distance_m[t]) {
        unclaimed.push_back(static_cast<int>(i));
        continue;
      }
      unclaimed.push_back(claim[t]);
    }
    claim[t] = static_cast<int>(i);
    claim_distance_m[t] = distance_m;
  }

  // Continue the claimed tracks, or end those whose point jumped.
  std::vector<char> ended(track_count, 0);
  std::vector<char> continued(track_count, 0);
  for (std::size_t t = 0; t < track_count; ++t) {
    if (claim[t] < 0) continue;
    if (claim_distance_m[t] > JumpLimitM(live_[t], frame)) {
      ended[t] = 1;
      ++report_.jump_splits;
      unclaimed.push_back(claim[t]);
      continue;
    }
    Append(live_[t], points.points[static_cast<std::size_t>(claim[t])], frame);
    continued[t] = 1;
    ++report_.continued_by_prediction;
  }
  std::sort(unclaimed.begin(), unclaimed.end());

  // Pair unclaimed points with the open tracks within their gates, least
  // summed squared distance to the predictions first; every pair inside a
  // gate costs less than none (cost d² − G², G the widest gate), so the
  // assignment never leaves a point and a track apart that it could pair.
  // Only the points and tracks with at least one pair in a gate enter it.
  const std::vector<FramePoint>& frame_points = points.points;
  std::vector<std::size_t> open_tracks;
  std::vector<double> gates_m;
  double widest_gate_m = options_.gate_mm * kMetresPerMm;
  for (std::size_t t = 0; t < track_count; ++t) {
    if (continued[t] || ended[t]) continue;
    open_tracks.push_back(t);
    gates_m.push_back(GateM(live_[t], frame));
    widest_gate_m = std::max(widest_gate_m, gates_m.back());
  }
  struct GatedPair {
    std::size_t row;  // index into rows
    std::size_t open;  // index into open_tracks
    double cost;
  };
  std::vector<int> rows;  // point indices
  std::vector<GatedPair> gated;
  std::vector<int> col_of_open(open_tracks.size(), -1);
  for (int p : unclaimed) {
    const std::size_t row = rows.size();
    for (std::size_t c = 0; c < open_tracks.size(); ++c) {
      const double distance_m = (frame_points[p].p_in_world - predictions_[open_tracks[c]]).norm();
      if (distance_m < gates_m[c]) {
        gated.push_back(GatedPair{row, c, distance_m * distance_m - widest_gate_m * widest_gate_m});
      }
    }
    if (!gated.empty() && gated.back().row == row) rows.push_back(p);
  }
  std::vector<std::size_t> cols;  // indices into open_tracks
  for (const GatedPair& pair : gated) {
    if (col_of_open[pair.open] >= 0) continue;
    col_of_open[pair.open] = static_cast<int>(cols.size());
    cols.push_back(pair.open);
  }
  std::vector<char> point_taken(frame_points.size(), 0);
  if (!rows.empty()) {
    Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()),
                                                 static_cast<Eigen::Index>(cols.size()));
    for (const GatedPair& pair : gated) cost(static_cast<Eigen::Index>(pair.row), col_of_open[pair.open]) = pair.cost;
    const std::vector<int> col_of_row = MinCostAssignment(cost);
    for (std::size_t row = 0; row < rows.size(); ++row) {
      const int col = col_of_row[row];
      if (col < 0 || !(cost(static_cast<Eigen::Index>(row), col) < 0.0)) continue;
      const std::size_t t = open_tracks[cols[static_cast<std::size_t>(col)]];
      Append(live_[t], frame_points[rows[row]], frame);
      point_taken[rows[row]] = 1;
      ++report_.continued_by_gate;
    }
  }

  // Retire the split tracks, then start a track for every point left over.
  std::size_t kept = 0;
  for (std::size_t t = 0; t < track_count; ++t) {
    if (ended[t]) {
      ended_.push_back(std::move(live_[t].track));
    } else {
      if (kept != t) live_[kept] = std::move(live_[t]);
      ++kept;
    }
  }
  live_.resize(kept);
  for (int p : unclaimed) {
    if (!point_taken[p]) StartTrack(frame_points[p], frame);
  }

  has_updated_ = true;
  last_update_frame_ = frame;
  // The predictions were indexed by the tracks as they were before this frame.
  has_prediction_ = false;
  predictions_.clear();
  prediction_track_ids_.clear();
}

std::vector<Track> Tracker::Finish() {
  for (LiveTrack& live : live_) ended_.push_back(std::move(live.track));
  live_.clear();
  std::vector<Track> tracks;
  for (Track& track : ended_) {
    const auto measured = std::count_if(track.samples.begin(), track.samples.end(),
                                        [](const TrackSample& sample) { return sample.present; });
    if (measured < options_.min_track_samples) {
      ++report_.tracks_dropped;
      continue;
    }
    tracks.push_back(std::move(track));
  }
  ended_.clear();
  std::sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  report_.tracks_kept += static_cast<std::int64_t>(tracks.size());
  has_updated_ = false;
  has_prediction_ = false;
  predictions_.clear();
  prediction_track_ids_.clear();
  return tracks;
}

}  // namespace opticap::triangulate

#pragma once
// Tracking of unlabelled 3D points: links each frame's reconstructed points
// into tracks (one marker followed over time), predicting where every live
// track will be in the next frame and keeping tracks alive through short
// occlusions. The per-frame loop is
//
//   predictions = tracker.Predict(frame);         // where the live tracks will be
//   points = ReconstructFrame(..., predictions);  // point.prediction: track it continues
//   tracker.Update(points);
//   ...
//   tracks = tracker.Finish();

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/triangulate/frame_points.h"
#include "opticap/triangulate/track.h"

namespace opticap::triangulate {

struct TrackerOptions {
  double rate_hz = 120.0;  // frame rate of the take

  // Prediction. A quadratic fitted by least squares to a track's last
  // `fit_samples` measurements gives its position p, velocity v and
  // acceleration a at its last measured frame (a straight line while it has
  // fewer than 4, its only position while it has one). The prediction t
  // seconds later is constant velocity plus an acceleration that dies away
  // with time constant τ = acceleration_decay_s:
  //   p(t) = p + v t + a τ² (t/τ − 1 + e^(−t/τ))
  // which is p + v t + a t²/2 for t ≪ τ and stops bending after a few τ, so
  // that a coasting track is not thrown off by a noisy acceleration.
  // τ = 0 gives constant velocity.
  int fit_samples = 6;
  double acceleration_decay_s = 0.05;

  // A track survives this many frames in a row without a point (coasting on
  // its prediction); the next frame it is ended. 10 frames = 83 ms at 120 Hz.
  // A track with a single measurement does not coast: unless the next frame
  // continues it, it ends (with no velocity its gate would widen by
  // max_speed_mps every frame and catch the points of other tracks).
  int max_unseen_frames = 10;

  // Gate for handing a point found without a prediction to a live track not
  // continued this frame: the point must be within
  //   gate_mm + gate_growth_mm_per_frame · (k − 1)
  // of the track's prediction, k = frames since the track was last seen (1
  // for a track seen in the previous frame). A track with a single
  // measurement has no velocity yet, so max_speed_mps · k / rate_hz is added.
  double gate_mm = 15.0;
  double gate_growth_mm_per_frame = 5.0;
  double max_speed_mps = 8.0;

  // Physical plausibility of a point that claims to continue a track (its
  // `prediction` index): farther from the prediction than
  //   jump_floor_mm + ½ · max_acceleration_mps2 · (k / rate_hz)²
  // (plus the max_speed_mps term for a track with one measurement) would
  // need a change of acceleration no marker makes, so the track is ended
  // there and the point is handled as one found without a prediction,
  // rather than joining two markers into one track.
  double max_acceleration_mps2 = 150.0;
  double jump_floor_mm = 5.0;

  // Tracks with fewer measured samples than this are dropped by Finish():
  // ghosts that live one or two frames.
  int min_track_samples = 3;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

// What a tracker did, counted over its run.
struct TrackerReport {
  std::int64_t frames = 0;               // calls of Update
  std::int64_t points = 0;               // points given to Update
  std::int64_t continued_by_prediction = 0;  // points that continued the track they named
  std::int64_t continued_by_gate = 0;    // points handed to a live track by the assignment
  std::int64_t duplicate_claims = 0;     // points naming a prediction another, closer point took
  std::int64_t jump_splits = 0;          // tracks ended because their point jumped implausibly
  std::int64_t non_finite_points = 0;    // points ignored for a NaN or infinite position
  std::int64_t tracks_started = 0;
  std::int64_t tracks_dropped = 0;       // shorter than min_track_samples, dropped by Finish
  std::int64_t tracks_kept = 0;          // returned by Finish
};

class Tracker {
 public:
  // Throws core::Error when the options are out of range.
  explicit Tracker(const TrackerOptions& options = {});

  // The predicted positions in world of the tracks live at `frame`, and, in
  // PredictionTrackIds(), the id of each one's track. Tracks unseen for more
  // than max_unseen_frames (for more than none, with one measurement) are
  // ended first. `frame` must be later than the last frame given to Update;
  // asking twice for one frame gives the same answer. The span is valid
  // until the next call of Predict, Update or Finish.
  std::span<const Eigen::Vector3d> Predict(std::int64_t frame);
  std::span<const int> PredictionTrackIds() const { return prediction_track_ids_; }

  // Takes one frame of points. A point with prediction ≥ 0 continues the
  // track of that prediction (from Predict(points.frame)), unless another
  // point naming it is closer or the step is implausible (see
  // TrackerOptions). The other points are paired one to one with the live
  // tracks not continued this frame, within their gates, by a global
  // minimum-cost assignment (Hungarian method) on d² − G² per pair (d the
  // distance to the prediction, G the widest gate of the frame), so that a
  // pair inside a gate always beats no pair and near pairs beat far ones;
  // the points left over start new tracks. A track without a point this frame coasts. Frames must
  // come in increasing order (gaps allowed; a frame without points is fine);
  // Predict(points.frame) is called here when it has not been.
  // Throws core::Error for a frame out of order or a prediction index that
  // Predict(points.frame) did not give.
  void Update(const FramePoints& points);

  // Ends every track and returns those with at least min_track_samples
  // measured samples, ordered by id, each starting and ending with a
  // measured sample (coasting at the end is not kept). The tracker is then
  // empty and takes frames from any index again; Report() keeps counting.
  std::vector<Track> Finish();

  // Tracks currently live (seen within max_unseen_frames of the last frame).
  int LiveTrackCount() const { return static_cast<int>(live_.size()); }
  const TrackerReport& Report() const { return report_; }
  const TrackerOptions& Options() const { return options_; }

 private:
  // A track being followed, with its motion at its last measurement in
  // frame units (metres, metres per frame, metres per frame²).
  struct LiveTrack {
    Track track;
    std::int64_t last_frame = 0;
    int measured_count = 0;
    Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  };

  Eigen::Vector3d PredictAt(const LiveTrack& live, std::int64_t frame) const;
  double GateM(const LiveTrack& live, std::int64_t frame) const;
  double JumpLimitM(const LiveTrack& live, std::int64_t frame) const;
  void Append(LiveTrack& live, const FramePoint& point, std::int64_t frame);
  void Fit(LiveTrack& live);
  void StartTrack(const FramePoint& point, std::int64_t frame);

  TrackerOptions options_;
  int next_id_ = 0;
  bool has_updated_ = false;
  std::int64_t last_update_frame_ = 0;
  bool has_prediction_ = false;
  std::int64_t predicted_frame_ = 0;
  std::vector<LiveTrack> live_;
  std::vector<Track> ended_;
  // Predictions of frame predicted_frame_, one per element of live_, in order.
  std::vector<Eigen::Vector3d> predictions_;
  std::vector<int> prediction_track_ids_;
  TrackerReport report_;
  // Scratch of Fit, kept to spare allocations.
  std::vector<double> fit_offsets_;
  std::vector<Eigen::Vector3d> fit_positions_;
};

}  // namespace opticap::triangulate

#include "opticap/triangulate/tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

constexpr double kRateHz = 120.0;
constexpr int kFrames = 240;
constexpr int kMarkers = 41;
constexpr int kGhost = -1;  // truth id of a ghost point

// A smooth path: what the whole subject does (walking forward at 1.5 m/s
// with a sway and a bob), a site on the body, two sinusoids per axis, and
// for the two members of a crossing pair an opposite swing along x that
// makes them pass 20 mm apart (±10 mm in z) at 1 m/s relative speed.
struct Path {
  Eigen::Vector3d site = Eigen::Vector3d::Zero();
  Eigen::Vector3d amplitude[2];
  Eigen::Vector3d omega[2];
  Eigen::Vector3d phase[2];
  double crossing_sign = 0.0;  // 0 for a marker not in a pair, ±1 for the two members
  double crossing_phase = 0.0;

  static constexpr double kCrossingAmplitudeM = 0.1;
  static constexpr double kCrossingOmega = 2.0 * std::numbers::pi * 0.8;
  static constexpr double kCrossingHalfGapM = 0.01;

  Eigen::Vector3d At(double t) const {
    Eigen::Vector3d p(1.5 * t, 0.3 * std::sin(std::numbers::pi * t), 0.03 * std::sin(4.0 * std::numbers::pi * t));
    p += site;
    for (int k = 0; k < 2; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] += amplitude[k][axis] * std::sin(omega[k][axis] * t + phase[k][axis]);
      }
    }
    p.x() += crossing_sign * kCrossingAmplitudeM * std::sin(kCrossingOmega * t + crossing_phase);
    p.z() += crossing_sign * kCrossingHalfGapM;
    return p;
  }
  // Frames (rounded down) of the pair's closest approaches.
  std::vector<int> CrossingFrames() const {
    std::vector<int> frames;
    for (int n = 0; n < 10; ++n) {
      const double t = (n * std::numbers::pi - crossing_phase) / kCrossingOmega;
      if (t >= 0.0 && t * kRateHz < kFrames) frames.push_back(static_cast<int>(t * kRateHz));
    }
    return frames;
  }
};

struct Scene {
  std::vector<Path> paths;                  // one per marker
  std::vector<std::vector<char>> visible;   // [marker][frame]
  std::vector<FramePoints> frames;          // the input of the tracker
  std::vector<std::vector<int>> truth_ids;  // [frame][point]: marker or kGhost
  int ghost_points = 0;
  int pairs = 0;
};

// 41 markers on 36 sites 0.35 m apart (five sites hold a crossing pair),
// 0.3 mm noise, 1–8-frame occlusions (three per marker at random, plus one
// or both members of each pair hidden across crossings), and 40 ghosts of
// 1–2 frames at random places at least 0.1 m from every marker.
Scene MakeScene(std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double low, double high) { return low + (high - low) * unit(random); };
  Scene scene;
  const int kPairs = 5;
  scene.pairs = kPairs;
  for (int site = 0; site < 36; ++site) {
    Path path;
    path.site = Eigen::Vector3d(uniform(-0.05, 0.05), 0.35 * (site % 6 - 2.5), 0.3 + 0.35 * (site / 6));
    for (int k = 0; k < 2; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        path.amplitude[k][axis] = uniform(0.0, 0.05);
        path.omega[k][axis] = 2.0 * std::numbers::pi * uniform(0.5, 2.5);
        path.phase[k][axis] = uniform(0.0, 2.0 * std::numbers::pi);
      }
    }
    if (site < kPairs) {
      // Starting far apart (sin = ±1 at t = 0), first crossing between 0.2 s and 0.3 s.
      path.crossing_phase = std::numbers::pi / 2.0 + 0.3 * site;
      path.crossing_sign = 1.0;
      scene.paths.push_back(path);
      path.crossing_sign = -1.0;
    }
    scene.paths.push_back(path);
  }

  scene.visible.assign(kMarkers, std::vector<char>(kFrames, 1));
  auto hide = [&](int marker, int first, int last) {
    for (int f = std::max(first, 0); f <= std::min(last, kFrames - 1); ++f) scene.visible[marker][f] = 0;
  };
  // Around the crossings of a pair: one member hidden for 8 frames across
  // the first, both for 5 frames (one frame apart) across the second, one
  // for 3 across the third. Random occlusions keep 12 frames away from the
  // crossings, where two long ones together would leave the predictions
  // (≈ 20 mm off after 8 frames of this motion) unable to tell the pair apart.
  std::vector<std::vector<int>> crossings(kMarkers);
  for (int pair = 0; pair < kPairs; ++pair) {
    const std::vector<int> frames = scene.paths[2 * pair].CrossingFrames();
    crossings[2 * pair] = crossings[2 * pair + 1] = frames;
    if (frames.size() >= 1) hide(2 * pair, frames[0] - 4, frames[0] + 3);
    if (frames.size() >= 2) {
      hide(2 * pair, frames[1] - 2, frames[1] + 2);
      hide(2 * pair + 1, frames[1] - 3, frames[1] + 1);
    }
    if (frames.size() >= 3) hide(2 * pair + 1, frames[2] - 1, frames[2] + 1);
  }
  for (int marker = 0; marker < kMarkers; ++marker) {
    int placed = 0;
    while (placed < 3) {
      const int length = 1 + static_cast<int>(unit(random) * 8.0);
      const int first = 5 + static_cast<int>(unit(random) * (kFrames - 15));
      const int last = first + length - 1;
      // Not next to another occlusion (the gap would grow past 8 frames).
      bool clear = true;
      for (int f = first - 1; f <= last + 1; ++f) clear = clear && scene.visible[marker][f];
      for (int crossing : crossings[marker]) clear = clear && (last < crossing - 12 || first > crossing + 12);
      if (!clear) continue;
      hide(marker, first, last);
      ++placed;
    }
  }

  // Ghosts: (frame, position, drift per frame).
  std::multimap<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> ghosts;
  for (int g = 0; g < 40; ++g) {
    const int first = static_cast<int>(unit(random) * (kFrames - 2));
    const int length = unit(random) < 0.5 ? 1 : 2;
    const double t = first / kRateHz;
    Eigen::Vector3d p_in_world;
    bool clear = false;
    while (!clear) {
      p_in_world = Eigen::Vector3d(1.5 * t + uniform(-0.3, 0.3), uniform(-1.2, 1.2), uniform(0.1, 2.3));
      clear = true;
      for (int f = first; f < first + length; ++f) {
        for (const Path& path : scene.paths) clear = clear && (path.At(f / kRateHz) - p_in_world).norm() > 0.1;
      }
    }
    const Eigen::Vector3d drift(uniform(-0.005, 0.005), uniform(-0.005, 0.005), uniform(-0.005, 0.005));
    for (int k = 0; k < length; ++k) ghosts.emplace(first + k, std::make_pair(p_in_world + k * drift, drift));
  }

  std::normal_distribution<double> noise_m(0.0, 0.0003);
  for (int f = 0; f < kFrames; ++f) {
    FramePoints points;
    points.frame = f;
    std::vector<int> ids;
    for (int marker = 0; marker < kMarkers; ++marker) {
      if (!scene.visible[marker][f]) continue;
      FramePoint point;
      point.p_in_world = scene.paths[marker].At(f / kRateHz) +
                         Eigen::Vector3d(noise_m(random), noise_m(random), noise_m(random));
      point.residual_m = 0.0002;
      point.camera_mask = 0x7;
      points.points.push_back(point);
      ids.push_back(marker);
    }
    const auto [begin, end] = ghosts.equal_range(f);
    for (auto it = begin; it != end; ++it) {
      FramePoint point;
      point.p_in_world = it->second.first;
      points.points.push_back(point);
      ids.push_back(kGhost);
      ++scene.ghost_points;
    }
    // The tracker must not depend on the order the reconstruction lists points in.
    std::vector<std::size_t> order(ids.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), random);
    FramePoints shuffled;
    shuffled.frame = f;
    std::vector<int> shuffled_ids;
    for (std::size_t i : order) {
      shuffled.points.push_back(points.points[i]);
      shuffled_ids.push_back(ids[i]);
    }
    scene.frames.push_back(std::move(shuffled));
    scene.truth_ids.push_back(std::move(shuffled_ids));
  }
  return scene;
}

enum class Reconstruction {
  kNoPredictions,    // every point comes with prediction = -1: the tracker's assignment does it all
  kNearestPrediction,  // each prediction is claimed by the nearest point within 10 mm, as ReconstructFrame does
};

// Marks, in the manner of a reconstruction that searches near the
// predictions first, each point with the prediction it was found at.
void ClaimPredictions(std::span<const Eigen::Vector3d> predictions, FramePoints& points) {
  struct Candidate {
    double distance_m;
    std::size_t point;
    int prediction;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < points.points.size(); ++i) {
    for (std::size_t j = 0; j < predictions.size(); ++j) {
      const double distance_m = (points.points[i].p_in_world - predictions[j]).norm();
      if (distance_m < 0.010) candidates.push_back(Candidate{distance_m, i, static_cast<int>(j)});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.distance_m < b.distance_m; });
  std::vector<char> taken(predictions.size(), 0);
  for (const Candidate& candidate : candidates) {
    FramePoint& point = points.points[candidate.point];
    if (point.prediction >= 0 || taken[static_cast<std::size_t>(candidate.prediction)]) continue;
    point.prediction = candidate.prediction;
    taken[static_cast<std::size_t>(candidate.prediction)] = 1;
  }
}

std::vector<Track> RunTracker(const Scene& scene, Reconstruction reconstruction, Tracker& tracker) {
  for (FramePoints points : scene.frames) {
    const std::span<const Eigen::Vector3d> predictions = tracker.Predict(points.frame);
    EXPECT_EQ(predictions.size(), tracker.PredictionTrackIds().size());
    if (reconstruction == Reconstruction::kNearestPrediction) ClaimPredictions(predictions, points);
    tracker.Update(points);
  }
  return tracker.Finish();
}

struct Score {
  int swaps = 0;                 // changes of truth id between consecutive measured samples of a track
  int ghost_samples_kept = 0;    // ghost points in the returned tracks
  int marker_samples_lost = 0;   // visible marker points in no returned track
  int fragmented_markers = 0;    // markers followed by more than one track
  int longest_gap_frames = 0;    // longest run of !present inside a returned track
};

Score ScoreTracks(const Scene& scene, const std::vector<Track>& tracks) {
  Score score;
  auto truth_of = [&](std::int64_t frame, const Eigen::Vector3d& p_in_world) {
    const FramePoints& points = scene.frames[static_cast<std::size_t>(frame)];
    for (std::size_t i = 0; i < points.points.size(); ++i) {
      if (points.points[i].p_in_world == p_in_world) return scene.truth_ids[static_cast<std::size_t>(frame)][i];
    }
    ADD_FAILURE() << "a track sample matches no input point in frame " << frame;
    return kGhost;
  };
  std::vector<std::set<int>> tracks_of_marker(kMarkers);
  int marker_samples_kept = 0;
  for (const Track& track : tracks) {
    EXPECT_TRUE(track.samples.front().present);
    EXPECT_TRUE(track.samples.back().present);
    int previous = -2;
    int gap = 0;
    for (std::size_t i = 0; i < track.samples.size(); ++i) {
      const TrackSample& sample = track.samples[i];
      if (!sample.present) {
        score.longest_gap_frames = std::max(score.longest_gap_frames, ++gap);
        continue;
      }
      gap = 0;
      const int id = truth_of(track.first_frame + static_cast<std::int64_t>(i), sample.p_in_world);
      if (id == kGhost) {
        ++score.ghost_samples_kept;
      } else {
        ++marker_samples_kept;
        tracks_of_marker[static_cast<std::size_t>(id)].insert(track.id);
      }
      if (previous != -2 && id != previous) ++score.swaps;
      previous = id;
    }
  }
  int marker_samples = 0;
  for (const auto& frames_visible : scene.visible) {
    marker_samples += static_cast<int>(std::count(frames_visible.begin(), frames_visible.end(), 1));
  }
  score.marker_samples_lost = marker_samples - marker_samples_kept;
  for (const auto& ids : tracks_of_marker) score.fragmented_markers += ids.size() > 1 ? 1 : 0;
  return score;
}

class TrackerScene : public ::testing::TestWithParam<Reconstruction> {};

TEST_P(TrackerScene, KeepsIdentityThroughCrossingsAndOcclusionsAndDropsGhosts) {
  constexpr int kScenes = 10;
  Score total;
  TrackerReport reports;
  int ghost_points = 0;
  int tracks_returned = 0;
  for (int seed = 1; seed <= kScenes; ++seed) {
    const Scene scene = MakeScene(static_cast<std::uint32_t>(seed));
    Tracker tracker;
    const std::vector<Track> tracks = RunTracker(scene, GetParam(), tracker);
    const Score score = ScoreTracks(scene, tracks);
    EXPECT_EQ(score.swaps, 0) << "scene " << seed;
    EXPECT_EQ(score.ghost_samples_kept, 0) << "scene " << seed;
    EXPECT_EQ(score.marker_samples_lost, 0) << "scene " << seed;
    EXPECT_EQ(score.fragmented_markers, 0) << "scene " << seed;
    EXPECT_EQ(tracks.size(), static_cast<std::size_t>(kMarkers)) << "scene " << seed;
    EXPECT_EQ(score.longest_gap_frames, 8) << "scene " << seed;  // the longest occlusion, survived
    total.swaps += score.swaps;
    total.ghost_samples_kept += score.ghost_samples_kept;
    total.fragmented_markers += score.fragmented_markers;
    ghost_points += scene.ghost_points;
    tracks_returned += static_cast<int>(tracks.size());
    const TrackerReport& report = tracker.Report();
    reports.continued_by_prediction += report.continued_by_prediction;
    reports.continued_by_gate += report.continued_by_gate;
    reports.tracks_dropped += report.tracks_dropped;
    reports.jump_splits += report.jump_splits;
  }
  std::printf("%d scenes of %d markers: %d tracks, %d swaps, %d fragmented markers, %d ghost points (%d kept, "
              "%lld short tracks dropped); points continuing by prediction %lld, by gate %lld; jump splits %lld\n",
              kScenes, kMarkers, tracks_returned, total.swaps, total.fragmented_markers, ghost_points,
              total.ghost_samples_kept, static_cast<long long>(reports.tracks_dropped),
              static_cast<long long>(reports.continued_by_prediction),
              static_cast<long long>(reports.continued_by_gate), static_cast<long long>(reports.jump_splits));
  EXPECT_EQ(reports.jump_splits, 0);
  EXPECT_GT(reports.tracks_dropped, 0);
}

INSTANTIATE_TEST_SUITE_P(Reconstructions, TrackerScene,
                         ::testing::Values(Reconstruction::kNoPredictions, Reconstruction::kNearestPrediction),
                         [](const auto& info) {
                           return info.param == Reconstruction::kNoPredictions ? "NoPredictions" : "NearestPrediction";
                         });

// A frame of points at the given positions, found without predictions.
FramePoints PointsOf(std::int64_t frame, std::vector<Eigen::Vector3d> positions = {}) {
  FramePoints points;
  points.frame = frame;
  for (const Eigen::Vector3d& p_in_world : positions) {
    FramePoint point;
    point.p_in_world = p_in_world;
    points.points.push_back(point);
  }
  return points;
}

// How far the prediction strays while a track coasts: each marker of five
// scenes followed for 20 frames from several starts, then left unseen.
TEST(Tracker, PredictionErrorWhileCoastingStaysInsideTheGate) {
  constexpr int kCoast = 10;
  std::vector<double> sum2(kCoast + 1, 0.0);
  int runs = 0;
  std::mt19937 random(5);
  std::normal_distribution<double> noise_m(0.0, 0.0003);
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const Scene scene = MakeScene(seed);
    for (const Path& path : scene.paths) {
      for (int start = 0; start + 20 + kCoast < kFrames; start += 37) {
        Tracker tracker;
        for (int f = start; f < start + 20; ++f) {
          tracker.Predict(f);
          tracker.Update(PointsOf(f, {path.At(f / kRateHz) +
                                      Eigen::Vector3d(noise_m(random), noise_m(random), noise_m(random))}));
        }
        for (int k = 1; k <= kCoast; ++k) {
          const int f = start + 19 + k;
          const std::span<const Eigen::Vector3d> predictions = tracker.Predict(f);
          ASSERT_EQ(predictions.size(), 1u);
          sum2[k] += (predictions[0] - path.At(f / kRateHz)).squaredNorm();
        }
        ++runs;
      }
    }
  }
  const TrackerOptions options;
  std::printf("prediction RMS error (mm) after k frames unseen, %d runs:", runs);
  for (int k = 1; k <= kCoast; ++k) {
    const double rms_m = std::sqrt(sum2[k] / runs);
    std::printf(" k=%d %.1f", k, rms_m * 1e3);
    // Well inside the gate a returning point must fall in (at least 2.5 σ).
    EXPECT_LT(2.5 * rms_m * 1e3, options.gate_mm + options.gate_growth_mm_per_frame * (k - 1)) << "k = " << k;
  }
  std::printf("\n");
}

// The frame of one point moving at a constant 1.5 m/s along x.
FramePoints MovingPoint(std::int64_t frame, int prediction = -1) {
  FramePoints points;
  points.frame = frame;
  FramePoint point;
  point.p_in_world = Eigen::Vector3d(1.5 * static_cast<double>(frame) / kRateHz, 0.2, 1.0);
  point.prediction = prediction;
  points.points.push_back(point);
  return points;
}

std::vector<Track> TrackWithGap(int gap_frames, double* worst_prediction_error_m) {
  Tracker tracker;
  *worst_prediction_error_m = 0.0;
  for (std::int64_t frame = 0; frame < 40 + gap_frames; ++frame) {
    const bool seen = frame < 20 || frame >= 20 + gap_frames;
    const std::span<const Eigen::Vector3d> predictions = tracker.Predict(frame);
    if (frame > 1 && !predictions.empty()) {
      *worst_prediction_error_m = std::max(*worst_prediction_error_m,
                                           (predictions[0] - MovingPoint(frame).points[0].p_in_world).norm());
    }
    tracker.Update(seen ? MovingPoint(frame) : PointsOf(frame));
  }
  return tracker.Finish();
}

TEST(Tracker, SurvivesMaxUnseenFramesAndEndsAfter) {
  const int max_unseen = TrackerOptions{}.max_unseen_frames;
  double error_m = 0.0;
  const std::vector<Track> survived = TrackWithGap(max_unseen, &error_m);
  ASSERT_EQ(survived.size(), 1u);
  EXPECT_EQ(survived[0].first_frame, 0);
  EXPECT_EQ(survived[0].samples.size(), static_cast<std::size_t>(40 + max_unseen));
  EXPECT_EQ(survived[0].At(20), nullptr);
  EXPECT_NE(survived[0].At(20 + max_unseen), nullptr);
  // Straight-line motion is predicted exactly, coasting included.
  EXPECT_LT(error_m, 1e-9);

  const std::vector<Track> ended = TrackWithGap(max_unseen + 1, &error_m);
  ASSERT_EQ(ended.size(), 2u);
  EXPECT_EQ(ended[0].first_frame, 0);
  EXPECT_EQ(ended[0].EndFrame(), 20);  // trimmed at its last measurement, the coasting not kept
  EXPECT_EQ(ended[1].first_frame, 21 + max_unseen);
}

TEST(Tracker, PredictsConstantAccelerationWhenItDoesNotDecay) {
  TrackerOptions options;
  options.acceleration_decay_s = 1e3;  // τ ≫ the gap: constant acceleration
  Tracker tracker(options);
  auto at = [](std::int64_t frame) {
    const double t = static_cast<double>(frame) / kRateHz;
    return Eigen::Vector3d(1.0 * t + 4.0 * t * t, -0.5 * t, 1.0 - 2.0 * t * t);
  };
  for (std::int64_t frame = 0; frame < 10; ++frame) {
    tracker.Predict(frame);
    tracker.Update(PointsOf(frame, {at(frame)}));
  }
  // Ten frames unseen: the prediction bends with the acceleration (constant
  // velocity would be 0.14 m off here).
  const std::span<const Eigen::Vector3d> predictions = tracker.Predict(19);
  ASSERT_EQ(predictions.size(), 1u);
  EXPECT_LT((predictions[0] - at(19)).norm(), 1e-6);
}

TEST(Tracker, EndsATrackWhoseClaimedPointJumps) {
  Tracker tracker;
  for (std::int64_t frame = 0; frame < 10; ++frame) {
    tracker.Predict(frame);
    tracker.Update(MovingPoint(frame, frame == 0 ? -1 : 0));
  }
  ASSERT_EQ(tracker.Predict(10).size(), 1u);
  FramePoints jumped = MovingPoint(10, 0);
  jumped.points[0].p_in_world.y() += 0.03;  // 30 mm in one frame: 4300 m/s² off the prediction
  tracker.Update(jumped);
  for (std::int64_t frame = 11; frame < 15; ++frame) {
    const std::span<const Eigen::Vector3d> predictions = tracker.Predict(frame);
    ASSERT_EQ(predictions.size(), 1u);  // the old track ended at once, the new one lives
    FramePoints points = MovingPoint(frame, 0);
    points.points[0].p_in_world.y() += 0.03;
    tracker.Update(points);
  }
  EXPECT_EQ(tracker.Report().jump_splits, 1);
  const std::vector<Track> tracks = tracker.Finish();
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].EndFrame(), 10);
  EXPECT_EQ(tracks[1].first_frame, 10);
  EXPECT_EQ(tracks[1].samples.size(), 5u);
}

TEST(Tracker, TheCloserOfTwoPointsNamingOnePredictionContinuesIt) {
  Tracker tracker;
  for (std::int64_t frame = 0; frame < 5; ++frame) {
    tracker.Predict(frame);
    tracker.Update(MovingPoint(frame));
  }
  tracker.Predict(5);
  FramePoints points = MovingPoint(5, 0);
  FramePoint farther = points.points[0];
  farther.p_in_world.z() += 0.004;
  points.points.insert(points.points.begin(), farther);
  tracker.Update(points);
  EXPECT_EQ(tracker.Report().duplicate_claims, 1);
  EXPECT_EQ(tracker.Report().tracks_started, 2);
  EXPECT_EQ(tracker.LiveTrackCount(), 2);
  const std::vector<Track> tracks = tracker.Finish();
  ASSERT_EQ(tracks.size(), 1u);  // the new one has one sample: dropped
  EXPECT_EQ(tracks[0].samples.back().p_in_world, MovingPoint(5).points[0].p_in_world);
}

TEST(Tracker, RejectsFramesOutOfOrderAndUnknownPredictions) {
  Tracker tracker;
  tracker.Update(PointsOf(3));  // an empty frame is fine
  EXPECT_THROW(tracker.Predict(3), core::Error);
  EXPECT_THROW(tracker.Update(PointsOf(2)), core::Error);
  tracker.Update(MovingPoint(4));
  EXPECT_THROW(tracker.Update(MovingPoint(5, 0)), core::Error);  // no Predict(5) yet
  ASSERT_EQ(tracker.Predict(5).size(), 1u);
  EXPECT_EQ(tracker.PredictionTrackIds()[0], 0);
  EXPECT_THROW(tracker.Update(MovingPoint(5, 1)), core::Error);
  FramePoints not_finite = MovingPoint(6);
  not_finite.points[0].p_in_world.x() = std::numeric_limits<double>::quiet_NaN();
  tracker.Update(not_finite);
  EXPECT_EQ(tracker.Report().non_finite_points, 1);
}

TEST(TrackerOptions, CheckRejectsOutOfRangeValues) {
  EXPECT_NO_THROW(TrackerOptions{}.Check());
  auto with = [](auto change) {
    TrackerOptions options;
    change(options);
    return options;
  };
  EXPECT_THROW(with([](TrackerOptions& o) { o.rate_hz = 0.0; }).Check(), core::Error);
  EXPECT_THROW(with([](TrackerOptions& o) { o.fit_samples = 0; }).Check(), core::Error);
  EXPECT_THROW(with([](TrackerOptions& o) { o.max_unseen_frames = -1; }).Check(), core::Error);
  EXPECT_THROW(with([](TrackerOptions& o) { o.gate_mm = std::nan(""); }).Check(), core::Error);
  EXPECT_THROW(with([](TrackerOptions& o) { o.acceleration_decay_s = -1.0; }).Check(), core::Error);
  EXPECT_THROW(with([](TrackerOptions& o) { o.min_track_samples = 0; }).Check(), core::Error);
  EXPECT_THROW(Tracker(with([](TrackerOptions& o) { o.max_speed_mps = -1.0; })), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate

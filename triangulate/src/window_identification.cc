#include "window_identification.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "label_pair_model.h"
#include "opticap/triangulate/segment_placement.h"
#include "track_distances.h"
#include "track_reidentification.h"

namespace opticap::triangulate {
namespace {

// Costs below are sums of squared normalised residuals: 1 is a residual at
// its tolerance.
constexpr int kMaxWindowSamples = 120;
constexpr double kMinUsablePresence = 0.6;     // a usable track is seen in this much of a window
constexpr double kMinCandidatePresence = 0.3;  // a candidate for a label, in this much
constexpr int kMinSharedSamples = 6;
constexpr std::int64_t kMaxPairSamples = 400;   // frames two tracks' distance is measured at
constexpr double kMovingSdM = 0.05;
constexpr double kFloorQuantile = 0.02;            // tracks moving this much make a window fully informative

// Seeds.
constexpr double kSeedScaleLow = 0.5;           // a seed's own scale (its markers may sit elsewhere)
constexpr double kSeedScaleHigh = 2.0;
constexpr double kPatternTolerance = 0.2;       // RMS of log distance ratios (placements differ)
constexpr double kCrouch = 0.6;                 // a seed may be this much lower than upright, scaled
constexpr double kStretch = 1.05;
constexpr double kSeedSizeTolerance = 0.35;     // log ratio of a seed's spread to its height's scale
constexpr double kMinSeedHeightM = 0.1;
constexpr double kMaxSeedTurnCos = 0.0;
constexpr double kHeightSpreadTolerance = 0.08;  // log ratio between seeds' height ratios  // seeds turned more than 90° against each other are wrong
constexpr double kOrientationWeight = 6.0;      // × (1 − fraction of frames the right way round)²
constexpr double kSeedMissingCost = 10.0;
constexpr double kSeedSpreadTolerance = 0.15;   // log ratio of seed distances to the common scale
constexpr double kScaleLimitTolerance = 0.1;
constexpr double kOwnScaleTolerance = 0.25;     // log ratio of a seed's own scale to the common one
constexpr int kSeedCandidates = 16;
constexpr double kOrderingMargin = 3.0;
constexpr double kMaxSeedPattern = 16.0;        // a pattern worse than 4 tolerances is no seed
constexpr int kOrientedCliques = 80;            // cliques whose orientation is judged
constexpr double kMinVerticalSeparationM = 0.1;

// Segments down and up the tree.
constexpr double kMarkerMissingCost = 4.0;
constexpr double kMaxUnaryCost = 12.0;
constexpr int kCandidatesPerMarker = 5;
constexpr double kMaxSegmentCost = 5.0;
constexpr double kMaxLoneMarkerCost = 2.0;
constexpr double kMinSideOffsetM = 0.03;        // template markers this far off the midline have a side
constexpr double kMinChiralVolumeM3 = 2e-5;
constexpr int kMinOrientationSamples = 5;
constexpr std::size_t kOrientationSamples = 24;  // frames a seed's orientation is judged at
constexpr int kPlacementPasses = 6;
constexpr double kAmbiguityMargin = 1.0;
constexpr double kPi = 3.141592653589793;
constexpr double kTurnMarginRad = 20.0 * kPi / 180.0;  // beyond the joints' limits
constexpr double kMinTurnArmM = 0.02;
constexpr double kTypicalTurnRad = 100.0 * kPi / 180.0;
constexpr double kStandInPositionM = 0.1;
constexpr double kMirrorToleranceM = 0.08;  // a mirror image this near (scaled) is a mirror partner
constexpr double kMinJointSideOffsetM = 0.04;
constexpr double kPivotNoiseM = 0.005;   // a marker's distance to its pivot is this noisy
constexpr double kPivotPriorM = 0.05;    // the subject's joint is about this near the template's
constexpr double kJointSideWeight = 3.0;      // a rival assignment must cost this much more

struct WindowView {
  std::vector<std::int64_t> frames;
  std::vector<int> candidates;  // workspace tracks
  std::vector<PointSeries> candidate_series;
  std::vector<PointSeries> marker_series;  // per template marker, from labelled tracks
  std::vector<char> marker_known;          // labelled somewhere in the window
  std::vector<char> used;                  // per candidate: labelled here
};

bool Overlaps(const IdentificationWindow& a, const IdentificationWindow& b) {
  return a.first < b.end && b.first < a.end;
}

std::vector<std::int64_t> SampleFrames(const IdentificationWindow& window) {
  const std::int64_t length = window.end - window.first;
  const std::int64_t step = std::max<std::int64_t>(1, (length + kMaxWindowSamples - 1) / kMaxWindowSamples);
  std::vector<std::int64_t> frames;
  for (std::int64_t f = window.first; f < window.end; f += step) frames.push_back(f);
  return frames;
}

PointSeries SeriesOfTrack(const Track& track, const std::vector<std::int64_t>& frames) {
  PointSeries series(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (const TrackSample* sample = track.At(frames[i])) {
      series.p[i] = sample->p_in_world;
      series.ok[i] = 1;
    }
  }
  return series;
}

PointSeries SeriesOfLabel(const LabellingWorkspace& workspace, int marker, const std::vector<std::int64_t>& frames) {
  PointSeries series(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (const Eigen::Vector3d* p = workspace.LabelledAt(marker, frames[i])) {
      series.p[i] = *p;
      series.ok[i] = 1;
    }
  }
  return series;
}

WindowView MakeView(const LabellingWorkspace& workspace, const IdentificationWindow& window,
                    const LabellingOptions& options) {
  WindowView view;
  view.frames = SampleFrames(window);
  const double samples = static_cast<double>(view.frames.size());
  for (int t = 0; t < workspace.TrackCount(); ++t) {
    if (workspace.label(t) >= 0 || workspace.duplicate(t)) continue;
    if (workspace.present_count(t) < options.min_track_samples) continue;
    if (workspace.End(t) <= window.first || workspace.First(t) >= window.end) continue;
    PointSeries series = SeriesOfTrack(workspace.track(t), view.frames);
    if (series.PresentCount() < std::max(2.0, kMinCandidatePresence * samples)) continue;
    view.candidates.push_back(t);
    view.candidate_series.push_back(std::move(series));
  }
  view.used.assign(view.candidates.size(), 0);
  for (int m = 0; m < workspace.MarkerCount(); ++m) {
    view.marker_series.push_back(SeriesOfLabel(workspace, m, view.frames));
    view.marker_known.push_back(view.marker_series.back().PresentCount() > 0);
  }
  return view;
}

double Squared(double x) { return x * x; }

// Identification inside one window: the seeds, then the walk over the tree.
class WindowIdentifier {
 public:
  WindowIdentifier(const LabellingTemplate& labelling_template, const TemplateGeometry& geometry,
                   const IdentificationWindow& window, const LabellingOptions& options,
                   LabellingWorkspace& workspace, double& scale)
      : template_(labelling_template),
        geometry_(geometry),
        window_(window),
        options_(options),
        workspace_(workspace),
        scale_(scale),
        view_(MakeView(workspace, window, options)) {
    const int n = static_cast<int>(view_.candidates.size());
    pair_stats_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), CandidatePairStats{});
    pair_known_.assign(pair_stats_.size(), 0);
  }

  void Run() {
    if (view_.candidates.empty()) return;
    FindFloor();
    IdentifySeeds();
    if (!(scale_ > 0.0)) scale_ = std::clamp(1.0, options_.min_scale, options_.max_scale);
    GrowAndRefresh();
    WalkTree();
  }

 private:
  // ---- shared helpers -------------------------------------------------

  // The floor: near the lowest of the window's markers (the feet); the
  // template's at its lowest marker.
  void FindFloor() {
    std::vector<double> z;
    for (const PointSeries& series : view_.candidate_series) {
      for (std::size_t i = 0; i < series.size(); ++i) {
        if (series.ok[i]) z.push_back(series.p[i].z());
      }
    }
    for (const PointSeries& series : view_.marker_series) {
      for (std::size_t i = 0; i < series.size(); ++i) {
        if (series.ok[i]) z.push_back(series.p[i].z());
      }
    }
    if (!z.empty()) {
      const auto at = z.begin() + static_cast<std::ptrdiff_t>(kFloorQuantile * static_cast<double>(z.size() - 1));
      std::nth_element(z.begin(), at, z.end());
      floor_z_ = *at;
    }
    template_floor_ = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : template_.reference_in_world) template_floor_ = std::min(template_floor_, p.z());
  }

  // Two candidates' distance over all the frames both are measured in, and
  // how often both are seen in the window.
  struct CandidatePairStats {
    DistanceStats span;
    int window_count = 0;
  };

  const CandidatePairStats& PairStats(int a, int b) {
    const std::size_t n = view_.candidates.size();
    const std::size_t index = static_cast<std::size_t>(std::min(a, b)) * n + static_cast<std::size_t>(std::max(a, b));
    if (!pair_known_[index]) {
      pair_stats_[index].span = TrackDistance(view_.candidates[a], view_.candidates[b]);
      pair_stats_[index].window_count = SeriesDistance(view_.candidate_series[a], view_.candidate_series[b]).count;
      pair_known_[index] = 1;
    }
    return pair_stats_[index];
  }

  const DistanceStats& CandidatePair(int a, int b) { return PairStats(a, b).span; }

  bool SeenTogether(int a, int b) {
    return PairStats(a, b).window_count >= MinShared(view_.candidate_series[a], view_.candidate_series[b]);
  }

  // The distance between two tracks over all the frames both are measured
  // in, not only the window's: rigidity shows best over a long time.
  // Robust (median and MAD): a part of a track that went to another marker
  // (a swap) does not spoil it.
  DistanceStats TrackDistance(int a, int b) const {
    const std::int64_t first = std::max(workspace_.First(a), workspace_.First(b));
    const std::int64_t end = std::min(workspace_.End(a), workspace_.End(b));
    std::vector<double> distances;
    const std::int64_t step = std::max<std::int64_t>(1, (end - first) / kMaxPairSamples);
    for (std::int64_t f = first; f < end; f += step) {
      const TrackSample* p = workspace_.track(a).At(f);
      const TrackSample* q = workspace_.track(b).At(f);
      if (p != nullptr && q != nullptr) distances.push_back((p->p_in_world - q->p_in_world).norm());
    }
    const RobustStats robust = RobustStatsOf(distances);
    DistanceStats stats;
    stats.count = robust.count;
    stats.mean = robust.median;
    stats.sd = robust.sd;
    return stats;
  }

  int MinShared(const PointSeries& a, const PointSeries& b) const {
    return std::max(kMinSharedSamples,
                    static_cast<int>(0.3 * std::min(a.PresentCount(), b.PresentCount())));
  }

  // Whether the label is free over the whole of the candidate's track (it
  // may be held outside the window).
  bool Free(int candidate, int marker) const {
    const int track = view_.candidates[candidate];
    return workspace_.LabelFree(marker, workspace_.First(track), workspace_.End(track));
  }

  void Commit(int candidate, int marker) {
    const int track = view_.candidates[candidate];
    workspace_.Assign(track, marker);
    const std::int64_t middle = (window_.first + window_.end) / 2;
    workspace_.SetAnchorFrame(track, std::clamp(middle, workspace_.First(track), workspace_.End(track) - 1));
    view_.used[candidate] = 1;
    PointSeries& series = view_.marker_series[marker];
    const PointSeries& piece = view_.candidate_series[candidate];
    for (std::size_t i = 0; i < series.size(); ++i) {
      if (!piece.ok[i]) continue;
      series.p[i] = piece.p[i];
      series.ok[i] = 1;
    }
    view_.marker_known[marker] = 1;
  }

  const Eigen::Vector3d& Reference(int marker) const { return template_.reference_in_world[marker]; }

  // ---- seeds ------------------------------------------------------------

  struct SeedCandidate {
    std::vector<int> candidates;  // per seed marker
    double cost = 0.0;
    double own_scale = 1.0;
  };

  // A group of markers standing for one seed in the consistency check:
  // their centroid over the window and in the reference pose.
  struct SeedGroup {
    PointSeries centroid;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    // world_from_reference at the orientation samples (every `stride`-th),
    // where the group's markers are all seen.
    std::vector<std::optional<Eigen::Matrix3d>> rotation;
    // Median height above the floor against the template's (0: unknown).
    double height_ratio = 0.0;
  };

  // Whether two candidates are seen together long enough to be compared.
  bool Together(int a, int b) { return SeenTogether(a, b); }

  bool Rigid(int a, int b) {
    return SeenTogether(a, b) && CandidatePair(a, b).sd < options_.rigid_sd_m;
  }

  // Fraction of the window's frames in which the proper rotation carrying
  // the reference points onto the observed ones keeps the reference's up
  // (world Z) pointing up.
  double UprightFraction(const std::vector<int>& markers, const std::vector<const PointSeries*>& series) {
    int upright = 0, total = 0;
    std::vector<Eigen::Vector3d> reference, observed;
    const std::size_t stride = std::max<std::size_t>(1, view_.frames.size() / kOrientationSamples);
    for (std::size_t i = 0; i < view_.frames.size(); i += stride) {
      reference.clear();
      observed.clear();
      for (std::size_t k = 0; k < markers.size(); ++k) {
        if (!series[k]->ok[i]) continue;
        reference.push_back(Reference(markers[k]));
        observed.push_back(series[k]->p[i]);
      }
      const auto placement = FitSegmentPlacement(reference, observed, 1.0, true);
      if (!placement) continue;
      ++total;
      upright += placement->world_from_reference(2, 2) > 0.0;
    }
    return total >= kMinOrientationSamples ? static_cast<double>(upright) / total : 0.5;
  }

  void CollectCliques(const std::vector<int>& pool, std::size_t size, std::vector<int>& current, std::size_t from,
                      std::vector<std::vector<int>>& cliques) {
    if (current.size() == size) {
      cliques.push_back(current);
      return;
    }
    for (std::size_t i = from; i < pool.size(); ++i) {
      bool rigid = true;
      for (const int member : current) rigid = rigid && Rigid(member, pool[i]);
      if (!rigid) continue;
      current.push_back(pool[i]);
      CollectCliques(pool, size, current, i + 1, cliques);
      current.pop_back();
    }
  }

  // `fixed`: seeds found already, which candidates are judged with too
  // (null: none).
  std::vector<SeedCandidate> SeedCandidates(int segment, const std::vector<SeedGroup>* fixed) {
    const std::vector<int>& markers = geometry_.seed_markers[segment];
    const std::size_t k = markers.size();
    std::vector<int> pool;
    for (int c = 0; c < static_cast<int>(view_.candidates.size()); ++c) {
      if (!view_.used[c]) pool.push_back(c);
    }
    std::vector<std::vector<int>> cliques;
    std::vector<int> current;
    CollectCliques(pool, k, current, 0, cliques);

    // The distance pattern first (cheap), for every ordering of every
    // clique; orientation only for the cliques whose pattern fits best.
    std::vector<double> reference_log;
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = i + 1; j < k; ++j) {
        reference_log.push_back(std::log(std::max(1e-6, (Reference(markers[i]) - Reference(markers[j])).norm())));
      }
    }
    struct Ordering {
      std::vector<int> order;
      double pattern;
      double own_scale;
    };
    struct CliqueFit {
      std::vector<Ordering> orderings;  // those within kOrientationWeight of the best
      double best_pattern;
      double stature;  // height and size cost
    };
    Eigen::Vector3d reference_centroid = Eigen::Vector3d::Zero();
    for (const int m : markers) reference_centroid += Reference(m);
    reference_centroid /= static_cast<double>(k);
    const double reference_height = std::max(kMinSeedHeightM, reference_centroid.z() - template_floor_);
    std::vector<CliqueFit> fits;
    for (std::vector<int>& clique : cliques) {
      std::sort(clique.begin(), clique.end());
      std::vector<Ordering> orderings;
      double best_pattern = std::numeric_limits<double>::infinity();
      std::vector<int> order = clique;
      do {
        double sum = 0.0, sum2 = 0.0;
        std::size_t pair = 0;
        for (std::size_t i = 0; i < k; ++i) {
          for (std::size_t j = i + 1; j < k; ++j, ++pair) {
            const double log_ratio = std::log(std::max(1e-6, CandidatePair(order[i], order[j]).mean)) -
                                     reference_log[pair];
            sum += log_ratio;
            sum2 += log_ratio * log_ratio;
          }
        }
        const double mean = sum / static_cast<double>(pair);
        const double own_scale = std::exp(mean);
        if (own_scale < kSeedScaleLow || own_scale > kSeedScaleHigh) continue;
        const double pattern =
            Squared(std::sqrt(std::max(0.0, sum2 / static_cast<double>(pair) - mean * mean)) / kPatternTolerance);
        if (pattern > kMaxSeedPattern) continue;
        best_pattern = std::min(best_pattern, pattern);
        orderings.push_back({order, pattern, own_scale});
      } while (std::next_permutation(order.begin(), order.end()));
      std::erase_if(orderings, [&](const Ordering& o) { return o.pattern > best_pattern + kOrientationWeight; });
      if (orderings.empty()) continue;
      // Stature: an upright subject carries its pelvis and head about as high
      // above its feet as the template does, scaled, and a seed's size
      // agrees with that height.
      std::vector<double> heights;
      for (std::size_t i = 0; i < view_.frames.size(); ++i) {
        double z = 0.0;
        bool all = true;
        for (const int c : clique) {
          all = all && view_.candidate_series[c].ok[i];
          if (all) z += view_.candidate_series[c].p[i].z();
        }
        if (all) heights.push_back(z / static_cast<double>(k) - floor_z_);
      }
      if (heights.size() < static_cast<std::size_t>(kMinSharedSamples)) continue;
      const double height_ratio = std::max(1e-3, RobustStatsOf(heights).median / reference_height);
      const double low = kCrouch * options_.min_scale, high = kStretch * options_.max_scale;
      double stature = 0.0;
      if (height_ratio < low) stature += Squared(std::log(height_ratio / low) / kScaleLimitTolerance);
      if (height_ratio > high) stature += Squared(std::log(height_ratio / high) / kScaleLimitTolerance);
      const double own_scale = orderings.front().own_scale;
      stature += Squared(std::log(own_scale / std::clamp(height_ratio, low, high)) / kSeedSizeTolerance);
      for (Ordering& ordering : orderings) ordering.pattern += stature;
      fits.push_back({std::move(orderings), best_pattern, stature});
    }
    if (fixed != nullptr && !fixed->empty()) {
      // With seeds found already, how each clique sits with them (its best
      // ordering's centroid, height and turn) decides which are judged on.
      for (CliqueFit& fit : fits) {
        double best = std::numeric_limits<double>::infinity();
        for (const Ordering& ordering : fit.orderings) {
          SeedCandidate candidate{ordering.order, 0.0, ordering.own_scale};
          std::vector<SeedGroup> groups = *fixed;
          groups.push_back(GroupOfCandidate(segment, candidate));
          double scale = scale_ > 0.0 ? scale_ : candidate.own_scale;
          best = std::min(best, ordering.pattern - fit.stature + Consistency(groups, scale));
        }
        fit.stature += best - fit.best_pattern;
      }
    }
    std::sort(fits.begin(), fits.end(), [](const CliqueFit& a, const CliqueFit& b) {
      return a.best_pattern + a.stature < b.best_pattern + b.stature;
    });
    if (fits.size() > static_cast<std::size_t>(kOrientedCliques)) fits.resize(kOrientedCliques);

    // Per clique, every ordering nearly as good as its best: a shape may fit
    // turned round as well (front for back), which only the other seeds
    // can tell.
    std::vector<SeedCandidate> result;
    for (const CliqueFit& fit : fits) {
      std::vector<SeedCandidate> oriented;
      double best = std::numeric_limits<double>::infinity();
      for (const Ordering& ordering : fit.orderings) {
        std::vector<const PointSeries*> series;
        for (const int c : ordering.order) series.push_back(&view_.candidate_series[c]);
        const double upright = UprightFraction(markers, series);
        const double cost = ordering.pattern + kOrientationWeight * Squared(1.0 - upright);
        oriented.push_back({ordering.order, cost, ordering.own_scale});
        best = std::min(best, cost);
      }
      for (SeedCandidate& candidate : oriented) {
        if (candidate.cost <= best + kOrderingMargin) result.push_back(std::move(candidate));
      }
    }
    std::sort(result.begin(), result.end(),
              [](const SeedCandidate& a, const SeedCandidate& b) { return a.cost < b.cost; });
    return result;
  }

  SeedGroup GroupOf(const std::vector<int>& markers, const std::vector<const PointSeries*>& series) const {
    SeedGroup group;
    group.centroid = PointSeries(view_.frames.size());
    for (const int m : markers) group.reference += Reference(m);
    group.reference /= static_cast<double>(markers.size());
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      bool all = true;
      for (const PointSeries* s : series) {
        all = all && s->ok[i];
        if (all) sum += s->p[i];
      }
      if (!all) continue;
      group.centroid.p[i] = sum / static_cast<double>(series.size());
      group.centroid.ok[i] = 1;
    }
    std::vector<double> heights;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (group.centroid.ok[i]) heights.push_back(group.centroid.p[i].z() - floor_z_);
    }
    const double reference_height = group.reference.z() - template_floor_;
    if (heights.size() >= static_cast<std::size_t>(kMinSharedSamples) && reference_height >= kMinSeedHeightM) {
      group.height_ratio = std::max(1e-3, RobustStatsOf(heights).median / reference_height);
    }
    group.rotation.assign(view_.frames.size(), std::nullopt);
    if (markers.size() < 3) return group;
    std::vector<Eigen::Vector3d> reference, observed;
    for (const int m : markers) reference.push_back(Reference(m));
    const std::size_t stride = std::max<std::size_t>(1, view_.frames.size() / kOrientationSamples);
    for (std::size_t i = 0; i < view_.frames.size(); i += stride) {
      if (!group.centroid.ok[i]) continue;
      observed.clear();
      for (const PointSeries* s : series) observed.push_back(s->p[i]);
      if (const auto placement = FitSegmentPlacement(reference, observed, 1.0, true)) {
        group.rotation[i] = placement->world_from_reference;
      }
    }
    return group;
  }

  // Consistency of seed groups with each other and the common scale they
  // imply (`scale` out, when not known yet).
  double Consistency(const std::vector<SeedGroup>& groups, double& scale) const {
    struct Link {
      double log_ratio;
      double vertical;  // fraction of frames in the template's vertical order; -1 unknown
    };
    std::vector<Link> links;
    double cost = 0.0;
    for (std::size_t a = 0; a < groups.size(); ++a) {
      for (std::size_t b = a + 1; b < groups.size(); ++b) {
        // The trunk and the head face about the same way: a seed turned
        // round (front for back) against another is wrong.
        int turned = 0, compared = 0;
        for (std::size_t i = 0; i < view_.frames.size(); ++i) {
          if (!groups[a].rotation[i] || !groups[b].rotation[i]) continue;
          const Eigen::Matrix3d relative = groups[a].rotation[i]->transpose() * *groups[b].rotation[i];
          ++compared;
          turned += (relative.trace() - 1.0) / 2.0 < kMaxSeedTurnCos;
        }
        if (compared >= kMinOrientationSamples) {
          cost += kOrientationWeight * Squared(static_cast<double>(turned) / compared);
        }
        const double reference = (groups[a].reference - groups[b].reference).norm();
        if (reference < kMinVerticalSeparationM) continue;
        std::vector<double> ratios;
        int ordered = 0, counted = 0;
        const double reference_dz = groups[a].reference.z() - groups[b].reference.z();
        for (std::size_t i = 0; i < view_.frames.size(); ++i) {
          if (!groups[a].centroid.ok[i] || !groups[b].centroid.ok[i]) continue;
          ratios.push_back((groups[a].centroid.p[i] - groups[b].centroid.p[i]).norm() / reference);
          if (std::abs(reference_dz) >= kMinVerticalSeparationM) {
            ++counted;
            ordered += (groups[a].centroid.p[i].z() - groups[b].centroid.p[i].z()) * reference_dz > 0.0;
          }
        }
        if (ratios.size() < static_cast<std::size_t>(kMinSharedSamples)) continue;
        const double median = RobustStatsOf(ratios).median;
        if (!(median > 0.0)) continue;
        links.push_back({std::log(median), counted > 0 ? static_cast<double>(ordered) / counted : -1.0});
      }
    }
    // Upright, every seed stands as high above the feet as the template's,
    // scaled alike; their heights set the scale when it is not known.
    double log_heights = 0.0;
    int heights = 0;
    for (std::size_t a = 0; a < groups.size(); ++a) {
      if (!(groups[a].height_ratio > 0.0)) continue;
      log_heights += std::log(groups[a].height_ratio);
      ++heights;
      for (std::size_t b = a + 1; b < groups.size(); ++b) {
        if (groups[b].height_ratio > 0.0) {
          cost += Squared(std::log(groups[a].height_ratio / groups[b].height_ratio) / kHeightSpreadTolerance);
        }
      }
    }
    // The scale, when not known: from the seeds' distances to each other,
    // or else their heights.
    const bool known = scale_ > 0.0;
    if (!known && !links.empty()) {
      double sum = 0.0;
      for (const Link& link : links) sum += link.log_ratio;
      scale = std::exp(sum / static_cast<double>(links.size()));
    } else if (!known && heights > 0) {
      scale = std::exp(log_heights / heights);
    }
    const double log_scale = std::log(known ? scale_ : scale);
    for (const Link& link : links) {
      cost += Squared((link.log_ratio - log_scale) / kSeedSpreadTolerance);
      if (link.vertical >= 0.0) cost += kOrientationWeight * Squared(1.0 - link.vertical);
    }
    if (!known) {
      const double clamped = std::clamp(scale, options_.min_scale, options_.max_scale);
      cost += Squared((log_scale - std::log(clamped)) / kScaleLimitTolerance);
    }
    return cost;
  }

  double GroupsCost(const std::vector<SeedGroup>& groups, const std::vector<const SeedCandidate*>& chosen,
                    double& scale) const {
    double cost = Consistency(groups, scale);
    for (const SeedCandidate* candidate : chosen) {
      cost += candidate->cost + Squared(std::log(candidate->own_scale / scale) / kOwnScaleTolerance);
    }
    return cost;
  }

  SeedGroup GroupOfCandidate(int segment, const SeedCandidate& candidate) const {
    std::vector<const PointSeries*> series;
    for (const int c : candidate.candidates) series.push_back(&view_.candidate_series[c]);
    return GroupOf(geometry_.seed_markers[segment], series);
  }

  // Seeds with more markers first (their shapes say more); each tier is
  // chosen together, and judged with the tiers before it.
  void IdentifySeeds() {
    std::vector<int> pending;
    std::vector<SeedGroup> fixed;
    for (int s = 0; s < template_.SegmentCount(); ++s) {
      if (!geometry_.seed[s]) continue;
      const std::vector<int>& markers = geometry_.seed_markers[s];
      std::vector<int> known;
      std::vector<const PointSeries*> series;
      for (const int m : markers) {
        if (!view_.marker_known[m]) continue;
        known.push_back(m);
        series.push_back(&view_.marker_series[m]);
      }
      if (known.empty()) {
        pending.push_back(s);
      } else {
        fixed.push_back(GroupOf(known, series));
      }
    }
    std::stable_sort(pending.begin(), pending.end(), [&](int a, int b) {
      return geometry_.seed_markers[a].size() > geometry_.seed_markers[b].size();
    });
    for (std::size_t begin = 0; begin < pending.size();) {
      std::size_t end = begin;
      while (end < pending.size() && geometry_.seed_markers[pending[end]].size() ==
                                         geometry_.seed_markers[pending[begin]].size()) {
        ++end;
      }
      IdentifySeedTier(std::vector<int>(pending.begin() + static_cast<std::ptrdiff_t>(begin),
                                        pending.begin() + static_cast<std::ptrdiff_t>(end)),
                       fixed);
      begin = end;
    }
  }

  void IdentifySeedTier(const std::vector<int>& tier, std::vector<SeedGroup>& fixed) {
    const bool context = !fixed.empty() && scale_ > 0.0;
    if (context) ComputePlacements();
    std::vector<std::vector<SeedCandidate>> candidates;
    for (const int s : tier) {
      std::vector<SeedCandidate> all = SeedCandidates(s, context ? &fixed : nullptr);
      if (context) {
        // Left and right of the seeds already placed.
        for (SeedCandidate& candidate : all) {
          for (std::size_t k = 0; k < candidate.candidates.size(); ++k) {
            candidate.cost += SideCost(AncestorSide(s), candidate.candidates[k], geometry_.seed_markers[s][k]) +
                              MirrorCost(AncestorSide(s), candidate.candidates[k], geometry_.seed_markers[s][k]);
          }
        }
        // Rank by how well each fits with the seeds already found too.
        std::vector<std::pair<double, std::size_t>> ranked;
        for (std::size_t i = 0; i < all.size(); ++i) {
          std::vector<SeedGroup> groups = fixed;
          groups.push_back(GroupOfCandidate(s, all[i]));
          double scale = scale_;
          ranked.push_back({GroupsCost(groups, {&all[i]}, scale), i});
        }
        std::sort(ranked.begin(), ranked.end());
        std::vector<SeedCandidate> best;
        for (std::size_t i = 0; i < ranked.size() && best.size() < static_cast<std::size_t>(kSeedCandidates); ++i) {
          best.push_back(all[ranked[i].second]);
        }
        all = std::move(best);
      } else if (all.size() > static_cast<std::size_t>(kSeedCandidates)) {
        all.resize(kSeedCandidates);
      }
      candidates.push_back(std::move(all));
    }

    // Every combination of one candidate (or none) per seed of the tier, no
    // track used twice.
    std::vector<std::vector<SeedGroup>> tier_groups(tier.size());
    for (std::size_t p = 0; p < tier.size(); ++p) {
      for (const SeedCandidate& candidate : candidates[p]) tier_groups[p].push_back(GroupOfCandidate(tier[p], candidate));
    }
    std::vector<int> choice(tier.size(), -1), best_choice;
    double best_cost = std::numeric_limits<double>::infinity(), best_scale = 0.0;
    std::vector<char> taken(view_.candidates.size(), 0);
    const auto evaluate = [&]() {
      double cost = 0.0;
      std::vector<SeedGroup> groups = fixed;
      std::vector<const SeedCandidate*> chosen;
      for (std::size_t p = 0; p < tier.size(); ++p) {
        if (choice[p] < 0) {
          cost += kSeedMissingCost;
          continue;
        }
        chosen.push_back(&candidates[p][choice[p]]);
        groups.push_back(tier_groups[p][choice[p]]);
      }
      double scale = scale_ > 0.0 ? scale_ : (chosen.empty() ? 1.0 : chosen.front()->own_scale);
      cost += GroupsCost(groups, chosen, scale);
      if (cost < best_cost) {
        best_cost = cost;
        best_choice = choice;
        best_scale = scale;
      }
    };
    const auto search = [&](auto& self, std::size_t p) -> void {
      if (p == tier.size()) {
        evaluate();
        return;
      }
      choice[p] = -1;
      self(self, p + 1);
      for (std::size_t i = 0; i < candidates[p].size(); ++i) {
        const std::vector<int>& tracks = candidates[p][i].candidates;
        if (std::any_of(tracks.begin(), tracks.end(), [&](int c) { return taken[c] != 0; })) continue;
        for (const int c : tracks) taken[c] = 1;
        choice[p] = static_cast<int>(i);
        self(self, p + 1);
        for (const int c : tracks) taken[c] = 0;
      }
      choice[p] = -1;
    };
    search(search, 0);

    bool any = false;
    for (std::size_t p = 0; p < tier.size(); ++p) {
      if (best_choice.empty() || best_choice[p] < 0) continue;
      const SeedCandidate& candidate = candidates[p][best_choice[p]];
      fixed.push_back(tier_groups[p][best_choice[p]]);
      const std::vector<int>& markers = geometry_.seed_markers[tier[p]];
      for (std::size_t k = 0; k < markers.size(); ++k) {
        if (Free(candidate.candidates[k], markers[k])) Commit(candidate.candidates[k], markers[k]);
      }
      any = true;
    }
    if (any && !(scale_ > 0.0)) scale_ = std::clamp(best_scale, options_.min_scale, options_.max_scale);
  }

  // ---- the walk over the tree --------------------------------------------

  // A point of known position a segment's markers keep their distance to:
  // one of its labelled markers or a joint placed by a neighbour.
  struct RefPoint {
    PointSeries series;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    bool joint = false;
    bool direct = true;
    const SharedJoint* shared = nullptr;  // for a joint
    std::vector<signed char> via;         // per sample, the index into shared->via that placed it
  };

  using Placements = std::vector<std::vector<std::optional<SegmentPlacement>>>;  // [segment][sample]

  void ComputePlacements() {
    const int segments = template_.SegmentCount();
    const std::size_t samples = view_.frames.size();
    placements_.assign(segments, std::vector<std::optional<SegmentPlacement>>(samples));
    std::vector<std::vector<int>> level(segments, std::vector<int>(samples, kPlacementPasses + 1));
    std::vector<Eigen::Vector3d> reference, observed;
    for (int pass = 0; pass < kPlacementPasses; ++pass) {
      bool placed_any = false;
      for (int s = 0; s < segments; ++s) {
        const std::vector<int>& markers = template_.segments[s].markers;
        if (markers.empty()) continue;
        for (std::size_t i = 0; i < samples; ++i) {
          if (placements_[s][i]) continue;
          reference.clear();
          observed.clear();
          for (const int m : markers) {
            if (!view_.marker_series[m].ok[i]) continue;
            reference.push_back(Reference(m));
            observed.push_back(view_.marker_series[m].p[i]);
          }
          if (reference.empty()) continue;
          if (pass > 0) {
            for (const SharedJoint& joint : geometry_.shared_joints[s]) {
              for (const int via : joint.via) {
                if (!placements_[via][i] || level[via][i] >= pass) continue;
                reference.push_back(joint.reference);
                observed.push_back(placements_[via][i]->Place(joint.reference));
                break;
              }
            }
          }
          auto placement = FitSegmentPlacement(reference, observed, scale_, false);
          if (!placement) continue;
          placements_[s][i] = std::move(placement);
          level[s][i] = pass;
          placed_any = true;
        }
      }
      if (!placed_any && pass > 0) break;
    }
  }

  std::vector<RefPoint> RefPoints(int segment) const {
    std::vector<RefPoint> points;
    for (const int m : template_.segments[segment].markers) {
      if (!view_.marker_known[m]) continue;
      points.push_back({view_.marker_series[m], Reference(m), false, true, nullptr, {}});
    }
    const std::size_t samples = view_.frames.size();
    for (const SharedJoint& joint : geometry_.shared_joints[segment]) {
      RefPoint point{PointSeries(samples), joint.reference, true, true, &joint,
                     std::vector<signed char>(samples, -1)};
      int direct = 0, indirect = 0;
      for (std::size_t i = 0; i < samples; ++i) {
        for (std::size_t v = 0; v < joint.via.size(); ++v) {
          const auto& placement = placements_[joint.via[v]][i];
          if (!placement) continue;
          point.series.p[i] = placement->Place(joint.reference);
          point.series.ok[i] = 1;
          point.via[i] = static_cast<signed char>(v);
          (v == 0 ? direct : indirect) += 1;
          break;
        }
      }
      if (direct + indirect < kMinSharedSamples) continue;
      point.direct = direct >= indirect;
      points.push_back(std::move(point));
    }
    return points;
  }

  // Cost of candidate c being marker m of `segment`, measured against the
  // segment's reference points; infinity when nothing measures it.
  double Unary(int segment, int c, int m, const std::vector<RefPoint>& points) const {
    if (!Free(c, m)) return std::numeric_limits<double>::infinity();
    const PointSeries& series = view_.candidate_series[c];
    double sum = 0.0, weights = 0.0;
    for (const RefPoint& point : points) {
      const double expected = std::max(0.01, scale_ * (Reference(m) - point.reference).norm());
      if (point.joint && point.direct) {
        if (const std::optional<double> term = PivotCost(c, m, point)) {
          sum += *term;
          weights += 1.0;
        }
        continue;
      }
      const DistanceStats stats = SeriesDistance(series, point.series);
      if (stats.count < MinShared(series, point.series)) continue;
      double sd_tolerance = 0.008 + 0.03 * expected, mean_tolerance = 0.015 + 0.3 * expected, weight = 1.0;
      if (point.joint) {
        sd_tolerance = 0.03 + 0.08 * expected;
        mean_tolerance = 0.03 + 0.4 * expected;
        weight = 0.5;
      }
      sum += weight * (Squared(stats.sd / sd_tolerance) + Squared((stats.mean - expected) / mean_tolerance));
      weights += weight;
      if (point.joint) {
        if (const std::optional<double> term = StandInPositionCost(c, m, point)) {
          sum += weight * *term;
          weights += weight;
        }
      }
    }
    if (weights == 0.0) return std::numeric_limits<double>::infinity();
    double turn = 0.0;
    for (const RefPoint& point : points) {
      if (point.joint) turn += TurnCost(c, m, point) + JointSideCost(c, m, point);
    }
    return sum / weights + SideCost(segment, c, m) + MirrorCost(segment, c, m) + turn;
  }

  // Across segments standing in for others (a trunk without markers between
  // the pelvis and the thorax), where the marker is, roughly: the stand-in's
  // placement of its reference position, as if the segments between kept
  // their reference pose.
  std::optional<double> StandInPositionCost(int c, int m, const RefPoint& point) const {
    // Only for stand-ins for segments without markers (links of a spine or
    // a neck); a segment with a marker of its own (a clavicle) may carry
    // what hangs on it anywhere.
    if (!template_.segments[point.shared->via.front()].markers.empty()) return std::nullopt;
    const PointSeries& series = view_.candidate_series[c];
    std::vector<double> offsets;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (!series.ok[i] || point.via[i] <= 0) continue;
      const SegmentPlacement& placement = *placements_[point.shared->via[static_cast<std::size_t>(point.via[i])]][i];
      offsets.push_back((placement.Place(Reference(m)) - series.p[i]).norm());
    }
    if (static_cast<int>(offsets.size()) < kMinSharedSamples) return std::nullopt;
    return Squared(RobustStatsOf(offsets).median / kStandInPositionM);
  }

  // A marker turning about a joint keeps its distance to it. The joint's
  // true place in the neighbour's frame is not quite the template's (the
  // subject's proportions differ), so the pivot that keeps the candidate's
  // distance most constant is fitted (an algebraic sphere fit in the
  // neighbour's frame, held near the template's joint), and its distance,
  // spread and offset from the template's joint are judged.
  std::optional<double> PivotCost(int c, int m, const RefPoint& point) const {
    const PointSeries& series = view_.candidate_series[c];
    const int via = point.shared->via.front();
    const double radius = std::max(kMinTurnArmM, (Reference(m) - point.reference).norm());
    const double row_scale = 1.0 / (2.0 * radius * kPivotNoiseM);
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    std::vector<Eigen::Vector3d> local;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (!series.ok[i] || point.via[i] != 0) continue;
      const SegmentPlacement& placement = *placements_[via][i];
      const Eigen::Vector3d y = placement.reference_centroid + placement.world_from_reference.transpose() *
                                                                   (series.p[i] - placement.observed_centroid) /
                                                                   placement.scale;
      local.push_back(y);
      const Eigen::Vector4d row = Eigen::Vector4d(2.0 * y.x(), 2.0 * y.y(), 2.0 * y.z(), 1.0) * row_scale;
      normal += row * row.transpose();
      rhs += row * (y.squaredNorm() * row_scale);
    }
    if (static_cast<int>(local.size()) < std::max(kMinSharedSamples, static_cast<int>(0.3 * series.PresentCount()))) {
      return std::nullopt;
    }
    // Prior: the pivot within kPivotPriorM (template units) of the joint.
    const double prior = 1.0 / (kPivotPriorM / scale_);
    for (int k = 0; k < 3; ++k) {
      normal(k, k) += prior * prior;
      rhs[k] += prior * prior * point.reference[k];
    }
    const Eigen::Vector4d solution = normal.ldlt().solve(rhs);
    const Eigen::Vector3d pivot = solution.head<3>();
    DistanceAccumulator distances;
    for (const Eigen::Vector3d& y : local) distances.Add(scale_ * (y - pivot).norm());
    const DistanceStats stats = distances.Stats();
    const double expected = std::max(0.01, scale_ * radius);
    return Squared(stats.sd / (0.008 + 0.03 * expected)) + Squared((stats.mean - expected) / (0.015 + 0.3 * expected)) +
           Squared(scale_ * (pivot - point.reference).norm() / kPivotPriorM);
  }

  // Left or right of a joint: a marker the template puts well to one side
  // of the joint it turns about (a fifth metatarsal head outside the ankle)
  // should be on that side of it, in the frame of the neighbour that placed
  // the joint.
  double JointSideCost(int c, int m, const RefPoint& point) const {
    const double expected = geometry_.lateral_axis.dot(Reference(m) - point.reference);
    if (std::abs(expected) < kMinJointSideOffsetM || !point.direct) return 0.0;
    const PointSeries& series = view_.candidate_series[c];
    int wrong = 0, total = 0;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (!series.ok[i] || !point.series.ok[i] || point.via[i] != 0) continue;
      const SegmentPlacement& placement = *placements_[point.shared->via[0]][i];
      const double side =
          geometry_.lateral_axis.dot(placement.world_from_reference.transpose() * (series.p[i] - point.series.p[i]));
      ++total;
      wrong += side * expected < 0.0;
    }
    if (total < kMinOrientationSamples) return 0.0;
    return kJointSideWeight * Squared(static_cast<double>(wrong) / total);
  }

  // Direction: seen from a joint, in the frame of the neighbour that placed
  // it, a marker lies no further from its reference-pose direction than the
  // joints between them can turn it (a stiff spine keeps the sternum in
  // front; a knee or a shoulder allows anything).
  double TurnCost(int c, int m, const RefPoint& point) const {
    const Eigen::Vector3d expected = Reference(m) - point.reference;
    if (expected.norm() < kMinTurnArmM) return 0.0;
    const PointSeries& series = view_.candidate_series[c];
    int wrong = 0, total = 0;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (!series.ok[i] || !point.series.ok[i] || point.via[i] < 0) continue;
      const std::size_t v = static_cast<std::size_t>(point.via[i]);
      double allowed = point.shared->max_turn_rad[v] + kTurnMarginRad;
      // Across segments standing in for others, the limits add up to
      // anything; a body mostly keeps within a right angle of its
      // reference pose there (a trunk bends, a head nods, less).
      if (v > 0) allowed = std::min(allowed, kTypicalTurnRad);
      if (allowed >= kPi) continue;
      const SegmentPlacement& placement = *placements_[point.shared->via[v]][i];
      const Eigen::Vector3d seen = placement.world_from_reference.transpose() * (series.p[i] - point.series.p[i]);
      if (seen.norm() < kMinTurnArmM) continue;
      const double angle = std::acos(std::clamp(seen.normalized().dot(expected.normalized()), -1.0, 1.0));
      ++total;
      wrong += angle > allowed;
    }
    if (total < kMinOrientationSamples) return 0.0;
    return kOrientationWeight * Squared(static_cast<double>(wrong) / total);
  }

  // The segment whose side reference serves a seed judged against the seeds
  // above it: its parent (whose nearest seed is above it).
  int AncestorSide(int segment) const {
    const int parent = template_.segments[segment].parent;
    return parent >= 0 ? parent : segment;
  }

  // A marker the template leaves without a mirror image (a scapula marker on
  // one side only) should not have a track at its mirror image through the
  // window, as a shoulder marker does.
  double MirrorCost(int segment, int c, int m) const {
    if (geometry_.mirror_marker[m] >= 0) return 0.0;
    const int side_segment = geometry_.side_reference[segment];
    if (side_segment < 0) return 0.0;
    const double along = geometry_.lateral_axis.dot(Reference(m) - geometry_.midline_point);
    if (std::abs(along) < kMinSideOffsetM) return 0.0;
    const PointSeries& series = view_.candidate_series[c];
    const double tolerance = kMirrorToleranceM * scale_;
    std::vector<int> near(view_.candidates.size(), 0);
    int total = 0;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      const auto& placement = placements_[side_segment][i];
      if (!series.ok[i] || !placement) continue;
      const Eigen::Vector3d local = placement->reference_centroid + placement->world_from_reference.transpose() *
                                                                        (series.p[i] - placement->observed_centroid) /
                                                                        placement->scale;
      const double offset = geometry_.lateral_axis.dot(local - geometry_.midline_point);
      const Eigen::Vector3d mirror = placement->Place(local - 2.0 * offset * geometry_.lateral_axis);
      ++total;
      for (std::size_t o = 0; o < view_.candidates.size(); ++o) {
        const PointSeries& other = view_.candidate_series[o];
        if (static_cast<int>(o) != c && other.ok[i] && (other.p[i] - mirror).norm() < tolerance) ++near[o];
      }
      for (int n = 0; n < template_.MarkerCount(); ++n) {
        const PointSeries& other = view_.marker_series[n];
        if (other.ok[i] && (other.p[i] - mirror).norm() < tolerance && other.p[i] != series.p[i]) {
          // A labelled marker there counts like a candidate.
          ++near[static_cast<std::size_t>(c)];
          break;
        }
      }
    }
    if (total < kMinOrientationSamples) return 0.0;
    const int most = *std::max_element(near.begin(), near.end());
    return kOrientationWeight * Squared(static_cast<double>(most) / total);
  }

  // Left or right: a marker the template puts off the body's midline should
  // be on that side of the nearest seed's placed midline.
  double SideCost(int segment, int c, int m) const {
    const int side_segment = geometry_.side_reference[segment];
    if (side_segment < 0) return 0.0;
    const double expected = geometry_.lateral_axis.dot(Reference(m) - geometry_.midline_point);
    if (std::abs(expected) < kMinSideOffsetM) return 0.0;
    const PointSeries& series = view_.candidate_series[c];
    int wrong = 0, total = 0;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      const auto& placement = placements_[side_segment][i];
      if (!series.ok[i] || !placement) continue;
      const Eigen::Vector3d offset = series.p[i] - placement->Place(geometry_.midline_point);
      const double side = geometry_.lateral_axis.dot(placement->world_from_reference.transpose() * offset);
      ++total;
      wrong += side * expected < 0.0;
    }
    if (total < kMinOrientationSamples) return 0.0;
    return kOrientationWeight * Squared(static_cast<double>(wrong) / total);
  }

  double PairCost(int a, int b, int m, int n) {
    if (!SeenTogether(a, b)) return 0.0;
    const DistanceStats& stats = CandidatePair(a, b);
    const double expected = std::max(0.01, scale_ * (Reference(m) - Reference(n)).norm());
    return Squared(stats.sd / (0.008 + 0.03 * expected)) +
           Squared((stats.mean - expected) / (0.015 + 0.3 * expected));
  }

  // Handedness: of the chosen tracks and the reference points, the four
  // spanning the most volume in the reference pose should not be mirrored.
  struct ChiralPoint {
    const PointSeries* series;
    Eigen::Vector3d reference;
    bool fresh;  // a track being assigned (else already known)
  };

  // Handedness: of the points, the four spanning the most volume in the
  // reference pose (one at least being assigned) should not be mirrored.
  // nullopt when no four span enough.
  std::optional<double> ChiralityCost(const std::vector<ChiralPoint>& points) const {
    const std::size_t n = points.size();
    double best_volume = 0.0;
    std::array<std::size_t, 4> best{};
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b)
        for (std::size_t c = b + 1; c < n; ++c)
          for (std::size_t d = c + 1; d < n; ++d) {
            if (!(points[a].fresh || points[b].fresh || points[c].fresh || points[d].fresh)) continue;
            const double volume =
                SignedVolume(points[a].reference, points[b].reference, points[c].reference, points[d].reference);
            if (std::abs(volume) > std::abs(best_volume)) {
              best_volume = volume;
              best = {a, b, c, d};
            }
          }
    if (std::abs(best_volume) < kMinChiralVolumeM3) return std::nullopt;
    int agree = 0, total = 0;
    const auto& s0 = *points[best[0]].series;
    const auto& s1 = *points[best[1]].series;
    const auto& s2 = *points[best[2]].series;
    const auto& s3 = *points[best[3]].series;
    for (std::size_t i = 0; i < view_.frames.size(); ++i) {
      if (!(s0.ok[i] && s1.ok[i] && s2.ok[i] && s3.ok[i])) continue;
      ++total;
      agree += SignedVolume(s0.p[i], s1.p[i], s2.p[i], s3.p[i]) * best_volume > 0.0;
    }
    if (total < kMinOrientationSamples) return std::nullopt;
    return kOrientationWeight * Squared(1.0 - static_cast<double>(agree) / total);
  }

  // The single markers of a segment's children that are not known yet (a
  // toe beside the foot): when the segment's own points cannot tell it from
  // its mirror image, the best track for each, measured as if rigid with the
  // segment, lends its position.
  std::vector<int> LoneChildMarkers(int segment) const {
    std::vector<int> markers;
    for (const int child : template_.segments[segment].children) {
      const std::vector<int>& child_markers = template_.segments[child].markers;
      if (child_markers.size() == 1 && !view_.marker_known[child_markers.front()]) {
        markers.push_back(child_markers.front());
      }
    }
    return markers;
  }

  // Chirality of one assignment of a segment's markers; the cost of lone
  // child markers lent to it goes in too.
  double AssignmentHandedness(const std::vector<int>& markers, const std::vector<int>& chosen,
                              const std::vector<RefPoint>& points, const std::vector<int>& lone) const {
    std::vector<ChiralPoint> chiral;
    for (std::size_t k = 0; k < markers.size(); ++k) {
      if (chosen[k] >= 0) chiral.push_back({&view_.candidate_series[chosen[k]], Reference(markers[k]), true});
    }
    if (chiral.empty()) return 0.0;
    for (const RefPoint& point : points) chiral.push_back({&point.series, point.reference, false});
    if (const std::optional<double> cost = ChiralityCost(chiral)) return *cost;
    if (lone.empty()) return 0.0;

    std::vector<RefPoint> rigid = points;
    for (std::size_t k = 0; k < markers.size(); ++k) {
      if (chosen[k] >= 0) rigid.push_back({view_.candidate_series[chosen[k]], Reference(markers[k]), false, true, nullptr, {}});
    }
    double cost = 0.0;
    for (const int m : lone) {
      double best = kMarkerMissingCost;
      int best_candidate = -1;
      for (int c = 0; c < static_cast<int>(view_.candidates.size()); ++c) {
        if (view_.used[c] || std::find(chosen.begin(), chosen.end(), c) != chosen.end()) continue;
        const double unary = Unary(template_.segment_of_marker[m], c, m, rigid);
        if (unary < best) {
          best = unary;
          best_candidate = c;
        }
      }
      cost += best;
      if (best_candidate >= 0) chiral.push_back({&view_.candidate_series[best_candidate], Reference(m), true});
    }
    return cost + ChiralityCost(chiral).value_or(0.0);
  }

  struct SegmentChoice {
    int segment = -1;
    std::vector<int> markers;
    std::vector<int> chosen;  // candidate per marker, -1 none
    double score = std::numeric_limits<double>::infinity();
  };

  SegmentChoice BestAssignment(int segment) {
    SegmentChoice result;
    result.segment = segment;
    for (const int m : template_.segments[segment].markers) {
      if (!view_.marker_known[m]) result.markers.push_back(m);
    }
    if (result.markers.empty()) return result;
    const std::vector<RefPoint>& points = ref_points_[segment];
    if (points.empty()) return result;

    const std::size_t k = result.markers.size();
    const std::vector<int> lone = LoneChildMarkers(segment);
    std::vector<std::vector<std::pair<double, int>>> options(k);
    for (std::size_t i = 0; i < k; ++i) {
      for (int c = 0; c < static_cast<int>(view_.candidates.size()); ++c) {
        if (view_.used[c]) continue;
        const double cost = Unary(segment, c, result.markers[i], points);
        if (cost <= kMaxUnaryCost) options[i].push_back({cost, c});
      }
      std::sort(options[i].begin(), options[i].end());
      if (options[i].size() > static_cast<std::size_t>(kCandidatesPerMarker)) options[i].resize(kCandidatesPerMarker);
    }

    // The best assignment, and the best one that gives one of its tracks
    // another marker: too close a rival leaves the segment for later.
    std::vector<int> chosen(k, -1);
    std::vector<std::pair<double, std::vector<int>>> leaves;
    const auto search = [&](auto& self, std::size_t i, double cost) -> void {
      if (i == k) {
        double total = cost;
        bool any = false;
        for (std::size_t a = 0; a < k; ++a) {
          if (chosen[a] < 0) continue;
          any = true;
          for (std::size_t b = a + 1; b < k; ++b) {
            if (chosen[b] >= 0) total += PairCost(chosen[a], chosen[b], result.markers[a], result.markers[b]);
          }
        }
        if (!any) return;
        total += AssignmentHandedness(result.markers, chosen, points, lone);
        leaves.push_back({total, chosen});
        return;
      }
      chosen[i] = -1;
      self(self, i + 1, cost + kMarkerMissingCost);
      for (const auto& [unary, c] : options[i]) {
        if (std::find(chosen.begin(), chosen.begin() + static_cast<std::ptrdiff_t>(i), c) !=
            chosen.begin() + static_cast<std::ptrdiff_t>(i)) {
          continue;
        }
        chosen[i] = c;
        self(self, i + 1, cost + unary);
      }
      chosen[i] = -1;
    };
    search(search, 0, 0.0);
    if (leaves.empty()) return result;
    const auto best = std::min_element(leaves.begin(), leaves.end(),
                                       [](const auto& a, const auto& b) { return a.first < b.first; });
    double rival = std::numeric_limits<double>::infinity();
    const bool single = std::count_if(best->second.begin(), best->second.end(), [](int c) { return c >= 0; }) == 1;
    for (const auto& [total, assignment] : leaves) {
      // A rival gives one of the best's tracks another marker (a mirror
      // image), or, when the best assigns a single marker, gives it another
      // track seen with it (a neighbour's marker).
      bool conflicts = false;
      for (std::size_t a = 0; a < k && !conflicts; ++a) {
        if (best->second[a] < 0) continue;
        conflicts = single && assignment[a] >= 0 && assignment[a] != best->second[a] &&
                    Together(assignment[a], best->second[a]);
        for (std::size_t b = 0; b < k && !conflicts; ++b) conflicts = b != a && assignment[b] == best->second[a];
      }
      if (conflicts) rival = std::min(rival, total);
    }
    if (rival - best->first < kAmbiguityMargin) return result;
    result.chosen = best->second;
    const auto assigned = static_cast<double>(std::count_if(result.chosen.begin(), result.chosen.end(),
                                                            [](int c) { return c >= 0; }));
    result.score = (best->first - kMarkerMissingCost * (static_cast<double>(k) - assigned)) / assigned;
    // One marker alone, where its segment has others, has nothing of its
    // own segment to vouch for it: it must fit well.
    const bool alone = assigned == 1.0 && template_.segments[segment].markers.size() >= 2 &&
                       static_cast<std::size_t>(k) == template_.segments[segment].markers.size();
    if (alone && result.score > kMaxLoneMarkerCost) result.score = std::numeric_limits<double>::infinity();
    return result;
  }

  void WalkTree() {
    for (;;) {
      ComputePlacements();
      ref_points_.clear();
      for (int s = 0; s < template_.SegmentCount(); ++s) ref_points_.push_back(RefPoints(s));
      SegmentChoice best;
      for (int s = 0; s < template_.SegmentCount(); ++s) {
        SegmentChoice choice = BestAssignment(s);
        if (choice.score < best.score) best = std::move(choice);
      }
      if (best.segment < 0 || !(best.score <= kMaxSegmentCost)) break;
      for (std::size_t k = 0; k < best.markers.size(); ++k) {
        if (best.chosen[k] >= 0) Commit(best.chosen[k], best.markers[k]);
      }
      GrowAndRefresh();
    }
  }

  // Other pieces of the labelled markers' trajectories (before and after
  // gaps) are labelled by what the take itself says of those markers, so
  // that the walk does not take them for other markers.
  void GrowAndRefresh() {
    if (GrowLabels(LabelPairModel::Learn(workspace_), options_, workspace_) == 0) return;
    view_ = MakeView(workspace_, window_, options_);
    const std::size_t n = view_.candidates.size();
    pair_stats_.assign(n * n, CandidatePairStats{});
    pair_known_.assign(n * n, 0);
  }

  const LabellingTemplate& template_;
  const TemplateGeometry& geometry_;
  const IdentificationWindow window_;
  const LabellingOptions& options_;
  LabellingWorkspace& workspace_;
  double& scale_;
  WindowView view_;
  std::vector<CandidatePairStats> pair_stats_;
  std::vector<char> pair_known_;
  Placements placements_;
  std::vector<std::vector<RefPoint>> ref_points_;  // per segment, this step of the walk
  double floor_z_ = 0.0;
  double template_floor_ = 0.0;
};

}  // namespace

std::optional<IdentificationWindow> ChooseIdentificationWindow(const LabellingWorkspace& workspace,
                                                               std::span<const IdentificationWindow> used,
                                                               std::int64_t length) {
  const std::int64_t frames = workspace.FrameCount();
  if (frames <= 0) return std::nullopt;
  length = std::clamp<std::int64_t>(length, 1, frames);
  const std::int64_t step = std::max<std::int64_t>(1, length / 4);
  bool any_labelled = false;
  for (int t = 0; t < workspace.TrackCount(); ++t) any_labelled = any_labelled || workspace.label(t) >= 0;

  std::optional<IdentificationWindow> best;
  double best_score = 0.0;
  for (std::int64_t start = 0;; start += step) {
    start = std::min(start, frames - length);
    const IdentificationWindow window{start, start + length};
    // A window may overlap one used before by less than half its length.
    const bool free = std::none_of(used.begin(), used.end(), [&](const IdentificationWindow& other) {
      return Overlaps(window, other) &&
             2 * (std::min(window.end, other.end) - std::max(window.first, other.first)) >= length;
    });
    if (free) {
      int unlabelled = 0, labelled = 0;
      double motion = 0.0;
      for (int t = 0; t < workspace.TrackCount(); ++t) {
        if (workspace.duplicate(t) || workspace.End(t) <= window.first || workspace.First(t) >= window.end) continue;
        const Track& track = workspace.track(t);
        int present = 0;
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        double sum2 = 0.0;
        for (std::int64_t f = std::max(window.first, workspace.First(t)); f < std::min(window.end, workspace.End(t));
             ++f) {
          if (const TrackSample* sample = track.At(f)) {
            ++present;
            sum += sample->p_in_world;
            sum2 += sample->p_in_world.squaredNorm();
          }
        }
        if (present < kMinUsablePresence * static_cast<double>(length)) continue;
        (workspace.label(t) >= 0 ? labelled : unlabelled) += 1;
        motion += std::sqrt(std::max(0.0, sum2 / present - (sum / present).squaredNorm()));
      }
      if (unlabelled > 0) {
        const int usable = unlabelled + labelled;
        const double moving = 0.5 + 0.5 * std::min(1.0, motion / usable / kMovingSdM);
        const double score = any_labelled ? unlabelled * moving + 0.1 * labelled : usable * moving;
        if (score > best_score) {
          best_score = score;
          best = window;
        }
      }
    }
    if (start + length >= frames) break;
  }
  return best;
}

void IdentifyInWindow(const LabellingTemplate& labelling_template, const TemplateGeometry& geometry,
                      const IdentificationWindow& window, const LabellingOptions& options,
                      LabellingWorkspace& workspace, double& scale) {
  WindowIdentifier identifier(labelling_template, geometry, window, options, workspace, scale);
  identifier.Run();
}

}  // namespace opticap::triangulate

#include "pose_identification.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "opticap/core/shortest_arc.h"
#include "opticap/triangulate/min_cost_assignment.h"
#include "opticap/triangulate/segment_placement.h"

namespace opticap::triangulate {
namespace {

// The trunk and legs (markers within this distance of the template's
// midline along x, across the body in the reference pose, on segments whose
// ancestors are all so) place the body; the arms,
// whose pose varies most between standing poses, are left to the walk.
constexpr double kTrunkHalfWidthM = 0.3;
// Headings tried for the body, and the scales around the height's.
constexpr int kHeadings = 24;
constexpr double kScaleFactors[] = {0.95, 1.0, 1.05};
constexpr int kTrunkIterations = 8;
// Trunk placements walked down the tree (the best by the trunk's fit).
constexpr std::size_t kWalkedPlacements = 4;
// Times the root is placed again from its own markers after a walk.
constexpr int kRootRounds = 2;
// A trunk marker farther than this (times the scale) from a point has none.
constexpr double kTrunkCaptureM = 0.15;
// A segment's candidate points lie within this of the marker's distance to
// the segment's joint (plus a share of that distance: joints are placed
// from the template, and real placements differ from it), and within the
// joint's turn (plus some) of the marker's direction from the parent's pose.
constexpr double kReachToleranceM = 0.05;
constexpr double kReachToleranceShare = 0.25;
constexpr double kTurnSlackRad = 0.35;
constexpr int kMaxCandidates = 5;
// A segment placed by its own markers may put its joint this far from where
// the parent puts it without cost.
constexpr double kJointDriftM = 0.04;
// Two markers of one segment whose distance varies by more than
// kRigidSpreadM (standard deviation around the frame) cost
// kRigidityWeight · excess²: 27 mm costs as much as a missing marker.
constexpr double kRigidSpreadM = 0.003;
constexpr double kRigidityWeight = 25.0;
// What leaving a marker without a point costs, as a squared distance.
constexpr double kAbsentCostM = 0.12;
// The fit is accepted when this share of the markers has a point and their
// RMS distance from the fitted pose is below kMaxRmsM.
constexpr double kMinAssignedShare = 0.8;
constexpr double kMaxRmsM = 0.05;

// A segment placed: where its origin (the joint it turns about) is and how
// it is turned from the reference pose.
struct SegmentPose {
  Eigen::Matrix3d world_from_reference = Eigen::Matrix3d::Identity();
  Eigen::Vector3d joint_in_world = Eigen::Vector3d::Zero();

  // Where a point of the segment is, given in the reference pose, the
  // segment's origin there being `origin_in_reference`, the body scaled by
  // `scale`: joint + scale · R · (p − origin).
  Eigen::Vector3d Place(double scale, const Eigen::Vector3d& origin_in_reference,
                        const Eigen::Vector3d& p_in_reference) const {
    return joint_in_world + scale * (world_from_reference * (p_in_reference - origin_in_reference));
  }
};

struct BodyPose {
  double scale = 1.0;
  std::vector<SegmentPose> segments;

  Eigen::Vector3d PlaceMarker(const LabellingTemplate& t, int marker) const {
    const auto s = static_cast<std::size_t>(t.segment_of_marker[static_cast<std::size_t>(marker)]);
    return segments[s].Place(scale, t.segments[s].origin_in_world,
                             t.reference_in_world[static_cast<std::size_t>(marker)]);
  }
};

// Markers of the trunk and legs (see kTrunkHalfWidthM).
std::vector<int> TrunkMarkers(const LabellingTemplate& t) {
  Eigen::Vector3d midline = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : t.reference_in_world) midline += p;
  midline /= static_cast<double>(std::max(1, t.MarkerCount()));
  std::vector<char> narrow(t.segments.size(), 1);
  for (int s = 0; s < t.SegmentCount(); ++s) {
    const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
    bool inside = segment.parent < 0 || narrow[static_cast<std::size_t>(segment.parent)];
    for (const int m : segment.markers) {
      inside = inside && std::abs(t.reference_in_world[static_cast<std::size_t>(m)].x() - midline.x()) <=
                             kTrunkHalfWidthM;
    }
    narrow[static_cast<std::size_t>(s)] = inside;
  }
  std::vector<int> markers;
  for (int m = 0; m < t.MarkerCount(); ++m) {
    if (narrow[static_cast<std::size_t>(t.segment_of_marker[static_cast<std::size_t>(m)])]) markers.push_back(m);
  }
  return markers;
}

// The template placed rigidly, as its root segment is.
struct RigidBody {
  SegmentPose root;
  double scale = 1.0;
};

// Buffers the fits reuse, so that the loops over trials allocate nothing.
struct FitBuffers {
  std::vector<Eigen::Vector3d> reference, observed, expected;
  std::vector<int> pairs, previous_pairs;
  Eigen::MatrixXd cost;
};

// Pairs the `expected` marker positions one to one with the points, those
// `taken` (when given) left out, for the least summed min(d² − capture², 0):
// a pair no closer than the capture distance counts as none, and costs
// capture². Writes per expected position its point or -1 to `point_of`;
// returns the summed capped squared distance. When every position's nearest
// point is nearer than any other and no two positions share it (as once the
// trunk is nearly placed), those pairs are the assignment: no other reaches
// the sum of the least costs.
double AssignWithinCapture(std::span<const Eigen::Vector3d> expected, std::span<const Eigen::Vector3d> points,
                           const std::vector<char>* taken, double capture2, Eigen::MatrixXd& cost,
                           std::vector<int>& point_of) {
  cost.resize(static_cast<Eigen::Index>(expected.size()), static_cast<Eigen::Index>(points.size()));
  point_of.assign(expected.size(), -1);
  bool distinct = true;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    double least = 0.0;
    bool tie = false;
    for (std::size_t j = 0; j < points.size(); ++j) {
      const double c =
          taken != nullptr && (*taken)[j] ? 0.0 : std::min((points[j] - expected[i]).squaredNorm() - capture2, 0.0);
      cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = c;
      if (c < least) {
        least = c;
        point_of[i] = static_cast<int>(j);
        tie = false;
      } else if (c == least && c < 0.0) {
        tie = true;
      }
    }
    distinct = distinct && !tie;
  }
  for (std::size_t i = 0; i < expected.size() && distinct; ++i) {
    for (std::size_t k = 0; k < i && distinct; ++k) distinct = point_of[i] < 0 || point_of[i] != point_of[k];
  }
  if (!distinct) {
    const std::vector<int> pairs = MinCostAssignment(cost);
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const int j = pairs[i];
      point_of[i] = j >= 0 && cost(static_cast<Eigen::Index>(i), j) < 0.0 ? j : -1;
    }
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const int j = point_of[i];
    sum += (j >= 0 ? cost(static_cast<Eigen::Index>(i), j) : 0.0) + capture2;
  }
  return sum;
}

// Fits the trunk markers to the points from `body` by alternating a
// one-to-one assignment (pairs farther than the capture distance left out)
// and a rigid fit; returns the summed capped squared distance. The same
// pairs give the same fit, so the alternation stops when they repeat.
double FitTrunk(const LabellingTemplate& t, std::span<const int> trunk, std::span<const Eigen::Vector3d> points,
                RigidBody& body, FitBuffers& buffers) {
  const Eigen::Vector3d& root = t.segments.front().origin_in_world;
  const double capture2 = std::pow(kTrunkCaptureM * body.scale, 2);
  std::vector<int>& pairs = buffers.pairs;
  std::vector<int>& previous = buffers.previous_pairs;
  previous.clear();
  double score = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < kTrunkIterations; ++iteration) {
    buffers.expected.clear();
    for (const int m : trunk) {
      buffers.expected.push_back(body.root.Place(body.scale, root, t.reference_in_world[static_cast<std::size_t>(m)]));
    }
    score = AssignWithinCapture(buffers.expected, points, nullptr, capture2, buffers.cost, pairs);
    if (pairs == previous) break;  // the body already holds this fit
    buffers.reference.clear();
    buffers.observed.clear();
    for (std::size_t i = 0; i < trunk.size(); ++i) {
      if (pairs[i] < 0) continue;
      buffers.reference.push_back(t.reference_in_world[static_cast<std::size_t>(trunk[i])]);
      buffers.observed.push_back(points[static_cast<std::size_t>(pairs[i])]);
    }
    const std::optional<SegmentPlacement> placement =
        FitSegmentPlacement(buffers.reference, buffers.observed, body.scale, /*estimate_scale=*/false);
    if (!placement) break;
    body.root.world_from_reference = placement->world_from_reference;
    body.root.joint_in_world = placement->Place(root);
    std::swap(pairs, previous);
  }
  return score;
}

// The rotation turning direction `from` onto `to` by the shortest arc.
Eigen::Matrix3d Align(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return core::ShortestArcRotation(from, to).toRotationMatrix();
}

double TurnAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

struct SegmentChoice {
  std::vector<int> points;  // per segment marker, a point or -1
  std::vector<int> rank;    // per segment marker, 0 for none, else 1 + the point's place among the candidates
  SegmentPose placed;       // where the fit puts the segment
  double cost = std::numeric_limits<double>::infinity();
};

// Where segment s hangs before its own markers are chosen: its joint where
// the parent's pose puts it, and the parent's rotation.
struct SegmentAnchor {
  Eigen::Vector3d joint_in_world;
  const Eigen::Matrix3d& parent_rotation;
  double scale;
};

// One level of the search for a segment's points: the segment itself, or a
// child of it looked ahead to.
struct ChoiceBuffers {
  std::vector<std::array<int, kMaxCandidates>> candidates;  // per segment marker
  std::vector<int> candidate_count;
  std::vector<std::pair<double, int>> near;
  SegmentChoice trial, best;
};

struct PoseBuffers {
  FitBuffers fit;
  std::array<ChoiceBuffers, 2> levels;
};

// Places segment s about its joint, with the points `choice` gives its
// markers; returns false when they cannot place it.
bool PlaceSegment(const LabellingTemplate& t, int s, const SegmentAnchor& anchor,
                  std::span<const Eigen::Vector3d> points, SegmentChoice& choice, FitBuffers& buffers) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  const Eigen::Vector3d& joint = anchor.joint_in_world;
  std::vector<Eigen::Vector3d>& reference = buffers.reference;
  std::vector<Eigen::Vector3d>& observed = buffers.observed;
  reference.assign(1, segment.origin_in_world);
  observed.assign(1, joint);
  int farthest = -1;
  double farthest_m = 0.0;
  for (std::size_t k = 0; k < segment.markers.size(); ++k) {
    if (choice.points[k] < 0) continue;
    const Eigen::Vector3d& ref = t.reference_in_world[static_cast<std::size_t>(segment.markers[k])];
    reference.push_back(ref);
    observed.push_back(points[static_cast<std::size_t>(choice.points[k])]);
    const double reach = (ref - segment.origin_in_world).norm();
    if (reach > farthest_m) {
      farthest_m = reach;
      farthest = static_cast<int>(reference.size()) - 1;
    }
  }
  SegmentPose& placed = choice.placed;
  placed.joint_in_world = joint;
  if (farthest < 0) {
    placed.world_from_reference = anchor.parent_rotation;
    return true;
  }
  if (reference.size() >= 4) {
    // Three or more markers place the segment by themselves: the joint,
    // placed from the template's proportions, may be centimetres off.
    const std::optional<SegmentPlacement> free =
        FitSegmentPlacement(std::span(reference).subspan(1), std::span(observed).subspan(1), anchor.scale,
                            /*estimate_scale=*/false);
    if (free) {
      placed.world_from_reference = free->world_from_reference;
      placed.joint_in_world = free->Place(segment.origin_in_world);
      return true;
    }
  }
  std::optional<SegmentPlacement> placement;
  if (reference.size() >= 3) placement = FitSegmentPlacement(reference, observed, anchor.scale, false);
  if (placement) {
    placed.world_from_reference = placement->world_from_reference;
  } else {
    // One marker (or markers in line with the joint): the shortest turn
    // from the parent's pose that points the farthest one at its point.
    const Eigen::Vector3d from =
        anchor.parent_rotation * (reference[static_cast<std::size_t>(farthest)] - reference[0]);
    const Eigen::Vector3d to = observed[static_cast<std::size_t>(farthest)] - joint;
    if (from.norm() < 1e-9 || to.norm() < 1e-9) return false;
    placed.world_from_reference = Align(from, to) * anchor.parent_rotation;
  }
  return true;
}

// The search for a segment's points skips a choice when a lower bound on
// its cost (what its absent markers and its rigidity cost before any fit)
// exceeds the best cost found by more than rounding could account for.
constexpr double kBoundShare = 1e-9;
bool SurelyAbove(double bound, double limit) { return bound * (1.0 - kBoundShare) > limit; }

const SegmentChoice& ChooseSegmentPoints(const LabellingTemplate& t, int s, const SegmentAnchor& anchor,
                                         std::span<const Eigen::Vector3d> points, const Eigen::MatrixXd* spread_m,
                                         std::vector<char>& taken, bool look_ahead, double limit,
                                         PoseBuffers& buffers);

// What the best choices of segment s's children with markers cost when s
// is placed as `choice` says: a segment's markers are chosen with the next
// segment's in view, so that a foot does not take its toe's marker. The
// choice's points are taken meanwhile. Infinite when the sum surely exceeds
// `limit` (the choice cannot be the best then).
double ChildrenCost(const LabellingTemplate& t, int s, double scale, std::span<const Eigen::Vector3d> points,
                    const Eigen::MatrixXd* spread_m, std::vector<char>& taken, const SegmentChoice& choice,
                    double limit, PoseBuffers& buffers) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  if (segment.children.empty()) return 0.0;
  for (const int j : choice.points) {
    if (j >= 0) taken[static_cast<std::size_t>(j)] = 1;
  }
  double cost = 0.0;
  for (const int c : segment.children) {
    const LabellingSegment& child = t.segments[static_cast<std::size_t>(c)];
    if (child.markers.empty()) continue;
    const SegmentAnchor anchor{choice.placed.Place(scale, segment.origin_in_world, child.origin_in_world),
                               choice.placed.world_from_reference, scale};
    // With slack, so that a child's cost near the limit is found exactly.
    const double child_limit = limit - cost + kBoundShare * std::abs(limit);
    cost += ChooseSegmentPoints(t, c, anchor, points, spread_m, taken, /*look_ahead=*/false, child_limit, buffers)
                .cost;
    if (!(cost <= limit + kBoundShare * std::abs(limit))) {
      cost = std::numeric_limits<double>::infinity();
      break;
    }
  }
  // Candidates are free points, so the choice's were free before.
  for (const int j : choice.points) {
    if (j >= 0) taken[static_cast<std::size_t>(j)] = 0;
  }
  return cost;
}

// Best points for segment s's markers (each may go without), its joint held
// at the place the parent's pose puts it. Of choices that cost the same, the
// first in the order "no point, then the candidates nearest first" for each
// marker in turn wins. The choices are tried in another order (candidates
// before none, so that a good choice is found early and bounds the rest),
// which finds the same best. The best's cost is infinite when it surely
// exceeds `limit` (then no choice is made).
const SegmentChoice& ChooseSegmentPoints(const LabellingTemplate& t, int s, const SegmentAnchor& anchor,
                                         std::span<const Eigen::Vector3d> points, const Eigen::MatrixXd* spread_m,
                                         std::vector<char>& taken, bool look_ahead, double limit,
                                         PoseBuffers& buffers) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  const Eigen::Vector3d& joint = anchor.joint_in_world;
  const Eigen::Matrix3d& parent_rotation = anchor.parent_rotation;
  const std::size_t count = segment.markers.size();
  ChoiceBuffers& level = buffers.levels[look_ahead ? 0 : 1];

  level.candidates.resize(count);
  level.candidate_count.assign(count, 0);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d offset =
        anchor.scale *
        (t.reference_in_world[static_cast<std::size_t>(segment.markers[k])] - segment.origin_in_world);
    const double reach = offset.norm();
    const Eigen::Vector3d expected_direction = parent_rotation * offset;
    const Eigen::Vector3d expected = joint + expected_direction;
    std::vector<std::pair<double, int>>& near = level.near;
    near.clear();
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (taken[j]) continue;
      const Eigen::Vector3d d = points[j] - joint;
      if (std::abs(d.norm() - reach) > kReachToleranceM + kReachToleranceShare * reach) continue;
      if (reach > 0.02 && d.norm() > 1e-6) {
        const double angle = std::acos(std::clamp(d.dot(expected_direction) / (d.norm() * reach), -1.0, 1.0));
        if (angle > segment.max_turn_rad + kTurnSlackRad) continue;
      }
      near.emplace_back((points[j] - expected).squaredNorm(), static_cast<int>(j));
    }
    std::sort(near.begin(), near.end());
    const std::size_t kept = std::min(near.size(), static_cast<std::size_t>(kMaxCandidates));
    for (std::size_t i = 0; i < kept; ++i) level.candidates[k][i] = near[i].second;
    level.candidate_count[k] = static_cast<int>(kept);
  }

  SegmentChoice& best = level.best;
  SegmentChoice& trial = level.trial;
  best.points.clear();
  best.cost = std::numeric_limits<double>::infinity();
  trial.points.assign(count, -1);
  trial.rank.assign(count, 0);
  const double absent2 = std::pow(kAbsentCostM * anchor.scale, 2);
  const auto rigidity = [&](int a, int b) {
    if (spread_m == nullptr) return 0.0;
    const double spread = (*spread_m)(a, b);
    return spread > kRigidSpreadM ? kRigidityWeight * std::pow(spread - kRigidSpreadM, 2) : 0.0;
  };
  // Below this a choice may still matter.
  const auto bar = [&]() { return std::min(best.cost, limit); };
  const auto beats_best = [&](double cost) {
    return cost < best.cost || (cost == best.cost && !best.points.empty() && trial.rank < best.rank);
  };
  auto evaluate = [&]() {
    if (!PlaceSegment(t, s, anchor, points, trial, buffers.fit)) return;
    double cost = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      if (trial.points[k] < 0) {
        cost += absent2;
        continue;
      }
      const Eigen::Vector3d placed = trial.placed.Place(
          anchor.scale, segment.origin_in_world, t.reference_in_world[static_cast<std::size_t>(segment.markers[k])]);
      cost += (placed - points[static_cast<std::size_t>(trial.points[k])]).squaredNorm();
    }
    // Markers of one segment keep their distances while the body moves.
    for (std::size_t a = 0; a < count; ++a) {
      for (std::size_t b = a + 1; b < count; ++b) {
        if (trial.points[a] >= 0 && trial.points[b] >= 0) cost += rigidity(trial.points[a], trial.points[b]);
      }
    }
    const double drift = (trial.placed.joint_in_world - joint).norm() - kJointDriftM * anchor.scale;
    if (drift > 0.0) cost += drift * drift;
    if (TurnAngle(parent_rotation, trial.placed.world_from_reference) > segment.max_turn_rad + kTurnSlackRad) {
      return;
    }
    if (look_ahead && beats_best(cost)) {
      const double children_limit = best.cost - cost + kBoundShare * std::abs(best.cost);
      cost += ChildrenCost(t, s, anchor.scale, points, spread_m, taken, trial, children_limit, buffers);
    }
    if (beats_best(cost)) {
      best = trial;
      best.cost = cost;
    }
  };
  // Marker k onwards, `bound` the cost of the choices before it.
  auto recurse = [&](auto&& self, std::size_t k, double bound) -> void {
    if (SurelyAbove(bound, bar())) return;
    if (k == count) {
      evaluate();
      return;
    }
    for (int i = 0; i < level.candidate_count[k]; ++i) {
      const int j = level.candidates[k][static_cast<std::size_t>(i)];
      double with = bound;
      bool used = false;
      for (std::size_t a = 0; a < k && !used; ++a) {
        used = trial.points[a] == j;
        if (trial.points[a] >= 0) with += rigidity(trial.points[a], j);
      }
      if (used) continue;
      trial.points[k] = j;
      trial.rank[k] = i + 1;
      self(self, k + 1, with);
    }
    trial.points[k] = -1;
    trial.rank[k] = 0;
    self(self, k + 1, bound + absent2);
  };
  recurse(recurse, 0, 0.0);
  if (!(best.cost <= limit)) best.cost = std::numeric_limits<double>::infinity();
  if (best.points.empty()) {
    best.points.assign(count, -1);
    best.placed = {parent_rotation, joint};
  }
  return best;
}

struct PoseResult {
  std::vector<int> point_of_marker;
  BodyPose pose;
  double cost = 0.0;
};

// The walk down the segment tree from a placed root.
PoseResult Walk(const LabellingTemplate& t, const RigidBody& body, std::span<const Eigen::Vector3d> points,
                const Eigen::MatrixXd* spread_m, PoseBuffers& buffers) {
  PoseResult result;
  result.point_of_marker.assign(static_cast<std::size_t>(t.MarkerCount()), -1);
  BodyPose& pose = result.pose;
  pose.scale = body.scale;
  pose.segments.assign(t.segments.size(), SegmentPose{body.root.world_from_reference, Eigen::Vector3d::Zero()});
  const Eigen::Vector3d& root = t.segments.front().origin_in_world;
  std::vector<char> taken(points.size(), 0);
  const double capture2 = std::pow(kTrunkCaptureM * body.scale, 2);
  for (int s = 0; s < t.SegmentCount(); ++s) {
    const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
    SegmentPose& placed = pose.segments[static_cast<std::size_t>(s)];
    if (segment.parent < 0) {
      // A root: its markers to the nearest free points of the rigid fit.
      placed.joint_in_world = body.root.Place(body.scale, root, segment.origin_in_world);
      buffers.fit.expected.clear();
      for (const int m : segment.markers) {
        buffers.fit.expected.push_back(
            body.root.Place(body.scale, root, t.reference_in_world[static_cast<std::size_t>(m)]));
      }
      AssignWithinCapture(buffers.fit.expected, points, &taken, capture2, buffers.fit.cost, buffers.fit.pairs);
      for (std::size_t k = 0; k < segment.markers.size(); ++k) {
        const int j = buffers.fit.pairs[k];
        if (j < 0) continue;
        result.point_of_marker[static_cast<std::size_t>(segment.markers[k])] = j;
        taken[static_cast<std::size_t>(j)] = 1;
      }
      continue;
    }
    const auto parent = static_cast<std::size_t>(segment.parent);
    const SegmentAnchor anchor{pose.segments[parent].Place(pose.scale, t.segments[parent].origin_in_world,
                                                           segment.origin_in_world),
                               pose.segments[parent].world_from_reference, pose.scale};
    const SegmentChoice& choice =
        ChooseSegmentPoints(t, s, anchor, points, spread_m, taken, /*look_ahead=*/true,
                            std::numeric_limits<double>::infinity(), buffers);
    placed = choice.placed;
    for (std::size_t k = 0; k < segment.markers.size(); ++k) {
      const int j = choice.points[k];
      if (j < 0) continue;
      result.point_of_marker[static_cast<std::size_t>(segment.markers[k])] = j;
      taken[static_cast<std::size_t>(j)] = 1;
    }
  }
  const double absent2 = std::pow(kAbsentCostM * body.scale, 2);
  for (int m = 0; m < t.MarkerCount(); ++m) {
    const int j = result.point_of_marker[static_cast<std::size_t>(m)];
    result.cost += j < 0 ? absent2 : (pose.PlaceMarker(t, m) - points[static_cast<std::size_t>(j)]).squaredNorm();
  }
  return result;
}

}  // namespace

std::optional<PoseIdentification> IdentifyStandingPose(const LabellingTemplate& labelling_template,
                                                       std::span<const Eigen::Vector3d> points_in_world,
                                                       const Eigen::MatrixXd* spread_m) {
  const LabellingTemplate& t = labelling_template;
  if (t.MarkerCount() == 0 || t.segments.empty() || points_in_world.size() < 3) return std::nullopt;
  const std::vector<int> trunk = TrunkMarkers(t);
  if (trunk.size() < 3) return std::nullopt;

  double template_low = std::numeric_limits<double>::infinity(), template_high = -template_low;
  for (const Eigen::Vector3d& p : t.reference_in_world) {
    template_low = std::min(template_low, p.z());
    template_high = std::max(template_high, p.z());
  }
  double low = std::numeric_limits<double>::infinity(), high = -low;
  std::vector<double> xs, ys;
  for (const Eigen::Vector3d& p : points_in_world) {
    low = std::min(low, p.z());
    high = std::max(high, p.z());
    xs.push_back(p.x());
    ys.push_back(p.y());
  }
  if (!(template_high > template_low) || !(high > low)) return std::nullopt;
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(xs.size() / 2), xs.end());
  std::nth_element(ys.begin(), ys.begin() + static_cast<std::ptrdiff_t>(ys.size() / 2), ys.end());
  const double height_scale = (high - low) / (template_high - template_low);
  const Eigen::Vector3d root = t.segments.front().origin_in_world;

  // Every heading and scale places the trunk; the best few are walked.
  PoseBuffers buffers;
  std::vector<std::pair<double, RigidBody>> placed;
  for (const double factor : kScaleFactors) {
    const double scale = height_scale * factor;
    for (int h = 0; h < kHeadings; ++h) {
      RigidBody body;
      body.scale = scale;
      body.root.world_from_reference =
          Eigen::AngleAxisd(2.0 * std::numbers::pi * h / kHeadings, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      body.root.joint_in_world =
          Eigen::Vector3d(xs[xs.size() / 2], ys[ys.size() / 2], low + scale * (root.z() - template_low));
      const double score = FitTrunk(t, trunk, points_in_world, body, buffers.fit);
      placed.emplace_back(score / (scale * scale), body);
    }
  }
  std::sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PoseResult best;
  best.cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < std::min<std::size_t>(placed.size(), kWalkedPlacements); ++i) {
    RigidBody body = placed[i].second;
    PoseResult result = Walk(t, body, points_in_world, spread_m, buffers);
    // The root again from its own markers alone, then another walk.
    for (int round = 0; round < kRootRounds; ++round) {
      std::vector<Eigen::Vector3d> reference, observed;
      for (const int m : t.segments.front().markers) {
        const int j = result.point_of_marker[static_cast<std::size_t>(m)];
        if (j < 0) continue;
        reference.push_back(t.reference_in_world[static_cast<std::size_t>(m)]);
        observed.push_back(points_in_world[static_cast<std::size_t>(j)]);
      }
      const std::optional<SegmentPlacement> root_fit =
          FitSegmentPlacement(reference, observed, body.scale, /*estimate_scale=*/false);
      if (!root_fit) break;
      RigidBody refitted = body;
      refitted.root = {root_fit->world_from_reference, root_fit->Place(root)};
      PoseResult again = Walk(t, refitted, points_in_world, spread_m, buffers);
      if (!(again.cost < result.cost)) break;
      result = std::move(again);
      body = refitted;
    }
    if (result.cost < best.cost) best = std::move(result);
  }

  PoseIdentification identification;
  identification.point_of_marker = best.point_of_marker;
  identification.scale = best.pose.scale;
  double sum2 = 0.0;
  for (int m = 0; m < t.MarkerCount(); ++m) {
    const int j = best.point_of_marker[static_cast<std::size_t>(m)];
    if (j < 0) continue;
    ++identification.assigned;
    sum2 += (best.pose.PlaceMarker(t, m) - points_in_world[static_cast<std::size_t>(j)]).squaredNorm();
  }
  identification.rms_m = std::sqrt(sum2 / std::max(1, identification.assigned));
  if (identification.assigned < kMinAssignedShare * t.MarkerCount()) return std::nullopt;
  if (identification.rms_m > kMaxRmsM) return std::nullopt;
  return identification;
}

}  // namespace opticap::triangulate

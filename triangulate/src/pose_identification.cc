#include "pose_identification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "opticap/triangulate/min_cost_assignment.h"
#include "segment_placement.h"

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

struct BodyPose {
  double scale = 1.0;
  std::vector<Eigen::Matrix3d> world_from_reference;  // per segment
  std::vector<Eigen::Vector3d> joint_in_world;        // per segment: where its origin is
};

Eigen::Vector3d PlaceMarker(const LabellingTemplate& t, const BodyPose& pose, int marker) {
  const int s = t.segment_of_marker[static_cast<std::size_t>(marker)];
  return pose.joint_in_world[static_cast<std::size_t>(s)] +
         pose.scale * (pose.world_from_reference[static_cast<std::size_t>(s)] *
                       (t.reference_in_world[static_cast<std::size_t>(marker)] -
                        t.segments[static_cast<std::size_t>(s)].origin_in_world));
}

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

// The template placed rigidly (root segment only): world = offset + scale ·
// rotation · (reference − root origin).
struct RigidBody {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d Place(const Eigen::Vector3d& reference, const Eigen::Vector3d& root) const {
    return offset + scale * (rotation * (reference - root));
  }
};

// Fits the trunk markers to the points from `body` by alternating a
// one-to-one assignment (pairs farther than the capture distance left out)
// and a rigid fit; returns the summed capped squared distance.
double FitTrunk(const LabellingTemplate& t, std::span<const int> trunk, std::span<const Eigen::Vector3d> points,
                RigidBody& body) {
  const Eigen::Vector3d root = t.segments.front().origin_in_world;
  const double capture2 = std::pow(kTrunkCaptureM * body.scale, 2);
  Eigen::MatrixXd cost(static_cast<Eigen::Index>(trunk.size()), static_cast<Eigen::Index>(points.size()));
  double score = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < kTrunkIterations; ++iteration) {
    for (std::size_t i = 0; i < trunk.size(); ++i) {
      const Eigen::Vector3d expected = body.Place(t.reference_in_world[static_cast<std::size_t>(trunk[i])], root);
      for (std::size_t j = 0; j < points.size(); ++j) {
        cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            std::min((points[j] - expected).squaredNorm() - capture2, 0.0);
      }
    }
    const std::vector<int> pairs = MinCostAssignment(cost);
    std::vector<Eigen::Vector3d> reference, observed;
    score = 0.0;
    for (std::size_t i = 0; i < trunk.size(); ++i) {
      const int j = pairs[i];
      const double c = j >= 0 ? cost(static_cast<Eigen::Index>(i), j) : 0.0;
      score += c + capture2;
      if (j < 0 || c >= 0.0) continue;
      reference.push_back(t.reference_in_world[static_cast<std::size_t>(trunk[i])]);
      observed.push_back(points[static_cast<std::size_t>(j)]);
    }
    const std::optional<SegmentPlacement> placement =
        FitSegmentPlacement(reference, observed, body.scale, /*estimate_scale=*/false);
    if (!placement) break;
    body.rotation = placement->world_from_reference;
    body.offset = placement->observed_centroid +
                  body.scale * (placement->world_from_reference * (root - placement->reference_centroid));
  }
  return score;
}

// The rotation turning direction `from` onto `to` by the shortest arc.
Eigen::Matrix3d Align(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

double TurnAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

struct SegmentChoice {
  std::vector<int> points;  // per segment marker, a point or -1
  Eigen::Matrix3d world_from_reference = Eigen::Matrix3d::Identity();
  Eigen::Vector3d joint_in_world = Eigen::Vector3d::Zero();  // where the fit puts the segment's origin
  double cost = std::numeric_limits<double>::infinity();
};

// Places segment s about its joint, with the points `choice` gives its
// markers; returns false when they cannot place it.
bool PlaceSegment(const LabellingTemplate& t, int s, const BodyPose& pose, std::span<const Eigen::Vector3d> points,
                  SegmentChoice& choice) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  const Eigen::Vector3d& joint = pose.joint_in_world[static_cast<std::size_t>(s)];
  const Eigen::Matrix3d& parent_rotation = pose.world_from_reference[static_cast<std::size_t>(segment.parent)];
  std::vector<Eigen::Vector3d> reference{segment.origin_in_world}, observed{joint};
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
  if (farthest < 0) {
    choice.world_from_reference = parent_rotation;
    choice.joint_in_world = joint;
    return true;
  }
  choice.joint_in_world = joint;
  if (reference.size() >= 4) {
    // Three or more markers place the segment by themselves: the joint,
    // placed from the template's proportions, may be centimetres off.
    const std::optional<SegmentPlacement> free = FitSegmentPlacement(
        std::span(reference).subspan(1), std::span(observed).subspan(1), pose.scale, /*estimate_scale=*/false);
    if (free) {
      choice.world_from_reference = free->world_from_reference;
      choice.joint_in_world = free->Place(segment.origin_in_world);
      return true;
    }
  }
  std::optional<SegmentPlacement> placement;
  if (reference.size() >= 3) placement = FitSegmentPlacement(reference, observed, pose.scale, false);
  if (placement) {
    choice.world_from_reference = placement->world_from_reference;
  } else {
    // One marker (or markers in line with the joint): the shortest turn
    // from the parent's pose that points the farthest one at its point.
    const Eigen::Vector3d from = parent_rotation * (reference[static_cast<std::size_t>(farthest)] - reference[0]);
    const Eigen::Vector3d to = observed[static_cast<std::size_t>(farthest)] - joint;
    if (from.norm() < 1e-9 || to.norm() < 1e-9) return false;
    choice.world_from_reference = Align(from, to) * parent_rotation;
  }
  return true;
}

SegmentChoice ChooseSegmentPoints(const LabellingTemplate& t, int s, const BodyPose& pose,
                                  std::span<const Eigen::Vector3d> points, const Eigen::MatrixXd* spread_m,
                                  const std::vector<char>& taken, bool look_ahead);

// What the best choices of segment s's children with markers cost when s
// is placed as `choice` says: a segment's markers are chosen with the next
// segment's in view, so that a foot does not take its toe's marker.
double ChildrenCost(const LabellingTemplate& t, int s, const BodyPose& pose, std::span<const Eigen::Vector3d> points,
                    const Eigen::MatrixXd* spread_m, const std::vector<char>& taken, const SegmentChoice& choice) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  if (segment.children.empty()) return 0.0;
  BodyPose placed = pose;
  placed.world_from_reference[static_cast<std::size_t>(s)] = choice.world_from_reference;
  placed.joint_in_world[static_cast<std::size_t>(s)] = choice.joint_in_world;
  std::vector<char> now_taken = taken;
  for (const int j : choice.points) {
    if (j >= 0) now_taken[static_cast<std::size_t>(j)] = 1;
  }
  double cost = 0.0;
  for (const int c : segment.children) {
    const LabellingSegment& child = t.segments[static_cast<std::size_t>(c)];
    if (child.markers.empty()) continue;
    placed.joint_in_world[static_cast<std::size_t>(c)] =
        choice.joint_in_world +
        pose.scale * (choice.world_from_reference * (child.origin_in_world - segment.origin_in_world));
    cost += ChooseSegmentPoints(t, c, placed, points, spread_m, now_taken, /*look_ahead=*/false).cost;
  }
  return cost;
}

// Best points for segment s's markers (each may go without), its joint held
// at the place the parent's pose puts it.
SegmentChoice ChooseSegmentPoints(const LabellingTemplate& t, int s, const BodyPose& pose,
                                  std::span<const Eigen::Vector3d> points, const Eigen::MatrixXd* spread_m,
                                  const std::vector<char>& taken, bool look_ahead) {
  const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
  const Eigen::Vector3d& joint = pose.joint_in_world[static_cast<std::size_t>(s)];
  const Eigen::Matrix3d& parent_rotation = pose.world_from_reference[static_cast<std::size_t>(segment.parent)];
  const std::size_t count = segment.markers.size();

  std::vector<std::vector<int>> candidates(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d offset =
        pose.scale * (t.reference_in_world[static_cast<std::size_t>(segment.markers[k])] - segment.origin_in_world);
    const double reach = offset.norm();
    const Eigen::Vector3d expected_direction = parent_rotation * offset;
    const Eigen::Vector3d expected = joint + expected_direction;
    std::vector<std::pair<double, int>> near;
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
    if (near.size() > static_cast<std::size_t>(kMaxCandidates)) near.resize(kMaxCandidates);
    for (const auto& [distance2, j] : near) candidates[k].push_back(j);
  }

  SegmentChoice best;
  SegmentChoice trial;
  trial.points.assign(count, -1);
  const double absent2 = std::pow(kAbsentCostM * pose.scale, 2);
  // Every distinct choice of candidates (or none) for the markers in turn.
  auto evaluate = [&]() {
    if (!PlaceSegment(t, s, pose, points, trial)) return;
    double cost = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      if (trial.points[k] < 0) {
        cost += absent2;
        continue;
      }
      const Eigen::Vector3d placed =
          trial.joint_in_world + pose.scale * (trial.world_from_reference *
                                (t.reference_in_world[static_cast<std::size_t>(segment.markers[k])] -
                                 segment.origin_in_world));
      cost += (placed - points[static_cast<std::size_t>(trial.points[k])]).squaredNorm();
    }
    if (spread_m != nullptr) {
      // Markers of one segment keep their distances while the body moves.
      for (std::size_t a = 0; a < count; ++a) {
        for (std::size_t b = a + 1; b < count; ++b) {
          if (trial.points[a] < 0 || trial.points[b] < 0) continue;
          const double spread = (*spread_m)(trial.points[a], trial.points[b]);
          if (spread > kRigidSpreadM) cost += kRigidityWeight * std::pow(spread - kRigidSpreadM, 2);
        }
      }
    }
    const double drift = (trial.joint_in_world - joint).norm() - kJointDriftM * pose.scale;
    if (drift > 0.0) cost += drift * drift;
    if (TurnAngle(parent_rotation, trial.world_from_reference) > segment.max_turn_rad + kTurnSlackRad) return;
    if (look_ahead && cost < best.cost) cost += ChildrenCost(t, s, pose, points, spread_m, taken, trial);
    if (cost < best.cost) {
      best = trial;
      best.cost = cost;
    }
  };
  auto recurse = [&](auto&& self, std::size_t k) -> void {
    if (k == count) {
      evaluate();
      return;
    }
    trial.points[k] = -1;
    self(self, k + 1);
    for (const int j : candidates[k]) {
      if (std::find(trial.points.begin(), trial.points.begin() + static_cast<std::ptrdiff_t>(k), j) !=
          trial.points.begin() + static_cast<std::ptrdiff_t>(k)) {
        continue;
      }
      trial.points[k] = j;
      self(self, k + 1);
    }
    trial.points[k] = -1;
  };
  recurse(recurse, 0);
  if (best.points.empty()) {
    best.points.assign(count, -1);
    best.world_from_reference = parent_rotation;
    best.joint_in_world = joint;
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
                const Eigen::MatrixXd* spread_m) {
  PoseResult result;
  result.point_of_marker.assign(static_cast<std::size_t>(t.MarkerCount()), -1);
  BodyPose& pose = result.pose;
  pose.scale = body.scale;
  pose.world_from_reference.assign(t.segments.size(), body.rotation);
  pose.joint_in_world.assign(t.segments.size(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d root = t.segments.front().origin_in_world;
  std::vector<char> taken(points.size(), 0);
  const double capture2 = std::pow(kTrunkCaptureM * body.scale, 2);
  for (int s = 0; s < t.SegmentCount(); ++s) {
    const LabellingSegment& segment = t.segments[static_cast<std::size_t>(s)];
    if (segment.parent < 0) {
      // A root: its markers to the nearest free points of the rigid fit.
      pose.joint_in_world[static_cast<std::size_t>(s)] = body.Place(segment.origin_in_world, root);
      Eigen::MatrixXd cost(static_cast<Eigen::Index>(segment.markers.size()),
                           static_cast<Eigen::Index>(points.size()));
      for (std::size_t k = 0; k < segment.markers.size(); ++k) {
        const Eigen::Vector3d expected =
            body.Place(t.reference_in_world[static_cast<std::size_t>(segment.markers[k])], root);
        for (std::size_t j = 0; j < points.size(); ++j) {
          cost(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) =
              taken[j] ? 0.0 : std::min((points[j] - expected).squaredNorm() - capture2, 0.0);
        }
      }
      const std::vector<int> pairs = MinCostAssignment(cost);
      for (std::size_t k = 0; k < segment.markers.size(); ++k) {
        const int j = pairs[k];
        if (j < 0 || cost(static_cast<Eigen::Index>(k), j) >= 0.0) continue;
        result.point_of_marker[static_cast<std::size_t>(segment.markers[k])] = j;
        taken[static_cast<std::size_t>(j)] = 1;
      }
      continue;
    }
    const int parent = segment.parent;
    pose.joint_in_world[static_cast<std::size_t>(s)] =
        pose.joint_in_world[static_cast<std::size_t>(parent)] +
        pose.scale * (pose.world_from_reference[static_cast<std::size_t>(parent)] *
                      (segment.origin_in_world - t.segments[static_cast<std::size_t>(parent)].origin_in_world));
    const SegmentChoice choice = ChooseSegmentPoints(t, s, pose, points, spread_m, taken, /*look_ahead=*/true);
    pose.world_from_reference[static_cast<std::size_t>(s)] = choice.world_from_reference;
    pose.joint_in_world[static_cast<std::size_t>(s)] = choice.joint_in_world;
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
    result.cost += j < 0 ? absent2 : (PlaceMarker(t, pose, m) - points[static_cast<std::size_t>(j)]).squaredNorm();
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
  std::vector<std::pair<double, RigidBody>> placed;
  for (const double factor : kScaleFactors) {
    const double scale = height_scale * factor;
    for (int h = 0; h < kHeadings; ++h) {
      RigidBody body;
      body.scale = scale;
      body.rotation =
          Eigen::AngleAxisd(2.0 * std::numbers::pi * h / kHeadings, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      body.offset = Eigen::Vector3d(xs[xs.size() / 2], ys[ys.size() / 2], low + scale * (root.z() - template_low));
      const double score = FitTrunk(t, trunk, points_in_world, body);
      placed.emplace_back(score / (scale * scale), body);
    }
  }
  std::sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PoseResult best;
  best.cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < std::min<std::size_t>(placed.size(), kWalkedPlacements); ++i) {
    RigidBody body = placed[i].second;
    PoseResult result = Walk(t, body, points_in_world, spread_m);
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
      refitted.rotation = root_fit->world_from_reference;
      refitted.offset = root_fit->Place(root);
      PoseResult again = Walk(t, refitted, points_in_world, spread_m);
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
    sum2 += (PlaceMarker(t, best.pose, m) - points_in_world[static_cast<std::size_t>(j)]).squaredNorm();
  }
  identification.rms_m = std::sqrt(sum2 / std::max(1, identification.assigned));
  if (identification.assigned < kMinAssignedShare * t.MarkerCount()) return std::nullopt;
  if (identification.rms_m > kMaxRmsM) return std::nullopt;
  return identification;
}

}  // namespace opticap::triangulate

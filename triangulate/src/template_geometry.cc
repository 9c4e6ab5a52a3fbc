#include "template_geometry.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace opticap::triangulate {
namespace {

// Two segments are mirror twins when every marker of one, mirrored across
// the body's midline, has its own marker of the other within this fraction
// of the segment's size (or kTwinFloorM).
constexpr double kTwinTolerance = 0.3;
constexpr double kTwinFloorM = 0.05;
constexpr double kMinMirrorOffsetM = 0.03;

double Size(const LabellingTemplate& labelling_template, const std::vector<int>& markers) {
  double size = 0.0;
  for (const int a : markers) {
    for (const int b : markers) {
      size = std::max(size, (labelling_template.reference_in_world[a] - labelling_template.reference_in_world[b]).norm());
    }
  }
  return size;
}

bool MirrorTwins(const LabellingTemplate& labelling_template, const std::vector<int>& a, const std::vector<int>& b,
                 const Eigen::Vector3d& axis, const Eigen::Vector3d& midline) {
  if (a.size() != b.size()) return false;
  const double tolerance = std::max(kTwinFloorM, kTwinTolerance * Size(labelling_template, a));
  std::vector<char> taken(b.size(), 0);
  for (const int marker : a) {
    const Eigen::Vector3d& p = labelling_template.reference_in_world[marker];
    const Eigen::Vector3d mirrored = p - 2.0 * axis.dot(p - midline) * axis;
    bool found = false;
    for (std::size_t j = 0; j < b.size() && !found; ++j) {
      if (taken[j] || (labelling_template.reference_in_world[b[j]] - mirrored).norm() > tolerance) continue;
      taken[j] = 1;
      found = true;
    }
    if (!found) return false;
  }
  return true;
}

// The (at most) four markers of a segment that span the most volume, or
// area when they are flat.
std::vector<int> WidestFour(const LabellingTemplate& labelling_template, const std::vector<int>& markers) {
  if (markers.size() <= 4) return markers;
  const auto& r = labelling_template.reference_in_world;
  std::vector<int> best;
  double best_measure = -1.0;
  const std::size_t n = markers.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      for (std::size_t c = b + 1; c < n; ++c)
        for (std::size_t d = c + 1; d < n; ++d) {
          const Eigen::Vector3d& p = r[markers[a]];
          const double area = (r[markers[b]] - p).cross(r[markers[c]] - p).norm() +
                              (r[markers[b]] - p).cross(r[markers[d]] - p).norm();
          const double measure =
              std::abs(SignedVolume(p, r[markers[b]], r[markers[c]], r[markers[d]])) + 1e-3 * area;
          if (measure > best_measure) {
            best_measure = measure;
            best = {markers[a], markers[b], markers[c], markers[d]};
          }
        }
  return best;
}

}  // namespace

double SignedVolume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

TemplateGeometry AnalyseTemplate(const LabellingTemplate& labelling_template) {
  TemplateGeometry geometry;
  const int segments = labelling_template.SegmentCount();
  geometry.seed.assign(segments, 0);
  geometry.seed_markers.assign(segments, {});
  geometry.shared_joints.assign(segments, {});

  // Lateral axis: the horizontal direction of largest spread of the markers.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector3d mean3 = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : labelling_template.reference_in_world) {
    mean += p.head<2>();
    mean3 += p;
  }
  const double count = static_cast<double>(std::max(1, labelling_template.MarkerCount()));
  mean /= count;
  mean3 /= count;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : labelling_template.reference_in_world) {
    const Eigen::Vector2d d = p.head<2>() - mean;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d axis = solver.eigenvectors().col(1);
  geometry.lateral_axis = Eigen::Vector3d(axis.x(), axis.y(), 0.0).normalized();
  // The midline: halfway between the extremes along the axis (a marker set
  // need not be symmetric, its body is).
  double low = 0.0, high = 0.0;
  bool first = true;
  for (const Eigen::Vector3d& p : labelling_template.reference_in_world) {
    const double along = geometry.lateral_axis.dot(p - mean3);
    if (first || along < low) low = along;
    if (first || along > high) high = along;
    first = false;
  }
  geometry.midline_point = mean3 + 0.5 * (low + high) * geometry.lateral_axis;
  // Seeds: three or more markers and no mirror twin (a segment on the
  // midline mirrors onto itself, which is no twin).
  for (int s = 0; s < segments; ++s) {
    const std::vector<int>& markers = labelling_template.segments[s].markers;
    if (markers.size() < 3) continue;
    bool twin = false;
    for (int other = 0; other < segments && !twin; ++other) {
      twin = other != s && MirrorTwins(labelling_template, markers, labelling_template.segments[other].markers,
                                       geometry.lateral_axis, geometry.midline_point);
    }
    if (twin) continue;
    geometry.seed[s] = 1;
    geometry.seed_markers[s] = WidestFour(labelling_template, markers);
  }
  // Stand-ins: up to kStandInDepth further segments beyond a neighbour that
  // cannot be placed by its own markers and one joint (fewer than two).
  constexpr int kStandInDepth = 2;
  const auto needs_stand_in = [&](int s) { return labelling_template.segments[s].markers.size() < 2; };
  for (int s = 0; s < segments; ++s) {
    const LabellingSegment& segment = labelling_template.segments[s];
    std::vector<SharedJoint>& shared = geometry.shared_joints[s];
    if (segment.parent >= 0) {
      SharedJoint joint{segment.origin_in_world, {}, {}};
      for (int up = segment.parent; up >= 0 && static_cast<int>(joint.via.size()) <= kStandInDepth;
           up = labelling_template.segments[up].parent) {
        joint.via.push_back(up);
        if (!needs_stand_in(up)) break;
      }
      shared.push_back(std::move(joint));
    }
    for (const int child : segment.children) {
      SharedJoint joint{labelling_template.segments[child].origin_in_world, {child}, {}};
      std::vector<int> level = {child};
      for (int depth = 0; depth < kStandInDepth; ++depth) {
        std::vector<int> next;
        for (const int c : level) {
          if (!needs_stand_in(c)) continue;
          for (const int grandchild : labelling_template.segments[c].children) next.push_back(grandchild);
        }
        joint.via.insert(joint.via.end(), next.begin(), next.end());
        level = std::move(next);
      }
      shared.push_back(std::move(joint));
    }
  }
  // Turns between a segment and each of its joints' vias.
  const auto turn_between = [&](int below, int above) {  // `above` an ancestor of `below`
    double turn = 0.0;
    for (int s = below; s >= 0 && s != above; s = labelling_template.segments[s].parent) {
      turn += labelling_template.segments[s].max_turn_rad;
    }
    return std::min(turn, 3.141592653589793);
  };
  for (int s = 0; s < segments; ++s) {
    for (SharedJoint& joint : geometry.shared_joints[s]) {
      for (const int via : joint.via) {
        bool via_above = false;
        for (int up = labelling_template.segments[s].parent; up >= 0 && !via_above;
             up = labelling_template.segments[up].parent) {
          via_above = up == via;
        }
        joint.max_turn_rad.push_back(via_above ? turn_between(s, via) : turn_between(via, s));
      }
    }
  }
  geometry.side_reference.assign(segments, -1);
  for (int s = 0; s < segments; ++s) {
    for (int up = s; up >= 0; up = labelling_template.segments[up].parent) {
      if (geometry.seed[up]) {
        geometry.side_reference[s] = up;
        break;
      }
    }
  }

  // Mirror markers: the nearest marker to a marker's mirror image, within
  // kTwinFloorM, when it is off the midline.
  geometry.mirror_marker.assign(labelling_template.MarkerCount(), -1);
  for (int m = 0; m < labelling_template.MarkerCount(); ++m) {
    const Eigen::Vector3d& p = labelling_template.reference_in_world[m];
    const double along = geometry.lateral_axis.dot(p - geometry.midline_point);
    if (std::abs(along) < kMinMirrorOffsetM) continue;
    const Eigen::Vector3d mirrored = p - 2.0 * along * geometry.lateral_axis;
    double best = kTwinFloorM;
    for (int n = 0; n < labelling_template.MarkerCount(); ++n) {
      const double distance = (labelling_template.reference_in_world[n] - mirrored).norm();
      if (n != m && distance < best) {
        best = distance;
        geometry.mirror_marker[m] = n;
      }
    }
  }
  return geometry;
}

}  // namespace opticap::triangulate

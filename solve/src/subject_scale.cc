#include "opticap/solve/subject_scale.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "opticap/core/error.h"

namespace opticap::solve {
namespace {

constexpr int kMaxFrames = 200;
constexpr double kMinPairDistanceM = 0.03;

}  // namespace

double EstimateSubjectScale(const core::BodyTemplate& body, const core::MarkerTrajectories& take,
                            const MarkerBinding& binding, const std::vector<FrameRange>& ranges) {
  const std::vector<int> frames = FramesOfRanges(ranges, take.FrameCount(), "subject scale");
  const std::vector<core::MarkerAttachment>& markers = body.marker_set.markers;
  struct Pair {
    int a, b;
    double template_distance_m;
  };
  std::vector<Pair> pairs;
  for (std::size_t a = 0; a < markers.size(); ++a) {
    for (std::size_t b = a + 1; b < markers.size(); ++b) {
      if (markers[a].joint != markers[b].joint) continue;
      if (binding.trajectory_of_marker[a] < 0 || binding.trajectory_of_marker[b] < 0) continue;
      const double distance = (markers[a].offset_in_joint - markers[b].offset_in_joint).norm();
      if (distance >= kMinPairDistanceM) pairs.push_back({static_cast<int>(a), static_cast<int>(b), distance});
    }
  }
  const std::size_t step = std::max<std::size_t>(1, frames.size() / kMaxFrames);
  std::vector<double> ratios;
  for (std::size_t index = 0; index < frames.size(); index += step) {
    const int frame = frames[index];
    for (const Pair& pair : pairs) {
      const core::MarkerSample& a = take.At(frame, binding.trajectory_of_marker[pair.a]);
      const core::MarkerSample& b = take.At(frame, binding.trajectory_of_marker[pair.b]);
      if (!a.Present() || !b.Present()) continue;
      const double distance = (a.p_in_world - b.p_in_world).norm();
      if (std::isfinite(distance)) ratios.push_back(distance / pair.template_distance_m);
    }
  }
  if (ratios.empty()) return 1.0;
  const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), middle, ratios.end());
  return *middle;
}

core::BodyTemplate ScaledBodyTemplate(const core::BodyTemplate& body, double scale) {
  if (!std::isfinite(scale) || scale <= 0.0) throw core::Error("a template's scale must be finite and positive");
  core::BodyTemplate scaled = body;
  std::vector<core::Joint> joints = body.skeleton.joints();
  for (core::Joint& joint : joints) joint.offset_in_parent *= scale;
  scaled.skeleton = core::Skeleton(std::move(joints));
  for (core::MarkerAttachment& marker : scaled.marker_set.markers) marker.offset_in_joint *= scale;
  for (core::BodyCapsule& capsule : scaled.capsules) {
    capsule.a_in_joint *= scale;
    capsule.b_in_joint *= scale;
    capsule.radius_m *= scale;
  }
  scaled.height_m *= scale;
  return scaled;
}

}  // namespace opticap::solve

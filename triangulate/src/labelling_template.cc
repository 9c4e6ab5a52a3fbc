#include "opticap/triangulate/labelling_template.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/motion.h"

namespace opticap::triangulate {
namespace {

constexpr double kPi = 3.141592653589793;

double MaxTurn(const core::Joint& joint) {
  if (joint.parent < 0 || !joint.limits.enabled) return kPi;
  const int angles = joint.type == core::JointType::kHinge ? 1 : joint.type == core::JointType::kUniversal ? 2 : 3;
  double turn = 0.0;
  for (int i = 0; i < angles; ++i) {
    turn += std::max(std::abs(joint.limits.min_rad[i]), std::abs(joint.limits.max_rad[i]));
  }
  return std::min(turn, kPi);
}

}  // namespace

int LabellingTemplate::Find(std::string_view name) const {
  const std::string_view bare = core::WithoutSubjectPrefix(name);
  for (int i = 0; i < MarkerCount(); ++i) {
    if (names[i] == bare) return i;
  }
  return -1;
}

LabellingTemplate MakeLabellingTemplate(const core::Skeleton& skeleton, const core::MarkerSet& marker_set) {
  if (skeleton.JointCount() == 0) throw core::Error("labelling template: the skeleton has no joints");
  if (marker_set.markers.empty()) throw core::Error("labelling template: the marker set has no markers");
  marker_set.Check(skeleton.JointCount());

  LabellingTemplate result;
  const core::WorldPose reference = core::ForwardKinematics(skeleton, core::Pose::Reference(skeleton));

  // Each joint's segment: its own for a movable joint (or a root), its
  // parent's for a fixed one. Parents come first, so the parent's segment
  // is known when a child is reached.
  std::vector<int> segment_of_joint(skeleton.JointCount(), -1);
  for (int j = 0; j < skeleton.JointCount(); ++j) {
    const core::Joint& joint = skeleton.joint(j);
    if (joint.parent >= 0 && joint.type == core::JointType::kFixed) {
      segment_of_joint[j] = segment_of_joint[joint.parent];
      continue;
    }
    LabellingSegment segment;
    segment.name = joint.name;
    segment.joint = j;
    segment.parent = joint.parent >= 0 ? segment_of_joint[joint.parent] : -1;
    segment.origin_in_world = reference.joint_in_world[j];
    segment.max_turn_rad = MaxTurn(joint);
    segment_of_joint[j] = result.SegmentCount();
    if (segment.parent >= 0) result.segments[segment.parent].children.push_back(result.SegmentCount());
    result.segments.push_back(std::move(segment));
  }

  std::map<std::string, int, std::less<>> seen;
  for (const core::MarkerAttachment& marker : marker_set.markers) {
    const std::string bare(core::WithoutSubjectPrefix(marker.name));
    if (bare.empty()) throw core::Error("labelling template: marker \"" + marker.name + "\" has an empty name");
    if (!seen.emplace(bare, result.MarkerCount()).second) {
      throw core::Error("labelling template: marker name \"" + bare + "\" is used twice");
    }
    const int segment = segment_of_joint[marker.joint];
    result.segments[segment].markers.push_back(result.MarkerCount());
    result.names.push_back(bare);
    result.segment_of_marker.push_back(segment);
    result.reference_in_world.push_back(reference.joint_in_world[marker.joint] +
                                        reference.world_from_joint[marker.joint] * marker.offset_in_joint);
  }
  return result;
}

}  // namespace opticap::triangulate

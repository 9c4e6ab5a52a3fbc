#include "opticap/solve/initial_pose.h"

#include <optional>
#include <string>

#include "opticap/core/error.h"
#include "opticap/solve/skeleton_data.h"
#include "opticap/triangulate/segment_placement.h"

namespace opticap::solve {
namespace {

// Point pairs of a rigid fit: where a point sits in a joint's frame in the
// reference pose, and where it was seen.
struct PointPairs {
  std::vector<Eigen::Vector3d> in_joint;
  std::vector<Eigen::Vector3d> in_world;

  void Add(const Eigen::Vector3d& p_in_joint, const Eigen::Vector3d& p_in_world) {
    in_joint.push_back(p_in_joint);
    in_world.push_back(p_in_world);
  }
  std::optional<triangulate::SegmentPlacement> Fit() const {
    return triangulate::FitSegmentPlacement(in_joint, in_world, 1.0, /*estimate_scale=*/false);
  }
};

// The rotation and position of the root: a rigid fit of its own seen
// markers, else of every seen marker where the reference pose has it, else
// only moved onto the seen markers' centroid.
void PlaceRoot(const SkeletonModel& model, const FrameMarkers& markers, const SkeletonData& reference,
               double* root_block) {
  PointPairs own, all;
  const Eigen::Vector3d root_in_reference = reference.joint_in_world[0];
  for (int m = 0; m < model.MarkerCount(); ++m) {
    if (!markers.seen[m]) continue;
    if (model.marker(m).joint == 0) own.Add(model.marker(m).offset_in_joint, markers.marker_in_world[m]);
    all.Add(reference.marker_in_world[m] - root_in_reference, markers.marker_in_world[m]);
  }
  std::optional<triangulate::SegmentPlacement> placement = own.Fit();
  if (!placement) placement = all.Fit();
  if (placement) {
    const Eigen::Quaterniond world_from_root(placement->world_from_reference);
    Eigen::Map<Eigen::Vector3d>{root_block} =
        placement->observed_centroid - placement->world_from_reference * placement->reference_centroid;
    SetJointRotation(model.joint(0).joint, world_from_root, root_block);
    return;
  }
  if (all.in_world.empty()) return;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < all.in_world.size(); ++i) shift += all.in_world[i] - all.in_joint[i];
  Eigen::Map<Eigen::Vector3d>{root_block} = shift / static_cast<double>(all.in_world.size());
}

}  // namespace

std::vector<double> InitialParameters(const SkeletonModel& model, const FrameMarkers& markers) {
  if (static_cast<int>(markers.marker_in_world.size()) != model.MarkerCount() ||
      static_cast<int>(markers.seen.size()) != model.MarkerCount()) {
    throw core::Error("initial pose: " + std::to_string(markers.seen.size()) + " markers for a model of " +
                      std::to_string(model.MarkerCount()));
  }
  std::vector<double> parameters = model.ReferenceParameters();
  SkeletonData reference(model);
  ForwardKinematics(model, parameters, reference);
  PlaceRoot(model, markers, reference, parameters.data());

  std::vector<std::vector<int>> markers_of_joint(model.JointCount());
  for (int m = 0; m < model.MarkerCount(); ++m) markers_of_joint[model.marker(m).joint].push_back(m);
  std::vector<std::vector<int>> children(model.JointCount());
  for (int j = 1; j < model.JointCount(); ++j) children[model.joint(j).joint.parent].push_back(j);

  // Down the tree, parents first, each joint's world frame from its parent's.
  std::vector<Eigen::Quaterniond> world_from_joint(model.JointCount());
  std::vector<Eigen::Vector3d> joint_in_world(model.JointCount());
  world_from_joint[0] = JointRotation(model.joint(0).joint, parameters.data());
  joint_in_world[0] = Eigen::Map<const Eigen::Vector3d>(parameters.data());
  for (int j = 1; j < model.JointCount(); ++j) {
    const core::Joint& joint = model.joint(j).joint;
    const Eigen::Quaterniond& world_from_parent = world_from_joint[joint.parent];
    joint_in_world[j] = joint_in_world[joint.parent] + world_from_parent * joint.offset_in_parent;
    double* block = parameters.data() + model.joint(j).first_parameter;
    if (model.joint(j).parameter_count > 0) {
      PointPairs pairs;
      pairs.Add(Eigen::Vector3d::Zero(), joint_in_world[j]);
      for (int m : markers_of_joint[j]) {
        if (markers.seen[m]) pairs.Add(model.marker(m).offset_in_joint, markers.marker_in_world[m]);
      }
      // A joint without markers of its own (a lower back) turns as its
      // children's markers say, taking those children unbent.
      for (int child : markers_of_joint[j].empty() ? children[j] : std::vector<int>{}) {
        for (int m : markers_of_joint[child]) {
          if (!markers.seen[m]) continue;
          pairs.Add(model.joint(child).joint.offset_in_parent + model.marker(m).offset_in_joint, markers.marker_in_world[m]);
        }
      }
      if (pairs.in_joint.size() >= 3) {
        if (const auto placement = pairs.Fit()) {
          const Eigen::Quaterniond world_from_fit(placement->world_from_reference);
          SetJointRotation(joint, world_from_parent.conjugate() * world_from_fit, block);
        }
      }
    }
    world_from_joint[j] = world_from_parent * JointRotation(joint, block);
  }
  return parameters;
}

}  // namespace opticap::solve

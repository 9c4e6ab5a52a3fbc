#pragma once
// A marker set: which named marker sits on which joint, and where, in the
// joint's frame of the reference pose.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

struct MarkerAttachment {
  std::string name;
  int joint = -1;  // index into the skeleton
  Eigen::Vector3d offset_in_joint = Eigen::Vector3d::Zero();  // metres
  double weight = 1.0;  // relative weight in fitting
};

struct MarkerSet {
  std::string name;
  std::vector<MarkerAttachment> markers;

  int Find(std::string_view marker_name) const;  // -1 when absent
  // Throws Error when a name repeats or a joint index is outside [0, joint_count).
  void Check(int joint_count) const;
};

}  // namespace opticap::core

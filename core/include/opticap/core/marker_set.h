#pragma once
// A marker set: which named marker sits on which joint, and where, in the
// joint's frame of the reference pose.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

// A label without the "<subject>:" prefix Vicon puts before it in C3D files
// ("Bastian:LFHD" → "LFHD", "LFHD" → "LFHD"): what follows the last ':'.
std::string_view WithoutSubjectPrefix(std::string_view label);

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
  // The marker whose name is `label` once both lose any subject prefix
  // (WithoutSubjectPrefix): "Bastian:LFHD" finds "LFHD" and "LFHD" finds
  // "Male:LFHD". An exact match wins; otherwise -1 when no marker or more
  // than one matches.
  int FindIgnoringSubjectPrefix(std::string_view label) const;
  // Throws Error when a name repeats or a joint index is outside [0, joint_count).
  void Check(int joint_count) const;
};

}  // namespace opticap::core

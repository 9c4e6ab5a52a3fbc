#include "opticap/synthetic/bvh_motion_binding.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/shortest_arc.h"
#include "opticap/io/bvh_reader.h"

namespace opticap::synthetic {
namespace {

// A name without a namespace prefix, lower case, without '_' and blanks.
std::string LooseName(std::string_view name) {
  const std::size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string loose;
  for (const char c : name) {
    if (c == '_' || std::isspace(static_cast<unsigned char>(c))) continue;
    loose.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return loose;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// Height of the root above the lowest joint in the rest pose.
double RestRootHeight(const core::Skeleton& skeleton) {
  const core::WorldPose rest = core::ForwardKinematics(skeleton, core::Pose::Reference(skeleton));
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& position : rest.joint_in_world) lowest = std::min(lowest, position.z());
  const std::vector<int> roots = skeleton.Roots();
  if (roots.empty()) throw core::Error("BVH binding: the skeleton has no joint");
  return rest.joint_in_world[roots.front()].z() - lowest;
}

// For each subject joint, its BVH joint (-1 for fixed joints); throws when
// joints are missing or ambiguous.
std::vector<int> MatchJoints(const Subject& subject, const io::BvhFile& bvh, std::vector<std::string>* ignored) {
  const core::Skeleton& skeleton = subject.skeleton;
  std::vector<int> match(skeleton.JointCount(), -1);
  std::vector<std::string> missing;
  std::vector<std::string> ambiguous;
  for (int i = 0; i < skeleton.JointCount(); ++i) {
    const core::Joint& joint = skeleton.joint(i);
    if (joint.type == core::JointType::kFixed) continue;
    int found = -1;
    for (std::size_t b = 0; b < bvh.joints.size(); ++b) {
      if (!bvh.joints[b].end_site && bvh.joints[b].name == joint.name) found = static_cast<int>(b);
    }
    if (found < 0) {
      const std::string loose = LooseName(joint.name);
      int candidates = 0;
      for (std::size_t b = 0; b < bvh.joints.size(); ++b) {
        if (bvh.joints[b].end_site || LooseName(bvh.joints[b].name) != loose) continue;
        found = static_cast<int>(b);
        ++candidates;
      }
      if (candidates > 1) {
        ambiguous.push_back(joint.name);
        continue;
      }
    }
    if (found < 0) {
      missing.push_back(joint.name);
      continue;
    }
    match[i] = found;
  }
  if (!missing.empty() || !ambiguous.empty()) {
    std::string message = "BVH motion does not fit subject '" + subject.name + "':";
    if (!missing.empty()) message += " no BVH joint for " + JoinNames(missing) + ";";
    if (!ambiguous.empty()) message += " several BVH joints could be " + JoinNames(ambiguous) + ";";
    message += " joints match by name (exact, or ignoring case, '_', blanks and a 'prefix:')";
    throw core::Error(message);
  }
  if (ignored != nullptr) {
    ignored->clear();
    const std::set<int> used(match.begin(), match.end());
    for (std::size_t b = 0; b < bvh.joints.size(); ++b) {
      if (!bvh.joints[b].end_site && used.count(static_cast<int>(b)) == 0) ignored->push_back(bvh.joints[b].name);
    }
  }
  return match;
}

// The BVH joint a subject joint's only child stands for: its match, or for
// a fixed child (an End Site) the BVH joint's only End Site; -1 otherwise.
int ChildInBvh(const Subject& subject, const io::BvhFile& bvh, const std::vector<int>& match, int child) {
  if (match[child] >= 0) return match[child];
  const int parent = subject.skeleton.joint(child).parent;
  if (parent < 0 || match[parent] < 0) return -1;
  int end_site = -1;
  int count = 0;
  for (std::size_t b = 0; b < bvh.joints.size(); ++b) {
    if (bvh.joints[b].end_site && bvh.joints[b].parent == match[parent]) {
      end_site = static_cast<int>(b);
      ++count;
    }
  }
  return count == 1 ? end_site : -1;
}

}  // namespace

void BvhBindingOptions::Check() const {
  if (!guess_metres_per_unit) import.Check();
}

double GuessBvhMetresPerUnit(const io::BvhFile& bvh, io::BvhUpAxis up_axis) {
  const core::Skeleton skeleton = io::SkeletonFromBvh(bvh, io::BvhImportOptions::AsWritten());
  const core::WorldPose rest = core::ForwardKinematics(skeleton, core::Pose::Reference(skeleton));
  const int axis = up_axis == io::BvhUpAxis::kY ? 1 : 2;
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& position : rest.joint_in_world) {
    low = std::min(low, position[axis]);
    high = std::max(high, position[axis]);
  }
  const double extent = high - low;
  if (!(extent > 0.0) || !std::isfinite(extent)) {
    throw core::Error("BVH units: the skeleton has no height along its up axis to guess its units from");
  }
  constexpr double kPersonM = 1.7;
  constexpr double kUnits[] = {0.001, 0.01, 0.1, 0.0254, 0.0254 / 0.45, 1.0};
  double best = kUnits[0];
  for (const double unit : kUnits) {
    if (std::abs(std::log(extent * unit / kPersonM)) < std::abs(std::log(extent * best / kPersonM))) best = unit;
  }
  return best;
}

double BvhRootTranslationScale(const Subject& subject, const io::BvhFile& bvh, const io::BvhImportOptions& import) {
  const double bvh_height = RestRootHeight(io::SkeletonFromBvh(bvh, import));
  if (!(bvh_height > 1e-9)) {
    throw core::Error("BVH binding: the BVH's root is not above its lowest joint in the rest pose, so it gives no scale");
  }
  return RestRootHeight(subject.skeleton) / bvh_height;
}

core::Motion MotionForSubject(const Subject& subject, const io::BvhFile& bvh, const BvhBindingOptions& options,
                              std::vector<std::string>* ignored_bvh_joints) {
  options.Check();
  const std::vector<int> match = MatchJoints(subject, bvh, ignored_bvh_joints);
  io::BvhImportOptions import = options.import;
  if (options.guess_metres_per_unit) import.metres_per_unit = GuessBvhMetresPerUnit(bvh, import.up_axis);
  const io::BvhMotion source = io::MotionFromBvh(bvh, import);
  const double root_scale = options.scale_root_translation ? BvhRootTranslationScale(subject, bvh, import) : 1.0;

  // Rest-pose alignment A_i of each bound joint.
  const core::Skeleton& skeleton = subject.skeleton;
  const int count = skeleton.JointCount();
  const core::WorldPose subject_rest = core::ForwardKinematics(skeleton, core::Pose::Reference(skeleton));
  const core::WorldPose bvh_rest = core::ForwardKinematics(source.skeleton, core::Pose::Reference(source.skeleton));
  std::vector<Eigen::Quaterniond> alignment(count, Eigen::Quaterniond::Identity());
  for (int i = 0; i < count; ++i) {
    if (match[i] < 0 || skeleton.joint(i).parent < 0) continue;
    const std::vector<int> children = skeleton.Children(i);
    if (children.size() != 1) continue;
    const int child_in_bvh = ChildInBvh(subject, bvh, match, children.front());
    if (child_in_bvh < 0) continue;
    const Eigen::Vector3d subject_bone = subject_rest.joint_in_world[children.front()] - subject_rest.joint_in_world[i];
    const Eigen::Vector3d bvh_bone = bvh_rest.joint_in_world[child_in_bvh] - bvh_rest.joint_in_world[match[i]];
    if (subject_bone.norm() < 1e-9 || bvh_bone.norm() < 1e-9) continue;
    alignment[i] = core::ShortestArcRotation(subject_bone, bvh_bone);
  }

  core::Motion motion;
  motion.rate_hz = source.motion.rate_hz;
  motion.frames.reserve(source.motion.frames.size());
  core::WorldPose bvh_world;
  std::vector<Eigen::Quaterniond> world_rotation(count);
  for (const core::Pose& bvh_pose : source.motion.frames) {
    core::ForwardKinematics(source.skeleton, bvh_pose, bvh_world);
    core::Pose pose = core::Pose::Reference(skeleton);
    for (int i = 0; i < count; ++i) {
      const int parent = skeleton.joint(i).parent;
      if (match[i] >= 0) {
        world_rotation[i] = (bvh_world.world_from_joint[match[i]] * alignment[i]).normalized();
      } else {
        world_rotation[i] = parent >= 0 ? world_rotation[parent] : Eigen::Quaterniond::Identity();
      }
      if (parent < 0) {
        pose.local_rotations[i] = world_rotation[i];
        if (match[i] >= 0) pose.local_translations[i] = root_scale * bvh_world.joint_in_world[match[i]];
      } else {
        pose.local_rotations[i] = (world_rotation[parent].conjugate() * world_rotation[i]).normalized();
      }
    }
    motion.frames.push_back(std::move(pose));
  }
  return motion;
}

namespace {

core::Motion BindNamingFile(const Subject& subject, const io::BvhFile& bvh, const std::filesystem::path& source,
                            const BvhBindingOptions& options, std::vector<std::string>* ignored_bvh_joints) {
  try {
    return MotionForSubject(subject, bvh, options, ignored_bvh_joints);
  } catch (const core::FileError&) {
    throw;
  } catch (const core::Error& error) {
    throw core::FileError(source, error.what());
  }
}

}  // namespace

core::Motion MotionForSubject(const Subject& subject, const std::filesystem::path& bvh_path,
                              const BvhBindingOptions& options, std::vector<std::string>* ignored_bvh_joints) {
  return BindNamingFile(subject, io::ReadBvh(bvh_path), bvh_path, options, ignored_bvh_joints);
}

core::Motion MotionForSubject(const Subject& subject, const io::BvhFile& bvh, const std::filesystem::path& source,
                              double metres_per_unit, std::vector<std::string>* ignored_bvh_joints) {
  BvhBindingOptions options;
  options.import.up_axis = io::BvhUpAxis::kY;
  if (metres_per_unit == 0.0) {
    options.guess_metres_per_unit = true;
  } else {
    options.import.metres_per_unit = metres_per_unit;
  }
  return BindNamingFile(subject, bvh, source, options, ignored_bvh_joints);
}

}  // namespace opticap::synthetic

#include "opticap/core/body_template.h"

#include <cmath>
#include <string>

#include "opticap/core/cmu41_template.h"
#include "opticap/core/error.h"

namespace opticap::core {
namespace {

// How far a joint axis may be from unit length: far above the rounding of
// a normalised vector, far below any real mistake.
constexpr double kUnitTolerance = 1e-9;
// A universal joint's axes must be at least this far from parallel (the
// sine of the angle between them).
constexpr double kMinAxisSine = 1e-6;

bool IsUnit(const Eigen::Vector3d& axis) {
  return axis.allFinite() && std::abs(axis.norm() - 1.0) <= kUnitTolerance;
}

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

void CheckJoint(const std::string& where, const Joint& joint) {
  if (!IsUnit(joint.axis_a)) throw Error(where + "axis_a is not a unit vector");
  if (!IsUnit(joint.axis_b)) throw Error(where + "axis_b is not a unit vector");
  if (joint.type == JointType::kUniversal && !(joint.axis_a.cross(joint.axis_b).norm() >= kMinAxisSine)) {
    throw Error(where + "axis_a and axis_b are parallel (a universal joint needs two directions)");
  }
  const JointLimits& limits = joint.limits;
  if (!limits.enabled) return;
  if (!limits.min_rad.allFinite() || !limits.max_rad.allFinite()) throw Error(where + "limits are not finite");
  for (int i = 0; i < 3; ++i) {
    if (limits.min_rad[i] > limits.max_rad[i]) {
      throw Error(where + "limit " + std::to_string(i) + " has min > max");
    }
  }
}

// The built-in templates by name, in the order BuiltInBodyTemplateNames
// lists them.
struct BuiltIn {
  std::string_view name;
  BodyTemplate (*make)(const BodyTemplateOptions&);
};
constexpr BuiltIn kBuiltIns[] = {
    {"cmu41", MakeCmu41Template},
    {"hdm05", MakeHdm05Template},
    {"generic", MakeGenericTemplate},
};

}  // namespace

void BodyTemplate::Check() const {
  if (name.empty()) throw Error("body template: no name");
  const std::string prefix = "body template " + Quoted(name) + ": ";
  if (skeleton.JointCount() == 0) throw Error(prefix + "no joints");
  if (skeleton.Roots().size() != 1) throw Error(prefix + "the skeleton must have one root, the first joint");
  for (const Joint& joint : skeleton.joints()) CheckJoint(prefix + "joint " + Quoted(joint.name) + " ", joint);
  marker_set.Check(skeleton.JointCount());
  for (const MarkerAttachment& marker : marker_set.markers) {
    const std::string where = prefix + "marker " + Quoted(marker.name) + " ";
    if (!marker.offset_in_joint.allFinite()) throw Error(where + "offset is not finite");
    if (!(std::isfinite(marker.weight) && marker.weight >= 0.0)) {
      throw Error(where + "weight must be finite and not negative");
    }
  }
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    const BodyCapsule& capsule = capsules[i];
    const std::string where = prefix + "capsule " + std::to_string(i) + " ";
    if (capsule.joint < 0 || capsule.joint >= skeleton.JointCount()) throw Error(where + "is on no joint");
    if (!capsule.a_in_joint.allFinite() || !capsule.b_in_joint.allFinite()) {
      throw Error(where + "has an end that is not finite");
    }
    if (!(std::isfinite(capsule.radius_m) && capsule.radius_m > 0.0)) throw Error(where + "radius must be positive");
  }
  if (!(std::isfinite(height_m) && height_m > 0.0)) throw Error(prefix + "height_m must be positive");
  if (!(std::isfinite(marker_radius_m) && marker_radius_m >= 0.0)) {
    throw Error(prefix + "marker_radius_m must not be negative");
  }
}

void BodyTemplateOptions::Check() const {
  if (!(height_m >= 1.0 && height_m <= 2.3)) {
    throw Error("body template: height_m must be between 1.0 and 2.3 m, not " + std::to_string(height_m));
  }
  if (!(marker_radius_m >= 0.002 && marker_radius_m <= 0.02)) {
    throw Error("body template: marker_radius_m must be between 0.002 and 0.02 m, not " +
                std::to_string(marker_radius_m));
  }
}

const std::vector<std::string_view>& BuiltInBodyTemplateNames() {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> all;
    for (const BuiltIn& built_in : kBuiltIns) all.push_back(built_in.name);
    return all;
  }();
  return names;
}

BodyTemplate BuiltInBodyTemplate(std::string_view name, const BodyTemplateOptions& options) {
  for (const BuiltIn& built_in : kBuiltIns) {
    if (built_in.name == name) return built_in.make(options);
  }
  std::string known;
  for (const std::string_view built_in : BuiltInBodyTemplateNames()) {
    if (!known.empty()) known += ", ";
    known += built_in;
  }
  throw Error("no built-in body template '" + std::string(name) + "' (built in: " + known + ")");
}

}  // namespace opticap::core

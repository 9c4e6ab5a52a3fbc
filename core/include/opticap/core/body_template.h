#pragma once
// A body template: the skeleton of a performer, the marker set worn on it
// and the body's shape as capsules fixed to its bones. Labelling uses its
// marker set (which marker sits on which segment, and where), the skeleton
// solver its skeleton and marker offsets, the synthetic renderer its
// capsules (the body that hides markers from cameras).
//
// Templates ship built in (cmu41_template.h: "cmu41", "hdm05", "generic")
// and load from files (io/body_template_file.h). Frames and units are those
// of the skeleton (core/skeleton.h, docs/conventions.md): metres, offsets in
// the parent's frame in the T-pose.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/marker_set.h"
#include "opticap/core/skeleton.h"

namespace opticap::core {

// A capsule fixed in a joint's frame: the points within radius_m of the
// segment a–b. One or more per bone make the body.
struct BodyCapsule {
  int joint = -1;  // index into the skeleton
  Eigen::Vector3d a_in_joint = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d b_in_joint = Eigen::Vector3d::Zero();  // metres
  double radius_m = 0.0;
};

struct BodyTemplate {
  std::string name;
  Skeleton skeleton;                  // joints parents first, offsets in metres (T-pose)
  MarkerSet marker_set;               // marker → joint + offset_in_joint
  std::vector<BodyCapsule> capsules;  // the body's shape; may be empty
  double height_m = 0.0;              // standing height (top of the head)
  double marker_radius_m = 0.0;       // radius of every marker's sphere

  // Throws Error naming the template and the joint, marker or capsule at
  // fault when: the name is empty; the skeleton is empty or has more than
  // one root; a hinge or universal axis (or any joint's axis_a/axis_b) is
  // not a unit vector, or a universal joint's two axes are parallel;
  // enabled limits are not finite or have min > max; the marker set fails
  // MarkerSet::Check, an offset is not finite or a weight is negative or
  // not finite; a capsule is on no joint, has a non-finite end or a radius
  // that is not positive; height_m is not positive or marker_radius_m
  // negative (either not finite).
  void Check() const;
};

// The size of a built-in template's subject.
struct BodyTemplateOptions {
  double height_m = 1.75;          // 1.0 to 2.3 m
  double marker_radius_m = 0.007;  // 14 mm markers; 0.002 to 0.02 m

  void Check() const;  // throws Error
};

// The names BuiltInBodyTemplate knows, in a fixed order: "cmu41", "hdm05",
// "generic".
const std::vector<std::string_view>& BuiltInBodyTemplateNames();

// The built-in template of that name, for a subject of options' size.
// Throws Error listing the built-in names when `name` is none of them, and
// when options fail Check.
BodyTemplate BuiltInBodyTemplate(std::string_view name, const BodyTemplateOptions& options = {});

}  // namespace opticap::core

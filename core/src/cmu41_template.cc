#include "opticap/core/cmu41_template.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/error.h"
#include "opticap/core/euler.h"

namespace opticap::core {
namespace {

// The body is laid out for this height and scaled to the one asked for.
constexpr double kTemplateHeightM = 1.75;
// A wrist bar holds its two markers this far beyond the skin (CMU's wrist
// markers are 14 to 15 cm apart).
constexpr double kWristBarStandoffM = 0.027;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Range {
  double min_deg = 0.0;
  double max_deg = 0.0;
};

// A joint of the template, at its T-pose position in the world (metres, for
// the template height). Ball joints take their limits per axis (x, y, z);
// hinges take `x` as the range about axis_a; universal joints `x` about
// axis_a and `y` about axis_b.
struct JointTemplate {
  std::string name;
  std::string parent;  // empty for the root
  Eigen::Vector3d position;
  JointType type = JointType::kBall;
  EulerOrder order = EulerOrder::kXYZ;
  Range x, y, z;
  Eigen::Vector3d axis_a = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_b = Eigen::Vector3d::UnitY();
};

// A capsule of the template, fixed to a joint; endpoints in the world.
struct CapsuleTemplate {
  std::string joint;
  Eigen::Vector3d a, b;
  double radius_m;
};

// Where a marker of the template sits: the landmark's approximate position,
// pushed onto the surface of its joint's capsule (plus the marker radius and
// standoff), or, for a marker measured on a real suit, the marker's centre as
// given.
struct Landmark {
  std::string joint;
  Eigen::Vector3d near;
  double standoff_m = 0.0;
  bool on_capsule = true;
};

struct MarkerTemplate {
  std::string label;
  Landmark landmark;
};

std::string Mirrored(const std::string& name) {
  return name.rfind("Left", 0) == 0 ? "Right" + name.substr(4) : name;
}

Eigen::Vector3d MirroredPoint(const Eigen::Vector3d& p) { return {-p.x(), p.y(), p.z()}; }

// Mirroring x → −x turns a rotation about axis n by θ into one about
// (n.x, −n.y, −n.z) by θ: hinge and universal axes change so, ball-joint y
// and z angles change sign.
Eigen::Vector3d MirroredAxis(const Eigen::Vector3d& axis) { return {axis.x(), -axis.y(), -axis.z()}; }
Range Negated(const Range& range) { return {-range.max_deg, -range.min_deg}; }

JointTemplate MirroredJoint(const JointTemplate& left) {
  JointTemplate right = left;
  right.name = Mirrored(left.name);
  right.parent = Mirrored(left.parent);
  right.position = MirroredPoint(left.position);
  if (left.type == JointType::kBall) {
    right.y = Negated(left.y);
    right.z = Negated(left.z);
  }
  right.axis_a = MirroredAxis(left.axis_a);
  right.axis_b = MirroredAxis(left.axis_b);
  return right;
}

// A joint of `type` at `position`, with no axes or limits of its own yet.
JointTemplate Placed(std::string name, std::string parent, const Eigen::Vector3d& position, JointType type) {
  JointTemplate joint;
  joint.name = std::move(name);
  joint.parent = std::move(parent);
  joint.position = position;
  joint.type = type;
  return joint;
}

JointTemplate Ball(std::string name, std::string parent, const Eigen::Vector3d& position, EulerOrder order,
                   Range x, Range y, Range z) {
  JointTemplate joint = Placed(std::move(name), std::move(parent), position, JointType::kBall);
  joint.order = order;
  joint.x = x;
  joint.y = y;
  joint.z = z;
  return joint;
}

JointTemplate Hinge(std::string name, std::string parent, const Eigen::Vector3d& position,
                    const Eigen::Vector3d& axis, Range range) {
  JointTemplate joint = Placed(std::move(name), std::move(parent), position, JointType::kHinge);
  joint.axis_a = axis;
  joint.x = range;
  return joint;
}

// A hinge about axis_a with a second axis, axis_b, after it.
JointTemplate Universal(std::string name, std::string parent, const Eigen::Vector3d& position,
                        const Eigen::Vector3d& axis_a, Range range_a, const Eigen::Vector3d& axis_b, Range range_b) {
  JointTemplate joint = Hinge(std::move(name), std::move(parent), position, axis_a, range_a);
  joint.type = JointType::kUniversal;
  joint.axis_b = axis_b;
  joint.y = range_b;
  return joint;
}

JointTemplate EndSite(const std::string& parent, const Eigen::Vector3d& position) {
  return Placed(parent + "/EndSite", parent, position, JointType::kFixed);
}

// Left leg, trunk and head, left arm; the right limbs are mirrored copies.
std::vector<JointTemplate> LeftLegTemplate() {
  return {
      Ball("LeftUpLeg", "Hips", {0.09, 0.0, 0.905}, EulerOrder::kXYZ, {-120, 30}, {-45, 25}, {-40, 40}),
      Hinge("LeftLeg", "LeftUpLeg", {0.09, 0.0, 0.49}, Eigen::Vector3d::UnitX(), {0, 150}),
      Universal("LeftFoot", "LeftLeg", {0.09, 0.0, 0.07}, Eigen::Vector3d::UnitX(), {-30, 50},
                Eigen::Vector3d::UnitY(), {-20, 30}),
      Hinge("LeftToeBase", "LeftFoot", {0.09, -0.15, 0.02}, Eigen::Vector3d::UnitX(), {-60, 30}),
      EndSite("LeftToeBase", {0.09, -0.215, 0.02}),
  };
}

std::vector<JointTemplate> TrunkTemplate() {
  const EulerOrder zxy = EulerOrder::kZXY;
  return {
      Ball("LowerBack", "Hips", {0.0, 0.0, 1.00}, zxy, {-25, 45}, {-25, 25}, {-30, 30}),
      Ball("Spine", "LowerBack", {0.0, 0.0, 1.13}, zxy, {-20, 40}, {-20, 20}, {-25, 25}),
      Ball("Spine1", "Spine", {0.0, 0.0, 1.27}, zxy, {-15, 30}, {-20, 20}, {-25, 25}),
      Ball("Neck", "Spine1", {0.0, 0.0, 1.44}, zxy, {-35, 40}, {-30, 30}, {-40, 40}),
      Ball("Neck1", "Neck", {0.0, 0.0, 1.50}, zxy, {-30, 35}, {-25, 25}, {-35, 35}),
      Ball("Head", "Neck1", {0.0, 0.0, 1.56}, zxy, {-30, 35}, {-25, 25}, {-35, 35}),
      EndSite("Head", {0.0, 0.0, 1.75}),
  };
}

std::vector<JointTemplate> LeftArmTemplate() {
  const EulerOrder yzx = EulerOrder::kYZX;
  return {
      // The shoulder girdle: the clavicle and the scapula, which carries the
      // acromion marker and tilts on the thorax as the arm rises. Its turn
      // about its own long axis (x) reaches ±35°, beyond the clavicle's
      // alone; much wider, and it stands in for the upper arm's turn.
      Ball("LeftShoulder", "Spine1", {0.02, 0.0, 1.40}, yzx, {-35, 35}, {-30, 10}, {-25, 15}),
      Ball("LeftArm", "LeftShoulder", {0.18, 0.0, 1.42}, yzx, {-80, 80}, {-95, 95}, {-85, 45}),
      // The forearm turns about its own long axis (pronation, the radius
      // crossing the ulna) independently of the elbow's plane: the wrist bar
      // follows it, and without it an upper-arm twist has to stand in.
      Universal("LeftForeArm", "LeftArm", {0.47, 0.0, 1.42}, -Eigen::Vector3d::UnitZ(), {0, 150},
                Eigen::Vector3d::UnitX(), {-90, 90}),
      Universal("LeftHand", "LeftForeArm", {0.73, 0.0, 1.42}, Eigen::Vector3d::UnitY(), {-70, 80},
                Eigen::Vector3d::UnitZ(), {-20, 35}),
      EndSite("LeftHand", {0.91, 0.0, 1.42}),
  };
}

std::vector<JointTemplate> JointsTemplate() {
  JointTemplate hips;
  hips.name = "Hips";
  hips.position = {0.0, 0.0, 0.97};
  hips.type = JointType::kFreeRoot;
  std::vector<JointTemplate> joints = {hips};
  const auto append = [&joints](const std::vector<JointTemplate>& part, bool mirror) {
    for (const JointTemplate& joint : part) joints.push_back(mirror ? MirroredJoint(joint) : joint);
  };
  append(LeftLegTemplate(), false);
  append(LeftLegTemplate(), true);
  append(TrunkTemplate(), false);
  append(LeftArmTemplate(), false);
  append(LeftArmTemplate(), true);
  return joints;
}

std::vector<CapsuleTemplate> CapsulesTemplate() {
  std::vector<CapsuleTemplate> capsules = {
      {"Hips", {-0.08, 0.0, 0.96}, {0.08, 0.0, 0.96}, 0.102},        // pelvis, wider than deep
      {"LowerBack", {0.0, 0.0, 1.06}, {0.0, 0.0, 1.12}, 0.10},       // abdomen
      {"Spine", {0.0, 0.0, 1.15}, {0.0, 0.0, 1.25}, 0.118},          // lower ribs
      {"Spine1", {-0.05, 0.0, 1.33}, {0.05, 0.0, 1.33}, 0.12},       // chest
      {"Neck", {0.0, 0.0, 1.44}, {0.0, 0.0, 1.53}, 0.05},
      {"Head", {0.0, -0.01, 1.62}, {0.0, -0.01, 1.66}, 0.09},
  };
  const std::vector<CapsuleTemplate> left = {
      {"LeftShoulder", {0.04, 0.0, 1.43}, {0.17, 0.0, 1.43}, 0.04},
      {"LeftArm", {0.20, 0.0, 1.42}, {0.45, 0.0, 1.42}, 0.045},
      {"LeftForeArm", {0.49, 0.0, 1.42}, {0.71, 0.0, 1.42}, 0.038},
      {"LeftHand", {0.75, 0.0, 1.42}, {0.87, 0.0, 1.42}, 0.03},
      {"LeftUpLeg", {0.09, 0.0, 0.87}, {0.09, 0.0, 0.53}, 0.07},
      {"LeftLeg", {0.09, 0.0, 0.46}, {0.09, 0.0, 0.115}, 0.05},
      {"LeftFoot", {0.09, 0.035, 0.03}, {0.09, -0.135, 0.03}, 0.03},   // heel to metatarsal heads
      {"LeftToeBase", {0.09, -0.16, 0.022}, {0.09, -0.195, 0.022}, 0.022},
  };
  for (const CapsuleTemplate& capsule : left) capsules.push_back(capsule);
  for (const CapsuleTemplate& capsule : left) {
    capsules.push_back({Mirrored(capsule.joint), MirroredPoint(capsule.a), MirroredPoint(capsule.b), capsule.radius_m});
  }
  return capsules;
}

// Landmarks by key. In a table of left-side landmarks a key names a left
// and a right marker ("FWT": LFWT and RFWT); in a table of markers on the
// midline (or on one side only) it is the marker's label.
using LandmarksByKey = std::map<std::string, Landmark>;
// Right-side markers that do not mirror their left one, by key: the
// landmark's position on the right (world, template height).
using NearByKey = std::map<std::string, Eigen::Vector3d>;

// The markers of `labels`, in that order: a label of `centre_by_label` as
// given there, any other "L<key>" as left_by_key[key] and "R<key>" as the
// same mirrored to the right (x → −x, on the Right… joint), or placed near
// right_exceptions[key] when that holds the key.
std::vector<MarkerTemplate> MarkersInOrder(std::span<const std::string_view> labels, const LandmarksByKey& left_by_key,
                                           const LandmarksByKey& centre_by_label,
                                           const NearByKey& right_exceptions = {}) {
  std::vector<MarkerTemplate> markers;
  markers.reserve(labels.size());
  for (const std::string_view label : labels) {
    const std::string text(label);
    const auto centre = centre_by_label.find(text);
    if (centre != centre_by_label.end()) {
      markers.push_back({text, centre->second});
      continue;
    }
    const std::string key = text.substr(1);
    Landmark landmark = left_by_key.at(key);
    if (text[0] == 'R') {
      landmark.joint = Mirrored(landmark.joint);
      const auto exception = right_exceptions.find(key);
      landmark.near = exception != right_exceptions.end() ? exception->second : MirroredPoint(landmark.near);
    }
    markers.push_back({text, std::move(landmark)});
  }
  return markers;
}

// The CMU suit's left-side landmarks. The right side mirrors them except
// where a real suit is asymmetric (CmuRightExceptions).
LandmarksByKey CmuLeftLandmarks() {
  return {
      {"FWT", {"Hips", {0.11, -0.10, 0.99}}},          // anterior superior iliac spine
      {"BWT", {"Hips", {0.057, 0.10, 1.01}}},          // posterior superior iliac spine
      {"THI", {"LeftUpLeg", {0.17, -0.05, 0.72}}},     // lateral thigh, low on the left
      {"KNE", {"LeftUpLeg", {0.16, 0.0, 0.50}}},       // lateral femoral epicondyle
      {"SHN", {"LeftLeg", {0.14, -0.04, 0.33}}},       // lateral shank, low on the left
      {"ANK", {"LeftLeg", {0.135, 0.0, 0.075}}},       // lateral malleolus
      {"HEE", {"LeftFoot", {0.09, 0.10, 0.03}}},       // calcaneus, back of the heel
      {"MT5", {"LeftFoot", {0.14, -0.145, 0.02}}},     // fifth metatarsal head
      {"TOE", {"LeftToeBase", {0.08, -0.165, 0.06}}},  // over the second metatarsal head
      {"FHD", {"Head", {0.073, -0.08, 1.64}}},         // front of the head, temple
      {"BHD", {"Head", {0.056, 0.075, 1.57}}},         // back of the head
      {"SHO", {"LeftShoulder", {0.178, 0.0, 1.48}}},   // acromion
      {"UPA", {"LeftArm", {0.345, 0.01, 1.48}}},       // lateral upper arm, near the elbow on the left
      {"ELB", {"LeftArm", {0.46, 0.0, 1.47}}},         // lateral humeral epicondyle
      {"FRM", {"LeftForeArm", {0.58, 0.02, 1.47}}},    // dorsal forearm, near the wrist on the left
      {"WRA", {"LeftForeArm", {0.72, -0.10, 1.42}, kWristBarStandoffM}},  // wrist bar, thumb side
      {"WRB", {"LeftForeArm", {0.72, 0.10, 1.42}, kWristBarStandoffM}},   // wrist bar, little-finger side
      {"FIN", {"LeftHand", {0.80, -0.025, 1.45}}},     // second metacarpal head, dorsum
  };
}

// Where the CMU suit's right-side thigh, shank, upper-arm and forearm
// markers sit (at other heights than the left ones).
NearByKey CmuRightExceptions() {
  return {
      {"THI", {-0.17, -0.05, 0.84}},
      {"SHN", {-0.14, -0.04, 0.40}},
      {"UPA", {-0.25, 0.01, 1.48}},
      {"FRM", {-0.54, 0.02, 1.47}},
  };
}

// The CMU suit's markers on the midline, and RBAC on the right scapula only.
LandmarksByKey CmuCentreLandmarks() {
  return {
      {"CLAV", {"Spine1", {0.0, -0.08, 1.43}}},   // jugular notch
      {"STRN", {"Spine", {0.0, -0.12, 1.265}}},   // xiphoid process
      {"C7", {"Spine1", {0.0, 0.07, 1.46}}},      // 7th cervical spinous process
      {"T10", {"Spine", {0.0, 0.12, 1.22}}},      // 10th thoracic spinous process
      {"RBAC", {"Spine1", {-0.12, 0.10, 1.33}}},  // right scapula
  };
}

std::vector<MarkerTemplate> Cmu41MarkersTemplate() {
  return MarkersInOrder(kCmu41MarkerLabels, CmuLeftLandmarks(), CmuCentreLandmarks(), CmuRightExceptions());
}

// A marker centre measured on a real suit (world, template height).
Landmark Measured(const std::string& joint, const Eigen::Vector3d& centre) {
  return {joint, centre, 0.0, /*on_capsule=*/false};
}

// The HDM05 suit: the CMU labels, placed as the HDM05 takes place them —
// marker centres measured on an HDM05 subject standing in the T-pose
// (HDM_bd_05-01_01_120.c3d, five frames over its first 1.5 s), in the
// pelvis's frame, the arms turned about the acromion marker onto the
// template's arm line, scaled to the template height and averaged with the
// mirrored other side. Against the CMU placement: the thigh, shank,
// upper-arm and forearm markers at one height on both sides, the knee
// markers lower and the ankle and heel markers higher, the fifth metatarsal
// markers 6 cm further out, the back waist markers 3 cm below the front
// ones, CLAV 6 cm lower and T10 8 cm higher, the acromion markers 4 cm
// nearer the neck and the elbow and wrist markers 5 to 8 cm nearer the
// shoulder. The head markers are the CMU ones (the subject's head turns
// too much between those frames to measure them).
std::vector<MarkerTemplate> Hdm05MarkersTemplate() {
  const LandmarksByKey cmu_left = CmuLeftLandmarks();
  const LandmarksByKey left = {
      {"FWT", Measured("Hips", {0.112, -0.088, 0.970})},
      {"BWT", Measured("Hips", {0.082, 0.088, 0.937})},
      {"THI", Measured("LeftUpLeg", {0.166, -0.038, 0.766})},
      {"KNE", Measured("LeftUpLeg", {0.142, 0.005, 0.468})},
      {"SHN", Measured("LeftLeg", {0.150, 0.032, 0.308})},
      {"ANK", Measured("LeftLeg", {0.116, 0.059, 0.101})},
      {"HEE", Measured("LeftFoot", {0.056, 0.118, 0.065})},
      {"MT5", Measured("LeftFoot", {0.186, -0.066, 0.028})},
      {"TOE", Measured("LeftToeBase", {0.117, -0.133, 0.033})},
      {"FHD", cmu_left.at("FHD")},
      {"BHD", cmu_left.at("BHD")},
      {"SHO", Measured("LeftShoulder", {0.136, 0.022, 1.450})},
      {"UPA", Measured("LeftArm", {0.275, 0.041, 1.412})},
      {"ELB", Measured("LeftArm", {0.409, 0.060, 1.405})},
      {"FRM", Measured("LeftForeArm", {0.511, 0.056, 1.402})},
      {"WRA", Measured("LeftForeArm", {0.625, -0.034, 1.422})},
      {"WRB", Measured("LeftForeArm", {0.641, 0.078, 1.365})},
      {"FIN", Measured("LeftHand", {0.757, 0.017, 1.424})},
  };
  const LandmarksByKey centre = {
      {"CLAV", Measured("Spine1", {0.0, -0.079, 1.368})},
      {"STRN", Measured("Spine", {0.0, -0.110, 1.247})},
      {"C7", Measured("Spine1", {0.0, 0.057, 1.444})},
      {"T10", Measured("Spine", {0.0, 0.124, 1.297})},
      {"RBAC", Measured("Spine1", {-0.091, 0.108, 1.375})},
  };
  return MarkersInOrder(kHdm05MarkerLabels, left, centre);
}

// Plug-in Gait's full-body set. Where its landmark is one of the CMU suit's
// the marker takes the CMU landmark (under Plug-in Gait's key); the others
// are placed as Plug-in Gait's guide has them.
std::vector<MarkerTemplate> GenericMarkersTemplate() {
  // Plug-in Gait's key → the CMU key of the same landmark.
  const std::map<std::string, std::string> cmu_left_key = {
      {"ASI", "FWT"}, {"PSI", "BWT"}, {"KNE", "KNE"}, {"ANK", "ANK"}, {"FHD", "FHD"},
      {"SHO", "SHO"}, {"ELB", "ELB"}, {"WRA", "WRA"}, {"WRB", "WRB"}, {"FIN", "FIN"},
  };
  const std::map<std::string, std::string> cmu_centre_label = {
      {"C7", "C7"}, {"T10", "T10"}, {"CLAV", "CLAV"}, {"STRN", "STRN"}, {"RBAK", "RBAC"},
  };
  LandmarksByKey left = {
      {"THI", {"LeftUpLeg", {0.17, 0.0, 0.60}}},     // lateral thigh on the line hip–knee, lower third
      {"TIB", {"LeftLeg", {0.14, 0.0, 0.20}}},       // lateral shank on the line knee–ankle, lower third
      {"HEE", {"LeftFoot", {0.09, 0.10, 0.095}}},    // calcaneus, back of the heel, near TOE's height
      {"TOE", {"LeftFoot", {0.075, -0.14, 0.07}}},   // second metatarsal head, behind the toe joint
      {"BHD", {"Head", {0.056, 0.075, 1.64}}},       // back of the head, level with FHD
      {"UPA", {"LeftArm", {0.25, 0.01, 1.48}}},      // lateral upper arm, upper third on the left
      {"FRM", {"LeftForeArm", {0.66, 0.02, 1.47}}},  // dorsal forearm, lower third on the left
  };
  const LandmarksByKey cmu_left = CmuLeftLandmarks();
  for (const auto& [key, cmu_key] : cmu_left_key) left.emplace(key, cmu_left.at(cmu_key));
  const LandmarksByKey cmu_centre = CmuCentreLandmarks();
  LandmarksByKey centre;
  for (const auto& [label, cmu_label] : cmu_centre_label) centre.emplace(label, cmu_centre.at(cmu_label));
  // Plug-in Gait sets the left and right thigh, shank, upper-arm and
  // forearm markers apart so a labeller tells the sides apart: here the
  // right thigh and shank markers sit higher than the left ones, the right
  // upper-arm marker in the lower third (the left in the upper) and the
  // right forearm marker in the upper third (the left in the lower).
  const NearByKey right_exceptions = {
      {"THI", {-0.17, 0.0, 0.72}},
      {"TIB", {-0.14, 0.0, 0.30}},
      {"UPA", {-0.38, 0.01, 1.48}},
      {"FRM", {-0.53, 0.02, 1.47}},
  };
  return MarkersInOrder(kGenericMarkerLabels, left, centre, right_exceptions);
}

JointLimits LimitsOf(const JointTemplate& joint) {
  JointLimits limits;
  if (joint.type == JointType::kFreeRoot || joint.type == JointType::kFixed) return limits;
  limits.enabled = true;
  limits.order = joint.order;
  limits.min_rad.setZero();
  limits.max_rad.setZero();
  const Range ranges[3] = {joint.x, joint.y, joint.z};
  if (joint.type == JointType::kBall) {
    for (int i = 0; i < 3; ++i) {
      const Range& range = ranges[EulerAxis(joint.order, i)];
      limits.min_rad[i] = range.min_deg * kDeg;
      limits.max_rad[i] = range.max_deg * kDeg;
    }
  } else {
    const int count = joint.type == JointType::kHinge ? 1 : 2;
    for (int i = 0; i < count; ++i) {
      limits.min_rad[i] = ranges[i].min_deg * kDeg;
      limits.max_rad[i] = ranges[i].max_deg * kDeg;
    }
  }
  return limits;
}

Eigen::Vector3d ClosestPointOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 <= 0.0) return a;
  return a + std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) * ab;
}

// The CMU-like skeleton and capsules with `markers` on them.
BodyTemplate BuildTemplate(const std::string& name, const std::vector<MarkerTemplate>& markers,
                           const BodyTemplateOptions& options) {
  options.Check();
  const double scale = options.height_m / kTemplateHeightM;
  const std::vector<JointTemplate> templates = JointsTemplate();
  std::map<std::string, int> index;
  std::vector<Joint> joints;
  joints.reserve(templates.size());
  for (const JointTemplate& spec : templates) {
    Joint joint;
    joint.name = spec.name;
    if (spec.parent.empty()) {
      joint.offset_in_parent = scale * spec.position;
    } else {
      joint.parent = index.at(spec.parent);
      joint.offset_in_parent = scale * (spec.position - templates[joint.parent].position);
    }
    joint.type = spec.type;
    joint.axis_a = spec.axis_a;
    joint.axis_b = spec.axis_b;
    joint.limits = LimitsOf(spec);
    index[spec.name] = static_cast<int>(joints.size());
    joints.push_back(std::move(joint));
  }

  BodyTemplate body;
  body.name = name;
  body.height_m = options.height_m;
  body.marker_radius_m = options.marker_radius_m;
  body.skeleton = Skeleton(std::move(joints));

  // T-pose world positions of the joints: every frame is parallel to the
  // world there, so a point's offset in a joint is its world position minus
  // the joint's.
  const auto joint_position = [&](const std::string& joint) { return scale * templates[index.at(joint)].position; };

  std::map<std::string, int> capsule_of_joint;
  for (const CapsuleTemplate& spec : CapsulesTemplate()) {
    const Eigen::Vector3d origin = joint_position(spec.joint);
    capsule_of_joint[spec.joint] = static_cast<int>(body.capsules.size());
    body.capsules.push_back(
        {index.at(spec.joint), scale * spec.a - origin, scale * spec.b - origin, scale * spec.radius_m});
  }

  body.marker_set.name = name;
  for (const auto& [label, landmark] : markers) {
    const Eigen::Vector3d near_in_joint = scale * landmark.near - joint_position(landmark.joint);
    MarkerAttachment marker;
    marker.name = label;
    marker.joint = index.at(landmark.joint);
    marker.offset_in_joint = near_in_joint;
    if (landmark.on_capsule) {
      const BodyCapsule& capsule = body.capsules[capsule_of_joint.at(landmark.joint)];
      const Eigen::Vector3d on_axis = ClosestPointOnSegment(capsule.a_in_joint, capsule.b_in_joint, near_in_joint);
      const Eigen::Vector3d normal = (near_in_joint - on_axis).normalized();
      marker.offset_in_joint = on_axis + (capsule.radius_m + options.marker_radius_m + landmark.standoff_m) * normal;
    }
    body.marker_set.markers.push_back(std::move(marker));
  }
  body.Check();
  return body;
}

}  // namespace

BodyTemplate MakeCmu41Template(const BodyTemplateOptions& options) {
  return BuildTemplate("cmu41", Cmu41MarkersTemplate(), options);
}

BodyTemplate MakeHdm05Template(const BodyTemplateOptions& options) {
  return BuildTemplate("hdm05", Hdm05MarkersTemplate(), options);
}

BodyTemplate MakeGenericTemplate(const BodyTemplateOptions& options) {
  return BuildTemplate("generic", GenericMarkersTemplate(), options);
}

}  // namespace opticap::core

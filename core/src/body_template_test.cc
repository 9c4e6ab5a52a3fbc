#include "opticap/core/body_template.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/cmu41_template.h"
#include "opticap/core/error.h"

namespace opticap::core {
namespace {

std::string ErrorOf(const BodyTemplate& body) {
  try {
    body.Check();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

// A joint's position in the world in the T-pose, where every joint frame is
// parallel to the world.
Eigen::Vector3d JointInWorld(const BodyTemplate& body, const std::string& name) {
  int joint = body.skeleton.FindJoint(name);
  EXPECT_GE(joint, 0) << name;
  Eigen::Vector3d in_world = Eigen::Vector3d::Zero();
  for (; joint >= 0; joint = body.skeleton.joint(joint).parent) in_world += body.skeleton.joint(joint).offset_in_parent;
  return in_world;
}

const MarkerAttachment& MarkerOf(const BodyTemplate& body, const std::string& name) {
  const int index = body.marker_set.Find(name);
  EXPECT_GE(index, 0) << name;
  return body.marker_set.markers.at(static_cast<std::size_t>(index));
}

Eigen::Vector3d MarkerInWorld(const BodyTemplate& body, const std::string& name) {
  const MarkerAttachment& marker = MarkerOf(body, name);
  return JointInWorld(body, body.skeleton.joint(marker.joint).name) + marker.offset_in_joint;
}

// How far a marker's centre is from the skin: from the surface of the
// capsule on its joint.
double HeightAboveSkin(const BodyTemplate& body, const MarkerAttachment& marker) {
  for (const BodyCapsule& capsule : body.capsules) {
    if (capsule.joint != marker.joint) continue;
    const Eigen::Vector3d ab = capsule.b_in_joint - capsule.a_in_joint;
    const double t = std::clamp((marker.offset_in_joint - capsule.a_in_joint).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (marker.offset_in_joint - (capsule.a_in_joint + t * ab)).norm() - capsule.radius_m;
  }
  ADD_FAILURE() << marker.name << " is on a joint without a capsule";
  return 0.0;
}

// The template is called `name` and holds the markers `labels`, in that
// order, each once.
void ExpectNameAndLabels(const BodyTemplate& body, const std::string& name, std::span<const std::string_view> labels) {
  EXPECT_EQ(body.name, name);
  EXPECT_EQ(body.marker_set.name, name);
  ASSERT_EQ(body.marker_set.markers.size(), labels.size());
  std::set<std::string> names;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string& marker = body.marker_set.markers[i].name;
    EXPECT_EQ(marker, labels[i]);
    EXPECT_TRUE(names.insert(marker).second) << marker;
  }
}

// The template has cmu41's skeleton and capsules.
void ExpectTheCmuBody(const BodyTemplate& body, const BodyTemplate& cmu) {
  ASSERT_EQ(body.skeleton.JointCount(), cmu.skeleton.JointCount());
  for (int j = 0; j < cmu.skeleton.JointCount(); ++j) {
    EXPECT_EQ(body.skeleton.joint(j).name, cmu.skeleton.joint(j).name);
    EXPECT_EQ(body.skeleton.joint(j).offset_in_parent, cmu.skeleton.joint(j).offset_in_parent);
  }
  ASSERT_EQ(body.capsules.size(), cmu.capsules.size());
  for (std::size_t i = 0; i < cmu.capsules.size(); ++i) {
    EXPECT_EQ(body.capsules[i].joint, cmu.capsules[i].joint);
    EXPECT_EQ(body.capsules[i].a_in_joint, cmu.capsules[i].a_in_joint);
    EXPECT_EQ(body.capsules[i].b_in_joint, cmu.capsules[i].b_in_joint);
    EXPECT_EQ(body.capsules[i].radius_m, cmu.capsules[i].radius_m);
  }
}

TEST(BuiltInBodyTemplate, Cmu41Has41UniqueMarkersEachOnAJoint) {
  const BodyTemplate body = BuiltInBodyTemplate("cmu41");
  ExpectNameAndLabels(body, "cmu41", kCmu41MarkerLabels);
  ASSERT_EQ(body.marker_set.markers.size(), 41u);
  for (const MarkerAttachment& marker : body.marker_set.markers) {
    EXPECT_GE(marker.joint, 0) << marker.name;
    EXPECT_LT(marker.joint, body.skeleton.JointCount()) << marker.name;
    EXPECT_TRUE(marker.offset_in_joint.allFinite()) << marker.name;
    // On the skin of a segment, not at the joint centre nor metres away.
    EXPECT_GT(marker.offset_in_joint.norm(), 0.01) << marker.name;
    EXPECT_LT(marker.offset_in_joint.norm(), 0.5) << marker.name;
  }
  EXPECT_EQ(body.skeleton.JointCount(), 28);
  EXPECT_EQ(body.capsules.size(), 22u);
  EXPECT_DOUBLE_EQ(body.height_m, 1.75);
  EXPECT_DOUBLE_EQ(body.marker_radius_m, 0.007);
  EXPECT_EQ(ErrorOf(body), "");
}

TEST(BuiltInBodyTemplate, Hdm05IsTheCmuSkeletonWithTheHdm05Suit) {
  const BodyTemplate cmu = MakeCmu41Template();
  const BodyTemplate hdm = BuiltInBodyTemplate("hdm05");
  ExpectNameAndLabels(hdm, "hdm05", kHdm05MarkerLabels);
  ASSERT_EQ(hdm.marker_set.markers.size(), 41u);
  // The same labels, RBAC included, in another order.
  EXPECT_EQ(std::set<std::string_view>(kHdm05MarkerLabels.begin(), kHdm05MarkerLabels.end()),
            std::set<std::string_view>(kCmu41MarkerLabels.begin(), kCmu41MarkerLabels.end()));
  EXPECT_NE(std::vector<std::string_view>(kHdm05MarkerLabels.begin(), kHdm05MarkerLabels.end()),
            std::vector<std::string_view>(kCmu41MarkerLabels.begin(), kCmu41MarkerLabels.end()));
  for (const MarkerAttachment& marker : hdm.marker_set.markers) {
    const MarkerAttachment& same = MarkerOf(cmu, marker.name);
    EXPECT_EQ(marker.joint, same.joint) << marker.name;
    // Placed as HDM05 places them: within 12 cm of the CMU positions.
    EXPECT_LT((marker.offset_in_joint - same.offset_in_joint).norm(), 0.12) << marker.name;
  }
  ExpectTheCmuBody(hdm, cmu);
  EXPECT_EQ(ErrorOf(hdm), "");

  // Where the suits differ: CMU's thigh, shank, upper-arm and forearm
  // markers sit at other places left and right, HDM05's mirror each other;
  // HDM05's wrist markers sit nearer the elbow.
  const auto offset = [](const BodyTemplate& body, const std::string& name) {
    return MarkerOf(body, name).offset_in_joint;
  };
  const auto asymmetry_m = [&](const BodyTemplate& body, const std::string& marker) {
    const Eigen::Vector3d right = offset(body, "R" + marker);
    return (offset(body, "L" + marker) - Eigen::Vector3d(-right.x(), right.y(), right.z())).norm();
  };
  for (const std::string marker : {"THI", "SHN", "UPA", "FRM"}) {
    EXPECT_GT(asymmetry_m(cmu, marker), 0.03) << marker;
    EXPECT_LT(asymmetry_m(hdm, marker), 1e-12) << marker;
  }
  EXPECT_LT(offset(hdm, "LWRA").x(), offset(cmu, "LWRA").x() - 0.05);
}

TEST(BuiltInBodyTemplate, GenericIsPlugInGaitsFullBodySetOnTheCmuBody) {
  const BodyTemplate cmu = MakeCmu41Template();
  const BodyTemplate body = BuiltInBodyTemplate("generic");
  ExpectNameAndLabels(body, "generic", kGenericMarkerLabels);
  ASSERT_EQ(body.marker_set.markers.size(), 39u);
  ExpectTheCmuBody(body, cmu);
  EXPECT_EQ(ErrorOf(body), "");
  for (const MarkerAttachment& marker : body.marker_set.markers) {
    // On the skin, one marker radius out; the wrist-bar markers at the ends
    // of the bar.
    const bool on_bar = marker.name.substr(1) == "WRA" || marker.name.substr(1) == "WRB";
    EXPECT_NEAR(HeightAboveSkin(body, marker), body.marker_radius_m + (on_bar ? 0.027 : 0.0), 1e-12) << marker.name;
    // Left markers on the left, right ones on the right, the rest on the
    // midline but RBAK.
    const double x = MarkerInWorld(body, marker.name).x();
    if (marker.name == "RBAK") {
      EXPECT_LT(x, -0.05);
    } else if (marker.name[0] == 'L') {
      EXPECT_GT(x, 0.04) << marker.name;
    } else if (marker.name[0] == 'R') {
      EXPECT_LT(x, -0.04) << marker.name;
    } else {
      EXPECT_EQ(x, 0.0) << marker.name;
    }
  }
  // Where the landmark is a CMU one, the marker is CMU's.
  for (const auto& [generic, cmu_name] : std::vector<std::pair<std::string, std::string>>{
           {"LASI", "LFWT"}, {"RASI", "RFWT"}, {"LPSI", "LBWT"}, {"RPSI", "RBWT"}, {"RBAK", "RBAC"},
           {"LKNE", "LKNE"}, {"RANK", "RANK"}, {"LFHD", "LFHD"}, {"RSHO", "RSHO"}, {"LELB", "LELB"},
           {"RWRA", "RWRA"}, {"LWRB", "LWRB"}, {"RFIN", "RFIN"}, {"C7", "C7"},     {"T10", "T10"},
           {"CLAV", "CLAV"}, {"STRN", "STRN"}}) {
    EXPECT_EQ(MarkerOf(body, generic).joint, MarkerOf(cmu, cmu_name).joint) << generic;
    EXPECT_EQ(MarkerOf(body, generic).offset_in_joint, MarkerOf(cmu, cmu_name).offset_in_joint) << generic;
  }

  // Each marker at its landmark (world, T-pose; y backward, z up).
  const auto at = [&](const std::string& name) { return MarkerInWorld(body, name); };
  const auto joint = [&](const std::string& name) { return JointInWorld(body, name); };
  const Eigen::Vector3d hip = joint("LeftUpLeg"), knee = joint("LeftLeg"), ankle = joint("LeftFoot");
  const Eigen::Vector3d shoulder = joint("LeftArm"), elbow = joint("LeftForeArm"), wrist = joint("LeftHand");
  EXPECT_LT(at("LASI").y(), hip.y() - 0.05);  // iliac spines above the hip, in front and behind
  EXPECT_GT(at("LASI").z(), hip.z() + 0.05);
  EXPECT_GT(at("LPSI").y(), hip.y() + 0.05);
  EXPECT_GT(at("LPSI").z(), hip.z() + 0.05);
  // Thigh and shank markers on the lateral line hip–knee and knee–ankle,
  // in the lower third on the left, higher on the right.
  const double thigh_m = hip.z() - knee.z(), shank_m = knee.z() - ankle.z();
  EXPECT_NEAR(at("LTHI").y(), hip.y(), 1e-12);
  EXPECT_GT(at("LTHI").z(), knee.z());
  EXPECT_LT(at("LTHI").z(), knee.z() + thigh_m / 3);
  EXPECT_GT(at("RTHI").z(), at("LTHI").z() + 0.1);
  EXPECT_LT(at("RTHI").z(), hip.z());
  EXPECT_NEAR(at("LTIB").y(), knee.y(), 1e-12);
  EXPECT_GT(at("LTIB").z(), ankle.z());
  EXPECT_LT(at("LTIB").z(), ankle.z() + shank_m / 3);
  EXPECT_GT(at("RTIB").z(), at("LTIB").z() + 0.08);
  EXPECT_LT(at("RTIB").z(), knee.z());
  EXPECT_NEAR(at("LKNE").z(), knee.z(), 0.01);  // lateral epicondyle, lateral malleolus
  EXPECT_GT(at("LKNE").x(), knee.x() + 0.06);
  EXPECT_NEAR(at("LANK").z(), ankle.z(), 0.01);
  EXPECT_GT(at("LANK").x(), ankle.x() + 0.03);
  // Heel behind the ankle at about the toe marker's height; toe marker on
  // the foot, in front of the ankle and behind the toe joint.
  EXPECT_EQ(body.skeleton.joint(MarkerOf(body, "LTOE").joint).name, "LeftFoot");
  EXPECT_EQ(body.skeleton.joint(MarkerOf(body, "LHEE").joint).name, "LeftFoot");
  EXPECT_GT(at("LHEE").y(), ankle.y() + 0.05);
  EXPECT_NEAR(at("LHEE").z(), at("LTOE").z(), 0.01);
  EXPECT_LT(at("LTOE").y(), ankle.y() - 0.12);
  EXPECT_GT(at("LTOE").y(), joint("LeftToeBase").y());
  // Head markers in one horizontal plane, front ones in front of the head.
  EXPECT_NEAR(at("LBHD").z(), at("LFHD").z(), 1e-12);
  EXPECT_LT(at("LFHD").y(), joint("Head").y() - 0.05);
  EXPECT_GT(at("LBHD").y(), joint("Head").y() + 0.05);
  // Trunk: C7 above T10 behind, CLAV above STRN in front, RBAK behind.
  EXPECT_GT(at("C7").z(), at("T10").z() + 0.15);
  EXPECT_GT(at("C7").y(), 0.03);
  EXPECT_GT(at("T10").y(), 0.03);
  EXPECT_GT(at("CLAV").z(), at("STRN").z() + 0.1);
  EXPECT_LT(at("CLAV").y(), -0.03);
  EXPECT_LT(at("STRN").y(), -0.03);
  EXPECT_GT(at("RBAK").y(), 0.05);
  // Arm: acromion over the shoulder, elbow and wrist bar at their joints,
  // the upper-arm marker in the upper third on the left and the lower third
  // on the right, the forearm marker in the lower third on the left and the
  // upper third on the right, the finger marker on the hand.
  const double upper_arm_m = elbow.x() - shoulder.x(), forearm_m = wrist.x() - elbow.x();
  EXPECT_NEAR(at("LSHO").x(), shoulder.x(), 0.01);
  EXPECT_GT(at("LSHO").z(), shoulder.z() + 0.03);
  EXPECT_NEAR(at("LELB").x(), elbow.x(), 0.01);
  EXPECT_NEAR(at("LWRA").x(), wrist.x(), 0.02);
  EXPECT_LT(at("LWRA").y(), -0.05);  // thumb side: forward, palms down
  EXPECT_GT(at("LWRB").y(), 0.05);
  EXPECT_GT(at("LFIN").x(), wrist.x() + 0.05);
  EXPECT_GT(at("LUPA").x(), shoulder.x());
  EXPECT_LT(at("LUPA").x(), shoulder.x() + upper_arm_m / 3);
  EXPECT_GT(-at("RUPA").x(), shoulder.x() + 2 * upper_arm_m / 3);
  EXPECT_LT(-at("RUPA").x(), elbow.x());
  EXPECT_GT(at("LFRM").x(), elbow.x() + 2 * forearm_m / 3);
  EXPECT_LT(at("LFRM").x(), wrist.x());
  EXPECT_GT(-at("RFRM").x(), elbow.x());
  EXPECT_LT(-at("RFRM").x(), elbow.x() + forearm_m / 3);

  // Every other right marker mirrors its left one.
  for (const std::string_view label : kGenericMarkerLabels) {
    const std::string name(label);
    if (name[0] != 'L') continue;
    const std::string key = name.substr(1);
    const Eigen::Vector3d left = at(name), right = at("R" + key);
    const double asymmetry_m = (left - Eigen::Vector3d(-right.x(), right.y(), right.z())).norm();
    if (key == "THI" || key == "TIB" || key == "UPA" || key == "FRM") {
      EXPECT_GT(asymmetry_m, 0.07) << key;
    } else {
      EXPECT_LT(asymmetry_m, 1e-12) << key;
    }
  }
}

TEST(BuiltInBodyTemplate, SizesFollowTheOptions) {
  const BodyTemplate small = BuiltInBodyTemplate("cmu41", {1.5, 0.005});
  const BodyTemplate tall = BuiltInBodyTemplate("hdm05", {2.0, 0.01});
  EXPECT_DOUBLE_EQ(small.height_m, 1.5);
  EXPECT_DOUBLE_EQ(small.marker_radius_m, 0.005);
  EXPECT_DOUBLE_EQ(tall.height_m, 2.0);
  const int head = small.skeleton.FindJoint("Head");
  ASSERT_GE(head, 0);
  EXPECT_NEAR(tall.skeleton.joint(head).offset_in_parent.z() / small.skeleton.joint(head).offset_in_parent.z(),
              2.0 / 1.5, 1e-12);
}

TEST(BuiltInBodyTemplate, NamesAndUnknownNames) {
  const std::vector<std::string_view>& names = BuiltInBodyTemplateNames();
  ASSERT_EQ(names.size(), 3u);
  EXPECT_EQ(names[2], "generic");
  for (const std::string_view name : names) EXPECT_EQ(BuiltInBodyTemplate(name).name, name);
  try {
    BuiltInBodyTemplate("vicon_pig");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()), "no built-in body template 'vicon_pig' (built in: cmu41, hdm05, generic)");
  }
}

TEST(BodyTemplateOptions, RejectsSizesOutOfRange) {
  EXPECT_NO_THROW(BodyTemplateOptions{}.Check());
  EXPECT_THROW((BodyTemplateOptions{0.5, 0.007}.Check()), Error);
  EXPECT_THROW((BodyTemplateOptions{2.5, 0.007}.Check()), Error);
  EXPECT_THROW((BodyTemplateOptions{std::nan(""), 0.007}.Check()), Error);
  EXPECT_THROW((BodyTemplateOptions{1.75, 0.001}.Check()), Error);
  EXPECT_THROW((BodyTemplateOptions{1.75, 0.03}.Check()), Error);
  EXPECT_THROW(BuiltInBodyTemplate("cmu41", {0.5, 0.007}), Error);
  EXPECT_THROW(MakeHdm05Template({1.75, std::nan("")}), Error);
}

TEST(BodyTemplate, CheckNamesWhatIsWrong) {
  const BodyTemplate good = MakeCmu41Template();
  const int knee = good.skeleton.FindJoint("LeftLeg");
  const int hand = good.skeleton.FindJoint("LeftHand");
  ASSERT_GE(knee, 0);
  ASSERT_GE(hand, 0);
  const auto with_joint = [&](int index, auto edit) {
    std::vector<Joint> joints = good.skeleton.joints();
    edit(joints[static_cast<std::size_t>(index)]);
    BodyTemplate body = good;
    body.skeleton = Skeleton(std::move(joints));
    return ErrorOf(body);
  };
  EXPECT_EQ(with_joint(knee, [](Joint& joint) { joint.axis_a = {0.0, 0.0, 0.0}; }),
            "body template 'cmu41': joint 'LeftLeg' axis_a is not a unit vector");
  EXPECT_EQ(with_joint(hand, [](Joint& joint) { joint.axis_b = joint.axis_a; }),
            "body template 'cmu41': joint 'LeftHand' axis_a and axis_b are parallel (a universal joint needs two "
            "directions)");
  EXPECT_EQ(with_joint(knee, [](Joint& joint) { joint.limits.max_rad[0] = -1.0; }),
            "body template 'cmu41': joint 'LeftLeg' limit 0 has min > max");
  EXPECT_EQ(with_joint(knee, [](Joint& joint) { joint.parent = -1; }),
            "body template 'cmu41': the skeleton must have one root, the first joint");

  BodyTemplate body = good;
  body.marker_set.markers[3].weight = -1.0;
  EXPECT_EQ(ErrorOf(body), "body template 'cmu41': marker 'RBWT' weight must be finite and not negative");
  body = good;
  body.marker_set.markers[0].joint = 99;
  EXPECT_NE(ErrorOf(body).find("'LFWT' is on no joint"), std::string::npos);
  body = good;
  body.marker_set.markers[1].name = "LFWT";
  EXPECT_NE(ErrorOf(body).find("named twice"), std::string::npos);
  body = good;
  body.capsules[2].radius_m = 0.0;
  EXPECT_EQ(ErrorOf(body), "body template 'cmu41': capsule 2 radius must be positive");
  body = good;
  body.capsules[2].joint = -1;
  EXPECT_EQ(ErrorOf(body), "body template 'cmu41': capsule 2 is on no joint");
  body = good;
  body.height_m = 0.0;
  EXPECT_EQ(ErrorOf(body), "body template 'cmu41': height_m must be positive");
  body = good;
  body.name.clear();
  EXPECT_EQ(ErrorOf(body), "body template: no name");
  body = good;
  body.skeleton = Skeleton();
  EXPECT_EQ(ErrorOf(body), "body template 'cmu41': no joints");
}

TEST(MarkerSet, SubjectPrefixesAreIgnoredWhenAsked) {
  EXPECT_EQ(WithoutSubjectPrefix("Bastian:LFHD"), "LFHD");
  EXPECT_EQ(WithoutSubjectPrefix("LFHD"), "LFHD");
  EXPECT_EQ(WithoutSubjectPrefix("a:b:C7"), "C7");
  EXPECT_EQ(WithoutSubjectPrefix("Male:"), "");
  const BodyTemplate body = MakeCmu41Template();
  EXPECT_EQ(body.marker_set.Find("Male:LFHD"), -1);
  EXPECT_EQ(body.marker_set.FindIgnoringSubjectPrefix("Male:LFHD"), body.marker_set.Find("LFHD"));
  EXPECT_EQ(body.marker_set.FindIgnoringSubjectPrefix("RBAC"), body.marker_set.Find("RBAC"));
  EXPECT_EQ(body.marker_set.FindIgnoringSubjectPrefix("Male:LBAC"), -1);

  MarkerSet prefixed;
  prefixed.markers.resize(3);
  prefixed.markers[0].name = "A:X";
  prefixed.markers[1].name = "B:X";
  prefixed.markers[2].name = "A:Y";
  EXPECT_EQ(prefixed.FindIgnoringSubjectPrefix("Y"), 2);
  EXPECT_EQ(prefixed.FindIgnoringSubjectPrefix("C:Y"), 2);
  EXPECT_EQ(prefixed.FindIgnoringSubjectPrefix("B:X"), 1);  // exact
  EXPECT_EQ(prefixed.FindIgnoringSubjectPrefix("X"), -1);   // two candidates
}

}  // namespace
}  // namespace opticap::core

#include "opticap/core/body_template.h"

#include <cmath>
#include <set>
#include <string>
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

TEST(BuiltInBodyTemplate, Cmu41Has41UniqueMarkersEachOnAJoint) {
  const BodyTemplate body = BuiltInBodyTemplate("cmu41");
  EXPECT_EQ(body.name, "cmu41");
  EXPECT_EQ(body.marker_set.name, "cmu41");
  ASSERT_EQ(body.marker_set.markers.size(), 41u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < body.marker_set.markers.size(); ++i) {
    const MarkerAttachment& marker = body.marker_set.markers[i];
    EXPECT_EQ(marker.name, kCmu41MarkerLabels[i]);
    EXPECT_TRUE(names.insert(marker.name).second) << marker.name;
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
  EXPECT_EQ(hdm.name, "hdm05");
  EXPECT_EQ(hdm.marker_set.name, "hdm05");
  ASSERT_EQ(hdm.marker_set.markers.size(), 41u);
  // The same labels, RBAC included, in another order.
  EXPECT_EQ(std::set<std::string_view>(kHdm05MarkerLabels.begin(), kHdm05MarkerLabels.end()),
            std::set<std::string_view>(kCmu41MarkerLabels.begin(), kCmu41MarkerLabels.end()));
  EXPECT_NE(std::vector<std::string_view>(kHdm05MarkerLabels.begin(), kHdm05MarkerLabels.end()),
            std::vector<std::string_view>(kCmu41MarkerLabels.begin(), kCmu41MarkerLabels.end()));
  for (std::size_t i = 0; i < hdm.marker_set.markers.size(); ++i) {
    const MarkerAttachment& marker = hdm.marker_set.markers[i];
    EXPECT_EQ(marker.name, kHdm05MarkerLabels[i]);
    const MarkerAttachment& same = cmu.marker_set.markers[static_cast<std::size_t>(cmu.marker_set.Find(marker.name))];
    EXPECT_EQ(marker.joint, same.joint) << marker.name;
    // Placed as HDM05 places them: within 12 cm of the CMU positions.
    EXPECT_LT((marker.offset_in_joint - same.offset_in_joint).norm(), 0.12) << marker.name;
  }
  ASSERT_EQ(hdm.skeleton.JointCount(), cmu.skeleton.JointCount());
  for (int j = 0; j < cmu.skeleton.JointCount(); ++j) {
    EXPECT_EQ(hdm.skeleton.joint(j).name, cmu.skeleton.joint(j).name);
    EXPECT_EQ(hdm.skeleton.joint(j).offset_in_parent, cmu.skeleton.joint(j).offset_in_parent);
  }
  EXPECT_EQ(hdm.capsules.size(), cmu.capsules.size());
  EXPECT_EQ(ErrorOf(hdm), "");

  // Where the suits differ: CMU's thigh, shank, upper-arm and forearm
  // markers sit at other places left and right, HDM05's mirror each other;
  // HDM05's wrist markers sit nearer the elbow.
  const auto offset = [](const BodyTemplate& body, const std::string& name) {
    return body.marker_set.markers[static_cast<std::size_t>(body.marker_set.Find(name))].offset_in_joint;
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
  ASSERT_EQ(names.size(), 2u);
  for (const std::string_view name : names) EXPECT_EQ(BuiltInBodyTemplate(name).name, name);
  try {
    BuiltInBodyTemplate("vicon_pig");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()), "no built-in body template 'vicon_pig' (built in: cmu41, hdm05)");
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

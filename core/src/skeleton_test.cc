#include "opticap/core/skeleton.h"

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/core/marker_set.h"

namespace opticap::core {
namespace {

Joint MakeJoint(std::string name, int parent = -1, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  Joint joint;
  joint.name = std::move(name);
  joint.parent = parent;
  joint.offset_in_parent = offset;
  return joint;
}

TEST(Skeleton, FindsJointsChildrenAndRoots) {
  const Skeleton skeleton({MakeJoint("root"), MakeJoint("a", 0), MakeJoint("b", 0), MakeJoint("other_root"),
                           MakeJoint("c", 1)});
  EXPECT_EQ(skeleton.FindJoint("b"), 2);
  EXPECT_EQ(skeleton.FindJoint("missing"), -1);
  EXPECT_EQ(skeleton.Children(0), (std::vector<int>{1, 2}));
  EXPECT_EQ(skeleton.Roots(), (std::vector<int>{0, 3}));
}

TEST(Skeleton, RejectsChildBeforeParentDuplicatesAndBadOffsets) {
  EXPECT_THROW(Skeleton({MakeJoint("a", 1), MakeJoint("b")}), Error);
  EXPECT_THROW(Skeleton({MakeJoint("a", 0)}), Error);  // its own parent: a cycle
  EXPECT_THROW(Skeleton({MakeJoint("a"), MakeJoint("a", 0)}), Error);
  EXPECT_THROW(Skeleton({MakeJoint("")}), Error);
  EXPECT_THROW(Skeleton({MakeJoint("a", -1, {NAN, 0, 0})}), Error);
}

TEST(MarkerSet, RejectsDuplicateNamesAndUnknownJoints) {
  MarkerSet set;
  set.name = "test";
  set.markers.resize(2);
  set.markers[0].name = "LFHD";
  set.markers[0].joint = 0;
  set.markers[1].name = "RFHD";
  set.markers[1].joint = 1;
  EXPECT_NO_THROW(set.Check(2));
  EXPECT_EQ(set.Find("RFHD"), 1);
  EXPECT_THROW(set.Check(1), Error);
  set.markers[1].name = "LFHD";
  EXPECT_THROW(set.Check(2), Error);
}

}  // namespace
}  // namespace opticap::core

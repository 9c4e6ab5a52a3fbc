#include "opticap/io/bvh_summary.h"

#include <gtest/gtest.h>

#include "opticap/io/bvh_reader.h"

namespace opticap::io {
namespace {

TEST(BvhSummary, CountsJointsChannelsFramesAndOrders) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT A\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT B\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n"
      " JOINT C\n {\n  OFFSET 0 1 0\n  CHANNELS 4 Xposition Xrotation Yrotation Zrotation\n"
      "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
      "ROOT D\n{\n OFFSET 0 0 0\n CHANNELS 1 Yrotation\n}\n"
      "ROOT E\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\n"
      "MOTION\nFrames: 4\nFrame Time: 0.25\n"
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const BvhSummary summary = SummarizeBvh(ReadBvhFromString(text, "summary.bvh"));
  EXPECT_EQ(summary.root_count, 3);
  EXPECT_EQ(summary.joint_count, 5);
  EXPECT_EQ(summary.end_site_count, 2);
  EXPECT_EQ(summary.channel_count, 14);
  EXPECT_EQ(summary.position_channel_joint_count, 2);
  EXPECT_EQ(summary.frame_count, 4);
  EXPECT_EQ(summary.frame_time_s, 0.25);
  EXPECT_EQ(summary.rate_hz, 4.0);
  EXPECT_EQ(summary.duration_s, 1.0);
  ASSERT_EQ(summary.rotation_orders.size(), 4u);
  EXPECT_EQ(summary.rotation_orders[0].order, "ZXY");
  EXPECT_EQ(summary.rotation_orders[0].joint_count, 2);
  EXPECT_EQ(summary.rotation_orders[1].order, "XYZ");
  EXPECT_EQ(summary.rotation_orders[1].joint_count, 1);
  EXPECT_EQ(summary.rotation_orders[2].order, "Y");
  EXPECT_EQ(summary.rotation_orders[3].order, "none");
  EXPECT_EQ(summary.rotation_orders[3].joint_count, 1);
}

}  // namespace
}  // namespace opticap::io

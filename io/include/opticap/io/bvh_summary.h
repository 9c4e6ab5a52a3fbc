#pragma once
// What `opticap info` tells about a BVH file.

#include <string>
#include <vector>

#include "opticap/io/bvh_file.h"

namespace opticap::io {

struct BvhRotationOrderCount {
  // Rotation channels as letters in listed order: "ZXY", "XYZ", …; "none"
  // for joints without rotation channels; unusual sets as listed ("Z",
  // "XYZX").
  std::string order;
  int joint_count = 0;
};

struct BvhSummary {
  int root_count = 0;
  int joint_count = 0;     // ROOT and JOINT blocks
  int end_site_count = 0;
  int channel_count = 0;   // values per frame
  int position_channel_joint_count = 0;  // joints (roots included) with position channels
  int frame_count = 0;
  double frame_time_s = 0.0;
  double rate_hz = 0.0;      // 1 / frame time
  double duration_s = 0.0;   // frame_count × frame_time_s
  std::vector<BvhRotationOrderCount> rotation_orders;  // order of first appearance, End Sites left out
};

BvhSummary SummarizeBvh(const BvhFile& file);

}  // namespace opticap::io

#include "opticap/io/bvh_summary.h"

#include <map>

namespace opticap::io {

BvhSummary SummarizeBvh(const BvhFile& file) {
  BvhSummary summary;
  std::map<std::string, std::size_t> index_of_order;
  summary.channel_count = file.channel_count;
  summary.frame_count = file.frame_count;
  summary.frame_time_s = file.frame_time_s;
  summary.rate_hz = file.frame_time_s > 0.0 ? 1.0 / file.frame_time_s : 0.0;
  summary.duration_s = file.frame_count * file.frame_time_s;
  for (const BvhJoint& joint : file.joints) {
    if (joint.end_site) {
      ++summary.end_site_count;
      continue;
    }
    ++summary.joint_count;
    if (joint.parent < 0) ++summary.root_count;
    for (const BvhChannel channel : joint.channels) {
      if (IsPosition(channel)) {
        ++summary.position_channel_joint_count;
        break;
      }
    }
    std::string letters = BvhRotationChannelLetters(joint);
    if (letters.empty()) letters = "none";
    const auto [it, inserted] = index_of_order.emplace(letters, summary.rotation_orders.size());
    if (inserted) summary.rotation_orders.push_back({letters, 0});
    ++summary.rotation_orders[it->second].joint_count;
  }
  return summary;
}

}  // namespace opticap::io

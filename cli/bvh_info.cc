// `opticap info` for a BVH file.

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_summary.h"

namespace opticap::cli {

void PrintBvhInfo(const std::filesystem::path& path, bool json) {
  const io::BvhFile file = io::ReadBvh(path);
  const io::BvhSummary summary = io::SummarizeBvh(file);

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "bvh";
    out["roots"] = summary.root_count;
    out["joints"] = summary.joint_count;
    out["end_sites"] = summary.end_site_count;
    out["channels"] = summary.channel_count;
    out["joints_with_position_channels"] = summary.position_channel_joint_count;
    out["frames"] = summary.frame_count;
    out["frame_time_s"] = summary.frame_time_s;
    out["rate_hz"] = summary.rate_hz;
    out["duration_s"] = summary.duration_s;
    nlohmann::ordered_json orders = nlohmann::ordered_json::array();
    for (const io::BvhRotationOrderCount& order : summary.rotation_orders) {
      orders.push_back({{"order", order.order}, {"joints", order.joint_count}});
    }
    out["rotation_orders"] = orders;
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (const io::BvhJoint& joint : file.joints) {
      if (!joint.end_site) names.push_back(joint.name);
    }
    out["joint_names"] = names;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           BVH\n");
  std::printf("joints:           %d (%d root%s, %d End Site%s)\n", summary.joint_count, summary.root_count,
              summary.root_count == 1 ? "" : "s", summary.end_site_count, summary.end_site_count == 1 ? "" : "s");
  std::printf("channels:         %d per frame (%d joint%s with position channels)\n", summary.channel_count,
              summary.position_channel_joint_count, summary.position_channel_joint_count == 1 ? "" : "s");
  std::printf("frames:           %d\n", summary.frame_count);
  std::printf("frame time:       %.9g s (%.6g Hz, %.3f s in all)\n", summary.frame_time_s, summary.rate_hz,
              summary.duration_s);
  std::printf("rotation orders: ");
  for (const io::BvhRotationOrderCount& order : summary.rotation_orders) {
    std::printf(" %s×%d", order.order.c_str(), order.joint_count);
  }
  std::printf("\n");
}

}  // namespace opticap::cli

// `opticap info` for a body template file (.toml with a [template] table).

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/core/body_template.h"
#include "opticap/io/body_template_file.h"

namespace opticap::cli {

void PrintBodyTemplateInfo(const std::filesystem::path& path, bool json) {
  const core::BodyTemplate body = io::ReadBodyTemplateFile(path);
  const core::Skeleton& skeleton = body.skeleton;

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "body template";
    out["name"] = body.name;
    out["marker_set"] = body.marker_set.name;
    out["height_m"] = body.height_m;
    out["marker_radius_m"] = body.marker_radius_m;
    out["joint_count"] = skeleton.JointCount();
    out["marker_count"] = body.marker_set.markers.size();
    out["capsule_count"] = body.capsules.size();
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (const core::Joint& joint : skeleton.joints()) {
      nlohmann::ordered_json entry;
      entry["name"] = joint.name;
      entry["parent"] = joint.parent < 0 ? "" : skeleton.joint(joint.parent).name;
      entry["type"] = core::ToString(joint.type);
      joints.push_back(entry);
    }
    out["joints"] = joints;
    nlohmann::ordered_json markers = nlohmann::ordered_json::array();
    for (const core::MarkerAttachment& marker : body.marker_set.markers) {
      markers.push_back({{"name", marker.name}, {"joint", skeleton.joint(marker.joint).name}});
    }
    out["markers"] = markers;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           body template (TOML)\n");
  std::printf("name:             %s\n", body.name.c_str());
  if (body.marker_set.name != body.name) std::printf("marker set:       %s\n", body.marker_set.name.c_str());
  std::printf("height:           %.3f m\n", body.height_m);
  std::printf("marker radius:    %.1f mm\n", body.marker_radius_m * 1000.0);
  std::printf("joints:           %d (root %s)\n", skeleton.JointCount(), skeleton.joint(0).name.c_str());
  std::printf("markers:          %zu\n", body.marker_set.markers.size());
  std::printf("capsules:         %zu\n", body.capsules.size());
  // The markers of each joint, in the skeleton's order.
  for (int j = 0; j < skeleton.JointCount(); ++j) {
    std::string names;
    for (const core::MarkerAttachment& marker : body.marker_set.markers) {
      if (marker.joint == j) names += " " + marker.name;
    }
    if (!names.empty()) std::printf("  %-15s%s\n", (skeleton.joint(j).name + ":").c_str(), names.c_str());
  }
}

}  // namespace opticap::cli

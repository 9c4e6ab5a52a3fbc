#include "opticap/core/marker_set.h"

#include <set>

#include "opticap/core/error.h"

namespace opticap::core {

std::string_view WithoutSubjectPrefix(std::string_view label) {
  const std::size_t colon = label.rfind(':');
  return colon == std::string_view::npos ? label : label.substr(colon + 1);
}

int MarkerSet::FindIgnoringSubjectPrefix(std::string_view label) const {
  const int exact = Find(label);
  if (exact >= 0) return exact;
  const std::string_view wanted = WithoutSubjectPrefix(label);
  int found = -1;
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (WithoutSubjectPrefix(markers[i].name) != wanted) continue;
    if (found >= 0) return -1;
    found = static_cast<int>(i);
  }
  return found;
}

int MarkerSet::Find(std::string_view marker_name) const {
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].name == marker_name) return static_cast<int>(i);
  }
  return -1;
}

void MarkerSet::Check(int joint_count) const {
  std::set<std::string, std::less<>> names;
  for (const MarkerAttachment& marker : markers) {
    if (marker.name.empty()) throw Error("marker set '" + name + "': a marker has no name");
    if (!names.insert(marker.name).second) {
      throw Error("marker set '" + name + "': marker '" + marker.name + "' named twice");
    }
    if (marker.joint < 0 || marker.joint >= joint_count) {
      throw Error("marker set '" + name + "': marker '" + marker.name + "' is on no joint of the skeleton");
    }
  }
}

}  // namespace opticap::core

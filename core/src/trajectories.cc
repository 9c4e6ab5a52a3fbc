#include "opticap/core/trajectories.h"

#include <algorithm>

#include "opticap/core/error.h"

namespace opticap::core {

MarkerTrajectories::MarkerTrajectories(std::vector<std::string> marker_names, int frame_count,
                                       double rate_hz, int first_frame)
    : names_(std::move(marker_names)),
      frame_count_(frame_count),
      rate_hz_(rate_hz),
      first_frame_(first_frame) {
  if (frame_count < 0) throw Error("marker trajectories: negative frame count");
  samples_.resize(static_cast<std::size_t>(frame_count) * names_.size());
}

int MarkerTrajectories::FindMarker(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

std::int64_t MarkerTrajectories::MissingCount() const {
  return std::count_if(samples_.begin(), samples_.end(),
                       [](const MarkerSample& sample) { return !sample.Present(); });
}

}  // namespace opticap::core

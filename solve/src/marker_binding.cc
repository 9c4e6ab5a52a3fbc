#include "opticap/solve/marker_binding.h"

#include <algorithm>
#include <string>

#include "opticap/core/error.h"

namespace opticap::solve {
namespace {

// The first few names of a list, for an error message.
std::string FirstNames(const std::vector<std::string>& names) {
  constexpr std::size_t kShown = 6;
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < kShown; ++i) text += (i > 0 ? ", " : "") + names[i];
  if (names.size() > kShown) text += ", ...";
  return text.empty() ? "none" : text;
}

}  // namespace

int MarkerBinding::BoundCount() const {
  return static_cast<int>(std::count_if(trajectory_of_marker.begin(), trajectory_of_marker.end(),
                                        [](int trajectory) { return trajectory >= 0; }));
}

MarkerBinding BindMarkers(const SkeletonModel& model, const core::MarkerTrajectories& take) {
  MarkerBinding binding;
  binding.trajectory_of_marker.assign(model.MarkerCount(), -1);
  for (int trajectory = 0; trajectory < take.MarkerCount(); ++trajectory) {
    const int marker = model.marker_set().FindIgnoringSubjectPrefix(take.Names()[trajectory]);
    if (marker >= 0 && binding.trajectory_of_marker[marker] < 0) {
      binding.trajectory_of_marker[marker] = trajectory;
    } else {
      binding.unused_labels.push_back(take.Names()[trajectory]);
    }
  }
  std::vector<std::string> model_names;
  for (int marker = 0; marker < model.MarkerCount(); ++marker) {
    model_names.push_back(model.marker(marker).name);
    if (binding.trajectory_of_marker[marker] < 0) binding.missing_markers.push_back(model.marker(marker).name);
  }
  if (binding.BoundCount() == 0) {
    throw core::Error("no trajectory of the take is labelled as a marker of '" + model.marker_set().name +
                      "' (the take's labels: " + FirstNames(take.Names()) + "; the marker set's: " +
                      FirstNames(model_names) + ")");
  }
  return binding;
}

void FrameMarkersOf(const core::MarkerTrajectories& take, const MarkerBinding& binding, int frame,
                    FrameMarkers& markers) {
  const int count = static_cast<int>(binding.trajectory_of_marker.size());
  markers.marker_in_world.resize(count);
  markers.seen.resize(count);
  for (int marker = 0; marker < count; ++marker) {
    const int trajectory = binding.trajectory_of_marker[marker];
    markers.seen[marker] = 0;
    if (trajectory < 0) continue;
    const core::MarkerSample& sample = take.At(frame, trajectory);
    if (!sample.Present()) continue;
    if (!sample.p_in_world.allFinite()) {
      throw core::Error("marker " + take.Names()[trajectory] + " at frame " + std::to_string(take.FirstFrame() + frame) +
                        " has a position that is not finite");
    }
    markers.marker_in_world[marker] = sample.p_in_world;
    markers.seen[marker] = 1;
  }
}

std::vector<std::vector<int>> TrajectoriesBySegment(const SkeletonModel& model, const MarkerBinding& binding) {
  std::vector<std::vector<int>> segments(static_cast<std::size_t>(model.JointCount()));
  for (int marker = 0; marker < model.MarkerCount(); ++marker) {
    const int trajectory = binding.trajectory_of_marker[static_cast<std::size_t>(marker)];
    if (trajectory >= 0) segments[static_cast<std::size_t>(model.marker(marker).joint)].push_back(trajectory);
  }
  std::erase_if(segments, [](const std::vector<int>& segment) { return segment.size() < 2; });
  return segments;
}

}  // namespace opticap::solve

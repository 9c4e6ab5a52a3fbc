#include "c3d_events.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "c3d_parameter_values.h"

namespace opticap::io::internal {
namespace {

std::vector<std::string> StringsOf(const C3dGroup& group, std::string_view name) {
  const C3dParameter* parameter = group.Find(name);
  return parameter ? parameter->Strings() : std::vector<std::string>{};
}

std::string At(const std::vector<std::string>& strings, std::size_t i) {
  return i < strings.size() ? strings[i] : std::string();
}

}  // namespace

std::vector<C3dEvent> C3dEvents(const C3dFile& file, std::vector<C3dWarning>& warnings) {
  std::vector<C3dEvent> events;
  const C3dGroup* group = file.FindGroup("EVENT");
  const C3dParameter* times = group ? group->Find("TIMES") : nullptr;
  if (times != nullptr && times->type != C3dParameterType::kChar) {
    const std::size_t stored = times->numbers.size() / 2;
    std::size_t count = stored;
    if (std::optional<std::int64_t> used = C3dUnsignedCount(group->Find("USED"))) {
      count = static_cast<std::size_t>(*used);
      if (count > stored) {
        warnings.push_back({"EVENT:USED says " + std::to_string(count) + " events, EVENT:TIMES holds " +
                            std::to_string(stored) + "; read " + std::to_string(stored)});
        count = stored;
      }
    }
    const std::vector<std::string> labels = StringsOf(*group, "LABELS");
    const std::vector<std::string> contexts = StringsOf(*group, "CONTEXTS");
    const std::vector<std::string> subjects = StringsOf(*group, "SUBJECTS");
    const std::vector<std::string> descriptions = StringsOf(*group, "DESCRIPTIONS");
    std::size_t dropped = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const double minutes = times->numbers[2 * i];
      const double seconds = times->numbers[2 * i + 1];
      C3dEvent event;
      event.time_s = minutes * 60.0 + seconds;
      event.label = At(labels, i);
      event.context = At(contexts, i);
      event.subject = At(subjects, i);
      event.description = At(descriptions, i);
      if (!std::isfinite(event.time_s)) {
        ++dropped;
        continue;
      }
      events.push_back(std::move(event));
    }
    if (dropped > 0) {
      warnings.push_back({std::to_string(dropped) +
                          " event(s) of the EVENT group have no finite time; they were dropped"});
    }
  }
  if (events.empty()) events = file.header.header_events;
  return events;
}

}  // namespace opticap::io::internal

#include "opticap/solve/frame_range.h"

#include <algorithm>

#include "opticap/core/error.h"

namespace opticap::solve {

std::vector<int> FramesOfRanges(const std::vector<FrameRange>& ranges, int frame_count, const std::string& what) {
  if (ranges.empty()) throw core::Error(what + ": no frames asked for");
  std::vector<int> frames;
  for (const FrameRange& range : ranges) {
    if (range.first < 0 || range.last >= frame_count || range.first > range.last) {
      throw core::Error(what + ": frames " + std::to_string(range.first) + " to " + std::to_string(range.last) +
                        " are not within the take's " + std::to_string(frame_count));
    }
    for (int frame = range.first; frame <= range.last; ++frame) frames.push_back(frame);
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

}  // namespace opticap::solve

#pragma once
// Ranges of a take's frames, as subject calibration takes them: a static
// trial's one frame, a range of motion, or several of either.

#include <string>
#include <vector>

namespace opticap::solve {

// Frame indices into the take (0 for its first frame), inclusive.
struct FrameRange {
  int first = 0;
  int last = 0;
};

// The frames of `ranges` in take order, each once (ranges may overlap or
// come in any order). Throws core::Error, its message starting with `what`,
// when there is no range, or one is empty (last < first) or reaches outside
// a take of frame_count frames.
std::vector<int> FramesOfRanges(const std::vector<FrameRange>& ranges, int frame_count, const std::string& what);

}  // namespace opticap::solve

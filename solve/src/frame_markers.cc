#include "opticap/solve/frame_markers.h"

#include <numeric>

namespace opticap::solve {

int FrameMarkers::SeenCount() const { return std::accumulate(seen.begin(), seen.end(), 0); }

}  // namespace opticap::solve

#pragma once
// Events of a C3D file (internal to io).
//
// The EVENT group, when present, lists EVENT:USED events: EVENT:LABELS,
// EVENT:CONTEXTS, EVENT:SUBJECTS and EVENT:DESCRIPTIONS are strings, one per
// event; EVENT:TIMES is a 2 x n float array, (minutes, seconds) per event,
// the time being minutes * 60 + seconds from the start of the trial. Files
// without it may carry up to 18 events in the header (label, time, flag).

#include <vector>

#include "opticap/io/c3d_file.h"

namespace opticap::io::internal {

// The EVENT group's events, or the header's when the group has none.
std::vector<C3dEvent> C3dEvents(const C3dFile& file, std::vector<C3dWarning>& warnings);

}  // namespace opticap::io::internal

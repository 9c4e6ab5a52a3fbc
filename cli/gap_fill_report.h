#pragma once
// A gap-filling report (triangulate/gap_filling.h) as the commands that fill
// gaps (reconstruct, solve) print and write it.

#include <nlohmann/json.hpp>

#include "opticap/triangulate/gap_filling.h"

namespace opticap::cli {

nlohmann::ordered_json GapFillReportJson(const triangulate::GapFillReport& report);

// One summary line: "gaps filled:    F of N (...)".
void PrintGapFillSummary(const triangulate::GapFillReport& report, int max_gap_frames);

}  // namespace opticap::cli

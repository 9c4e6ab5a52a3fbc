#include "gap_fill_report.h"

#include <cstdio>

namespace opticap::cli {

nlohmann::ordered_json GapFillReportJson(const triangulate::GapFillReport& report) {
  return {{"gaps_found", report.gaps_found},
          {"gaps_filled_spline", report.gaps_filled_spline},
          {"gaps_filled_rigid", report.gaps_filled_rigid},
          {"gaps_unfilled", report.gaps_unfilled},
          {"samples_filled", report.samples_filled},
          {"longest_gap_frames", report.longest_gap_frames},
          {"end_gaps", report.end_gaps}};
}

void PrintGapFillSummary(const triangulate::GapFillReport& report, int max_gap_frames) {
  std::printf("gaps filled:    %lld of %lld (%lld rigid, %lld spline; %lld samples)",
              static_cast<long long>(report.gaps_filled_rigid + report.gaps_filled_spline),
              static_cast<long long>(report.gaps_found), static_cast<long long>(report.gaps_filled_rigid),
              static_cast<long long>(report.gaps_filled_spline), static_cast<long long>(report.samples_filled));
  if (report.gaps_unfilled > 0) {
    std::printf("; %lld left (longer than %d frames, longest %d)", static_cast<long long>(report.gaps_unfilled),
                max_gap_frames, report.longest_gap_frames);
  }
  std::printf("\n");
}

}  // namespace opticap::cli

#include "baseline_ratio.h"

#include <unistd.h>

#include <cstdio>

namespace opticap::bench {

BaselineRatioReporter::BaselineRatioReporter()
    : ConsoleReporter(::isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular) {}

void BaselineRatioReporter::ReportRuns(const std::vector<Run>& runs) {
  for (const Run& run : runs) {
    if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
    real_time_ns_[run.benchmark_name()] = run.GetAdjustedRealTime() *
        (run.time_unit == benchmark::kNanosecond ? 1.0 : run.time_unit == benchmark::kMicrosecond ? 1e3
                                                       : run.time_unit == benchmark::kMillisecond ? 1e6 : 1e9);
  }
  ConsoleReporter::ReportRuns(runs);
}

void BaselineRatioReporter::Finalize() {
  ConsoleReporter::Finalize();
  std::printf("\n");
  for (const Ratio& ratio : ratios_) {
    const auto subject = real_time_ns_.find(ratio.subject);
    const auto baseline = real_time_ns_.find(ratio.baseline);
    if (subject == real_time_ns_.end() || baseline == real_time_ns_.end()) continue;
    std::printf("ratio %s / %s = %.3f%s%s\n", ratio.subject.c_str(), ratio.baseline.c_str(),
                subject->second / baseline->second, ratio.goal.empty() ? "" : "   goal: ", ratio.goal.c_str());
  }
  std::fflush(stdout);
}

int RunWithRatios(int argc, char** argv, BaselineRatioReporter& reporter) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace opticap::bench

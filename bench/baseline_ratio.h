#pragma once
// Benchmarks here run each measured routine beside a baseline in the same
// run and report their ratio. This reporter prints Google Benchmark's usual
// table and then, for each (subject, baseline) pair registered with
// AddRatio, the ratio of their real times per iteration.

#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace opticap::bench {

class BaselineRatioReporter : public benchmark::ConsoleReporter {
 public:
  // Colours only on a terminal.
  BaselineRatioReporter();

  // Both names are benchmark names as reported (e.g. "BM_ReadC3d").
  void AddRatio(std::string subject, std::string baseline, std::string goal = "") {
    ratios_.push_back({std::move(subject), std::move(baseline), std::move(goal)});
  }

  void ReportRuns(const std::vector<Run>& runs) override;
  void Finalize() override;

 private:
  struct Ratio {
    std::string subject;
    std::string baseline;
    std::string goal;
  };
  std::vector<Ratio> ratios_;
  std::map<std::string, double> real_time_ns_;
};

// Runs the benchmarks registered so far with `reporter`; returns the exit code.
int RunWithRatios(int argc, char** argv, BaselineRatioReporter& reporter);

}  // namespace opticap::bench

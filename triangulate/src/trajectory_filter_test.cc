#include "opticap/triangulate/trajectory_filter.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

constexpr double kRateHz = 120.0;

// One marker whose x follows `x_of_time` (y and z stay 0), every sample
// measured.
core::MarkerTrajectories MakeTake(const std::function<double(double)>& x_of_time, int frames,
                                  double rate_hz = kRateHz) {
  core::MarkerTrajectories take({"M"}, frames, rate_hz);
  for (int f = 0; f < frames; ++f) {
    core::MarkerSample& sample = take.At(f, 0);
    sample.p_in_world = {x_of_time(f / rate_hz), 0.0, 0.0};
    sample.residual_m = 0.0002;
    sample.state = core::SampleState::kMeasured;
  }
  return take;
}

TrajectoryFilterOptions Cutoff(double hz) {
  TrajectoryFilterOptions options;
  options.cutoff_hz = hz;
  return options;
}

// Amplitude of a sine of `frequency_hz` after filtering, measured on the
// middle half of a 10 s take (away from its ends).
double Gain(double frequency_hz, double cutoff_hz) {
  const auto sine = [frequency_hz](double t) { return 0.01 * std::sin(2.0 * std::numbers::pi * frequency_hz * t); };
  core::MarkerTrajectories take = MakeTake(sine, 1200);
  LowPassFilterTrajectories(take, Cutoff(cutoff_hz));
  double sum_filtered_times_sine = 0.0;
  double sum_sine_squared = 0.0;
  double sum_filtered_times_cosine = 0.0;
  for (int f = 300; f < 900; ++f) {
    const double phase = 2.0 * std::numbers::pi * frequency_hz * f / kRateHz;
    sum_filtered_times_sine += take.At(f, 0).p_in_world.x() * std::sin(phase);
    sum_filtered_times_cosine += take.At(f, 0).p_in_world.x() * std::cos(phase);
    sum_sine_squared += 0.01 * std::sin(phase) * std::sin(phase);
  }
  // A zero-phase filter leaves no cosine (lag) component.
  EXPECT_LT(std::abs(sum_filtered_times_cosine), 1e-3 * std::abs(sum_filtered_times_sine) + 1e-12)
      << frequency_hz << " Hz";
  return sum_filtered_times_sine / sum_sine_squared;
}

TEST(TrajectoryFilterTest, PassesMotionKeepsTheCutoffAtMinus3DbAndStopsNoise) {
  const double slow = Gain(1.0, 10.0);
  const double at_cutoff = Gain(10.0, 10.0);
  const double fast = Gain(30.0, 10.0);
  std::printf("gain at 1 Hz %.6f, at the 10 Hz cut-off %.4f, at 30 Hz %.5f\n", slow, at_cutoff, fast);
  EXPECT_NEAR(slow, 1.0, 1e-3);
  EXPECT_NEAR(at_cutoff, std::sqrt(0.5), 0.02);
  EXPECT_LT(fast, 0.03);
}

TEST(TrajectoryFilterTest, ConstantsAndLinesComeOutUnchangedWithoutLag) {
  core::MarkerTrajectories constant = MakeTake([](double) { return 0.25; }, 50);
  LowPassFilterTrajectories(constant, Cutoff(6.0));
  core::MarkerTrajectories line = MakeTake([](double t) { return 0.3 + 1.5 * t; }, 600);
  LowPassFilterTrajectories(line, Cutoff(6.0));
  for (int f = 0; f < 50; ++f) EXPECT_NEAR(constant.At(f, 0).p_in_world.x(), 0.25, 1e-12) << f;
  for (int f = 0; f < 600; ++f) EXPECT_NEAR(line.At(f, 0).p_in_world.x(), 0.3 + 1.5 * f / kRateHz, 1e-7) << f;
}

TEST(TrajectoryFilterTest, ReducesWhiteNoiseAsItsBandwidthSays) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.001);
  core::MarkerTrajectories take = MakeTake([&](double) { return noise(random); }, 6000);
  LowPassFilterTrajectories(take, Cutoff(10.0));
  double sum_squared = 0.0;
  for (int f = 0; f < 6000; ++f) sum_squared += take.At(f, 0).p_in_world.squaredNorm();
  const double rms_m = std::sqrt(sum_squared / 6000.0);
  // The noise's power is spread evenly up to 60 Hz; about 10/60 of it lies
  // under the cut-off: 1 mm becomes about 0.4 mm.
  std::printf("1 mm of white noise at 120 Hz, filtered at 10 Hz: %.3f mm RMS\n", rms_m * 1e3);
  EXPECT_GT(rms_m, 0.0003);
  EXPECT_LT(rms_m, 0.00045);
}

TEST(TrajectoryFilterTest, GapsSplitRunsAndShortRunsStayAsMeasured) {
  // 0.1 m for 40 frames, a gap, 0.9 m for 40 frames, a gap, 3 samples.
  core::MarkerTrajectories take = MakeTake([](double t) { return t < 0.5 ? 0.1 : 0.9; }, 100);
  for (int f = 40; f < 60; ++f) take.At(f, 0).state = core::SampleState::kMissing;
  for (int f = 90; f < 97; ++f) take.At(f, 0).state = core::SampleState::kMissing;
  take.At(97, 0).p_in_world.x() = 0.5;
  take.At(99, 0).p_in_world.x() = 0.7;
  const TrajectoryFilterReport report = LowPassFilterTrajectories(take, Cutoff(6.0));
  EXPECT_EQ(report.runs_filtered, 2);
  EXPECT_EQ(report.runs_too_short, 1);
  EXPECT_EQ(report.samples_filtered, 70);
  for (int f = 0; f < 40; ++f) EXPECT_NEAR(take.At(f, 0).p_in_world.x(), 0.1, 1e-12) << f;
  for (int f = 60; f < 90; ++f) EXPECT_NEAR(take.At(f, 0).p_in_world.x(), 0.9, 1e-12) << f;
  EXPECT_EQ(take.At(97, 0).p_in_world.x(), 0.5);
  EXPECT_EQ(take.At(99, 0).p_in_world.x(), 0.7);
  EXPECT_EQ(take.At(50, 0).state, core::SampleState::kMissing);
  EXPECT_EQ(take.At(10, 0).state, core::SampleState::kMeasured);
  EXPECT_EQ(take.At(10, 0).residual_m, 0.0002);
}

TEST(TrajectoryFilterTest, OffLeavesTheTakeAsItIs) {
  core::MarkerTrajectories take = MakeTake([](double t) { return std::sin(40.0 * t); }, 100);
  const core::MarkerTrajectories before = take;
  const TrajectoryFilterReport report = LowPassFilterTrajectories(take, Cutoff(0.0));
  EXPECT_EQ(report.runs_filtered, 0);
  for (int f = 0; f < 100; ++f) EXPECT_EQ(take.At(f, 0).p_in_world, before.At(f, 0).p_in_world);
}

TEST(TrajectoryFilterTest, RejectsCutoffsItCannotRealise) {
  core::MarkerTrajectories take = MakeTake([](double) { return 0.0; }, 10);
  for (const double hz : {-1.0, std::nan(""), std::numeric_limits<double>::infinity(), 50.0}) {
    try {
      LowPassFilterTrajectories(take, Cutoff(hz));
      ADD_FAILURE() << hz << " Hz was accepted";
    } catch (const core::Error& error) {
      EXPECT_NE(std::string(error.what()).find("cut-off"), std::string::npos) << error.what();
    }
  }
  EXPECT_NO_THROW(LowPassFilterTrajectories(take, Cutoff(48.0)));
  TrajectoryFilterOptions short_runs = Cutoff(6.0);
  short_runs.min_run_samples = 1;
  EXPECT_THROW(short_runs.Check(kRateHz), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate

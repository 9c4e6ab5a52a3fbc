#include "opticap/triangulate/gap_filling.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

constexpr double kRateHz = 120.0;

using Motion = std::function<Eigen::Vector3d(double t)>;

// A take of the given motions, every sample measured (residual 0.2 mm,
// cameras 0–2), with `noise_m` of Gaussian noise per axis.
core::MarkerTrajectories MakeTake(const std::vector<Motion>& motions, int frames, double noise_m = 0.0,
                                  std::uint32_t seed = 1) {
  std::vector<std::string> names;
  for (std::size_t m = 0; m < motions.size(); ++m) names.push_back(std::to_string(m));
  core::MarkerTrajectories take(names, frames, kRateHz);
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int f = 0; f < frames; ++f) {
    for (int m = 0; m < static_cast<int>(motions.size()); ++m) {
      core::MarkerSample& sample = take.At(f, m);
      sample.p_in_world = motions[static_cast<std::size_t>(m)](f / kRateHz);
      if (noise_m > 0.0) sample.p_in_world += noise_m * Eigen::Vector3d(noise(random), noise(random), noise(random));
      sample.residual_m = 0.0002;
      sample.camera_mask = 0x7;
      sample.state = core::SampleState::kMeasured;
    }
  }
  return take;
}

void Remove(core::MarkerTrajectories& take, int marker, int first, int last) {
  for (int f = first; f <= last; ++f) take.At(f, marker) = core::MarkerSample{};
}

// Walk-like smooth motions: forward at 1–3 m/s, plus per axis two
// sinusoids of up to 5 cm at 0.5–2 Hz (a marker swinging with a limb,
// bobbing with the pelvis).
std::vector<Motion> WalkLikeMotions(int count, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Motion> motions;
  for (int m = 0; m < count; ++m) {
    const double speed = 1.0 + 2.0 * unit(random);
    const double heading = 2.0 * std::numbers::pi * unit(random);
    Eigen::Matrix<double, 3, 2> amplitude, omega, phase;
    for (int i = 0; i < 6; ++i) {
      amplitude(i) = 0.05 * unit(random);
      omega(i) = 2.0 * std::numbers::pi * (0.5 + 1.5 * unit(random));
      phase(i) = 2.0 * std::numbers::pi * unit(random);
    }
    motions.push_back([=](double t) {
      Eigen::Vector3d p(speed * t * std::cos(heading), speed * t * std::sin(heading), 1.0);
      for (int axis = 0; axis < 3; ++axis) {
        for (int k = 0; k < 2; ++k) p[axis] += amplitude(axis, k) * std::sin(omega(axis, k) * t + phase(axis, k));
      }
      return p;
    });
  }
  return motions;
}

struct FillErrors {
  double rms_m = 0.0;
  double max_m = 0.0;
  double linear_rms_m = 0.0;  // of straight-line interpolation over the same gaps
};

// Spline-fills gaps of `length` frames cut at many places of walk-like
// motions, against the truth.
FillErrors SplineErrors(int length, double noise_m) {
  constexpr int kMarkers = 12;
  constexpr int kFrames = 360;
  const std::vector<Motion> motions = WalkLikeMotions(kMarkers, 3);
  core::MarkerTrajectories take = MakeTake(motions, kFrames, noise_m, 5);
  const core::MarkerTrajectories measured = take;
  // Gaps every 30 frames, staggered per marker.
  for (int m = 0; m < kMarkers; ++m) {
    for (int first = 10 + 2 * m; first + length < kFrames - 10; first += 30) Remove(take, m, first, first + length - 1);
  }
  const core::MarkerTrajectories with_gaps = take;
  GapFillOptions options;
  options.method = GapFillMethod::kSpline;
  const GapFillReport report = FillGaps(take, {}, options);
  EXPECT_EQ(report.gaps_filled_spline, report.gaps_found);
  FillErrors errors;
  double sum2 = 0.0;
  double linear_sum2 = 0.0;
  int count = 0;
  for (int m = 0; m < kMarkers; ++m) {
    for (int f = 0; f < kFrames; ++f) {
      if (with_gaps.At(f, m).Present()) continue;
      EXPECT_EQ(take.At(f, m).state, core::SampleState::kFilled);
      const Eigen::Vector3d truth = motions[static_cast<std::size_t>(m)](f / kRateHz);
      const double error_m = (take.At(f, m).p_in_world - truth).norm();
      errors.max_m = std::max(errors.max_m, error_m);
      sum2 += error_m * error_m;
      int before = f;
      while (!with_gaps.At(before, m).Present()) --before;
      int after = f;
      while (!with_gaps.At(after, m).Present()) ++after;
      const double w = static_cast<double>(f - before) / (after - before);
      const Eigen::Vector3d linear =
          (1.0 - w) * measured.At(before, m).p_in_world + w * measured.At(after, m).p_in_world;
      linear_sum2 += (linear - truth).squaredNorm();
      ++count;
    }
  }
  errors.rms_m = std::sqrt(sum2 / count);
  errors.linear_rms_m = std::sqrt(linear_sum2 / count);
  return errors;
}

TEST(FillGaps, SplineIsAccurateOnWalkLikeMotion) {
  for (double noise_m : {0.0, 0.0003}) {
    for (int length : {1, 2, 4, 6, 8, 10}) {
      const FillErrors errors = SplineErrors(length, noise_m);
      std::printf("noise %.1f mm, gap %2d frames: spline RMS %.3f mm, max %.3f mm (straight line RMS %.3f mm)\n",
                  noise_m * 1e3, length, errors.rms_m * 1e3, errors.max_m * 1e3, errors.linear_rms_m * 1e3);
      EXPECT_LT(errors.max_m, noise_m > 0.0 ? 0.0025 : 0.0005) << "gap " << length;
      EXPECT_LT(errors.rms_m, noise_m > 0.0 ? 0.001 : 0.0002) << "gap " << length;
      // A curve, not a line: far better than straight-line interpolation
      // (once the gap is long enough for the bend to show through the noise).
      if (noise_m == 0.0) {
        EXPECT_LT(errors.rms_m, 0.1 * errors.linear_rms_m) << "gap " << length;
      } else if (length >= 4) {
        EXPECT_LT(errors.rms_m, 0.7 * errors.linear_rms_m) << "gap " << length;
      }
    }
  }
}

// Five markers on a rigid body that tumbles and travels; a sixth elsewhere.
std::vector<Motion> RigidClusterMotions() {
  const std::vector<Eigen::Vector3d> offsets = {{0.05, 0.0, 0.0}, {-0.03, 0.04, 0.01}, {0.0, -0.05, 0.02},
                                                {0.01, 0.02, -0.06}, {-0.04, -0.02, 0.03}};
  std::vector<Motion> motions;
  for (const Eigen::Vector3d& offset : offsets) {
    motions.push_back([offset](double t) {
      const Eigen::Matrix3d world_from_body =
          (Eigen::AngleAxisd(2.0 * t + 0.5 * std::sin(5.0 * t), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(1.3 * std::sin(3.0 * t), Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(0.7 * t, Eigen::Vector3d::UnitY()))
              .toRotationMatrix();
      const Eigen::Vector3d body_in_world(2.0 * t, 0.3 * std::sin(4.0 * t), 1.0 + 0.1 * std::cos(7.0 * t));
      return Eigen::Vector3d(body_in_world + world_from_body * offset);
    });
  }
  motions.push_back([](double t) { return Eigen::Vector3d(1.5 * t, 1.0, 0.2); });
  return motions;
}

TEST(FillGaps, RigidFillIsExactOnARigidCluster) {
  const std::vector<Motion> motions = RigidClusterMotions();
  core::MarkerTrajectories take = MakeTake(motions, 120);
  Remove(take, 0, 20, 29);  // 10 frames, all four partners present
  Remove(take, 1, 50, 55);
  Remove(take, 2, 53, 60);  // overlaps marker 1's gap: 3 partners are left for each
  Remove(take, 3, 70, 72);
  Remove(take, 4, 69, 69);  // a partner missing at marker 3's frame before
  const std::vector<std::vector<int>> groups = {{0, 1, 2, 3, 4}};
  for (GapFillMethod method : {GapFillMethod::kRigid, GapFillMethod::kAuto}) {
    core::MarkerTrajectories filled = take;
    GapFillOptions options;
    options.method = method;
    const GapFillReport report = FillGaps(filled, groups, options);
    EXPECT_EQ(report.gaps_found, 5);
    EXPECT_EQ(report.gaps_filled_rigid, 5);
    EXPECT_EQ(report.gaps_filled_spline, 0);
    EXPECT_EQ(report.samples_filled, 10 + 6 + 8 + 3 + 1);
    double max_error_m = 0.0;
    for (int f = 0; f < take.FrameCount(); ++f) {
      for (int m = 0; m < 5; ++m) {
        if (take.At(f, m).Present()) continue;
        const Eigen::Vector3d truth = motions[static_cast<std::size_t>(m)](f / kRateHz);
        max_error_m = std::max(max_error_m, (filled.At(f, m).p_in_world - truth).norm());
      }
    }
    std::printf("rigid fill: max error %.2e m over %lld samples\n", max_error_m,
                static_cast<long long>(report.samples_filled));
    EXPECT_LT(max_error_m, 1e-9);
  }
}

TEST(FillGaps, FallsBackToSplineWithoutThreeRigidPartners) {
  const std::vector<Motion> motions = RigidClusterMotions();
  core::MarkerTrajectories take = MakeTake(motions, 120);
  Remove(take, 0, 40, 45);
  Remove(take, 1, 38, 47);
  Remove(take, 2, 43, 43);  // at frame 43 only markers 3 and 4 are left
  const std::vector<std::vector<int>> groups = {{0, 1, 2, 3, 4}};
  GapFillOptions options;
  options.method = GapFillMethod::kRigid;
  core::MarkerTrajectories rigid_only = take;
  GapFillReport report = FillGaps(rigid_only, groups, options);
  EXPECT_EQ(report.gaps_found, 3);
  EXPECT_EQ(report.gaps_filled_rigid, 0);  // each gap covers frame 43
  EXPECT_EQ(report.gaps_unfilled, 3);
  EXPECT_EQ(rigid_only.At(43, 0).state, core::SampleState::kMissing);

  options.method = GapFillMethod::kAuto;
  report = FillGaps(take, groups, options);
  EXPECT_EQ(report.gaps_filled_spline, 3);
  EXPECT_EQ(take.At(43, 0).state, core::SampleState::kFilled);
}

TEST(FillGaps, FlagsFilledSamplesAndNeverChangesMeasuredOnes) {
  const std::vector<Motion> motions = WalkLikeMotions(3, 9);
  core::MarkerTrajectories take = MakeTake(motions, 100, 0.0003);
  Remove(take, 0, 30, 34);
  Remove(take, 1, 31, 31);
  Remove(take, 1, 33, 40);  // two gaps one measured sample apart
  const core::MarkerTrajectories before = take;
  const GapFillReport report = FillGaps(take, {}, GapFillOptions{});
  EXPECT_EQ(report.gaps_found, 3);
  EXPECT_EQ(report.samples_filled, 5 + 1 + 8);
  for (int f = 0; f < take.FrameCount(); ++f) {
    for (int m = 0; m < take.MarkerCount(); ++m) {
      const core::MarkerSample& was = before.At(f, m);
      const core::MarkerSample& is = take.At(f, m);
      if (was.Present()) {
        EXPECT_EQ(is.state, was.state);
        EXPECT_EQ(is.p_in_world, was.p_in_world);
        EXPECT_EQ(is.residual_m, was.residual_m);
        EXPECT_EQ(is.camera_mask, was.camera_mask);
      } else {
        EXPECT_EQ(is.state, core::SampleState::kFilled);
        EXPECT_EQ(is.residual_m, 0.0);
        EXPECT_EQ(is.camera_mask, 0u);
        EXPECT_LT((is.p_in_world - motions[static_cast<std::size_t>(m)](f / kRateHz)).norm(), 0.005);
      }
    }
  }
}

TEST(FillGaps, LeavesEndGapsAndRespectsTheMaximumGap) {
  const std::vector<Motion> motions = WalkLikeMotions(4, 2);
  core::MarkerTrajectories take = MakeTake(motions, 100);
  Remove(take, 0, 0, 4);    // start of the take
  Remove(take, 0, 95, 99);  // end of the take
  Remove(take, 1, 20, 29);  // 10 frames: filled
  Remove(take, 2, 20, 30);  // 11 frames: too long
  Remove(take, 3, 0, 99);   // never seen

  core::MarkerTrajectories filled = take;
  GapFillReport report = FillGaps(filled, {}, GapFillOptions{});
  EXPECT_EQ(report.end_gaps, 3);
  EXPECT_EQ(report.gaps_found, 2);
  EXPECT_EQ(report.gaps_filled_spline, 1);
  EXPECT_EQ(report.gaps_unfilled, 1);
  EXPECT_EQ(report.longest_gap_frames, 11);
  EXPECT_EQ(report.samples_filled, 10);
  for (int f = 0; f < 5; ++f) EXPECT_EQ(filled.At(f, 0).state, core::SampleState::kMissing);
  for (int f = 95; f < 100; ++f) EXPECT_EQ(filled.At(f, 0).state, core::SampleState::kMissing);
  for (int f = 20; f <= 30; ++f) EXPECT_EQ(filled.At(f, 2).state, core::SampleState::kMissing);
  EXPECT_EQ(filled.At(29, 1).state, core::SampleState::kFilled);
  EXPECT_EQ(filled.MissingCount(), take.MissingCount() - 10);

  GapFillOptions longer;
  longer.max_gap_frames = 11;
  filled = take;
  EXPECT_EQ(FillGaps(filled, {}, longer).samples_filled, 21);

  GapFillOptions off;
  off.max_gap_frames = 0;
  filled = take;
  report = FillGaps(filled, {}, off);
  EXPECT_EQ(report.samples_filled, 0);
  EXPECT_EQ(report.gaps_unfilled, 2);
  EXPECT_EQ(filled.MissingCount(), take.MissingCount());
}

TEST(FillGaps, RejectsBadGroupsAndOptions) {
  core::MarkerTrajectories take = MakeTake(WalkLikeMotions(2, 1), 20);
  const std::vector<std::vector<int>> groups = {{0, 1, 2}};
  EXPECT_THROW(FillGaps(take, groups, GapFillOptions{}), core::Error);
  GapFillOptions options;
  options.max_gap_frames = -1;
  EXPECT_THROW(options.Check(), core::Error);
  options = GapFillOptions{};
  options.spline_context_samples = 0;
  EXPECT_THROW(FillGaps(take, {}, options), core::Error);
  options = GapFillOptions{};
  options.method = static_cast<GapFillMethod>(7);
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate

#include "opticap/triangulate/take_reconstruction.h"

#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

constexpr int kFrames = 30;
constexpr int kMarkers = 12;

struct TestTake {
  core::Rig rig;
  std::vector<std::vector<Eigen::Vector3d>> points_in_world;  // [frame][marker]
  std::vector<std::vector<core::CameraFrame>> frames;        // [frame][camera]
};

// Markers well apart moving together along x at 0.6 m/s, seen by a ring
// of 8 cameras with 0.05 px of noise.
TestTake MakeTake() {
  TestTake take;
  take.rig = testing::MakeRingRig();
  take.rig.frame_rate_hz = 120.0;
  const std::vector<Eigen::Vector3d> start_in_world = testing::RandomPoints(
      kMarkers, Eigen::Vector3d(-0.2, 0.0, 1.25), Eigen::Vector3d(0.6, 0.6, 0.6), 0.1, 5);
  for (int f = 0; f < kFrames; ++f) {
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3d& p : start_in_world) points.push_back(p + Eigen::Vector3d(0.6 * f / 120.0, 0.0, 0.0));
    take.frames.push_back(testing::ProjectPoints(take.rig, points, 0.05, 100 + f, f).frames);
    take.points_in_world.push_back(std::move(points));
  }
  return take;
}

TakeReconstruction Reconstruct(const TestTake& take, FrameCorrespondence correspondence) {
  TakeReconstructionOptions options;
  options.correspondence = correspondence;
  TakeReconstructor reconstructor(take.rig, options);
  for (const std::vector<core::CameraFrame>& frames : take.frames) reconstructor.AddFrame(frames);
  return reconstructor.Finish(nullptr);
}

// Each column follows one marker over the whole take.
void ExpectOneColumnPerMarker(const TestTake& take, const TakeReconstruction& result) {
  ASSERT_EQ(result.take.MarkerCount(), kMarkers);
  ASSERT_EQ(result.take.FrameCount(), kFrames);
  EXPECT_EQ(result.report.measured_samples, kMarkers * kFrames);
  std::vector<bool> taken(kMarkers, false);
  for (int column = 0; column < kMarkers; ++column) {
    const Eigen::Vector3d first = result.take.At(0, column).p_in_world;
    int marker = 0;
    for (int m = 1; m < kMarkers; ++m) {
      if ((take.points_in_world[0][m] - first).norm() < (take.points_in_world[0][marker] - first).norm()) marker = m;
    }
    EXPECT_FALSE(taken[marker]) << "column " << column;
    taken[marker] = true;
    for (int f = 0; f < kFrames; ++f) {
      EXPECT_LT((result.take.At(f, column).p_in_world - take.points_in_world[f][marker]).norm(), 1e-3)
          << "column " << column << " frame " << f;
    }
  }
}

TEST(TakeReconstruction, GuidedCorrespondenceContinuesTheTracksPredictions) {
  const TestTake take = MakeTake();
  const TakeReconstruction result = Reconstruct(take, FrameCorrespondence::kGuided);
  ExpectOneColumnPerMarker(take, result);
  // From the third frame on, the tracker predicts every marker.
  EXPECT_GE(result.report.frame_stats.predicted_points, kMarkers * (kFrames - 2));
}

TEST(TakeReconstruction, BruteForceCorrespondenceFindsTheSameTracksWithoutPredictions) {
  const TestTake take = MakeTake();
  const TakeReconstruction result = Reconstruct(take, FrameCorrespondence::kBruteForce);
  ExpectOneColumnPerMarker(take, result);
  EXPECT_EQ(result.report.frame_stats.predicted_points, 0);
  EXPECT_EQ(result.report.frame_stats.new_points, kMarkers * kFrames);
}

}  // namespace
}  // namespace opticap::triangulate

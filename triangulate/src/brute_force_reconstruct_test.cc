#include "opticap/triangulate/brute_force_reconstruct.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/triangulate/reconstruct_frame.h"
#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

// Both reconstructions find the same points from the same blobs, within
// max_difference_m.
void ExpectSamePoints(const FramePoints& fast, const FramePoints& brute, double max_difference_m) {
  ASSERT_EQ(fast.points.size(), brute.points.size());
  for (const FramePoint& point : fast.points) {
    const auto same = std::find_if(brute.points.begin(), brute.points.end(),
                                   [&point](const FramePoint& other) { return other.blobs == point.blobs; });
    ASSERT_NE(same, brute.points.end()) << "no brute-force point with the blobs of " << point.p_in_world.transpose();
    EXPECT_LT((same->p_in_world - point.p_in_world).norm(), max_difference_m);
    EXPECT_NEAR(same->residual_m, point.residual_m, 1e-9);
    EXPECT_EQ(same->camera_mask, point.camera_mask);
  }
  EXPECT_EQ(fast.stats.unused_centroids, brute.stats.unused_centroids);
}

TEST(BruteForceReconstructFrame, AgreesWithReconstructFrame) {
  const core::Rig rig = testing::MakeRingRig();
  const PreparedRig prepared(rig);
  const TriangulationOptions options;
  for (const double noise_px : {0.0, 0.05}) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const std::vector<Eigen::Vector3d> truth = testing::RandomPoints(41, {0, 0, 1}, {1, 1, 1}, 0.05, seed);
      testing::ProjectedFrame scene = testing::ProjectPoints(rig, truth, noise_px, seed + 10);
      const FramePoints fast = ReconstructFrame(prepared, scene.frames, {}, options);
      const FramePoints brute = BruteForceReconstructFrame(prepared, scene.frames, options);
      EXPECT_GE(brute.points.size(), 30u);
      ExpectSamePoints(fast, brute, 1e-6);
    }
  }
}

TEST(BruteForceReconstructFrame, AgreesWithReconstructFrameOnASmallRigWithDroppedCamera) {
  testing::RingRigOptions ring;
  ring.camera_count = 4;
  const core::Rig rig = testing::MakeRingRig(ring);
  const PreparedRig prepared(rig);
  const std::vector<Eigen::Vector3d> truth = testing::RandomPoints(20, {0, 0, 1}, {0.8, 0.8, 0.8}, 0.05, 4);
  testing::ProjectedFrame scene = testing::ProjectPoints(rig, truth, 0.03, 5);
  scene.frames[1].dropped = true;
  const FramePoints fast = ReconstructFrame(prepared, scene.frames, {}, TriangulationOptions{});
  const FramePoints brute = BruteForceReconstructFrame(prepared, scene.frames, TriangulationOptions{});
  EXPECT_EQ(brute.stats.dropped_cameras, 1);
  EXPECT_FALSE(brute.points.empty());
  ExpectSamePoints(fast, brute, 1e-6);
}

}  // namespace
}  // namespace opticap::triangulate

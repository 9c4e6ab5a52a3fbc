// TakeReconstructor on bad input: NaN and infinite centroids, empty and
// dropped frames, frames that do not fit the rig.

#include <bit>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/triangulate/take_reconstruction.h"
#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

constexpr int kFrames = 30;
constexpr int kMarkers = 6;
constexpr double kRateHz = 120.0;

// Marker k at frame f: spread around the volume centre, drifting at
// 0.4 m/s along y.
Eigen::Vector3d MarkerInWorld(int marker, int frame) {
  return {-0.5 + 0.2 * marker, -0.3 + 0.4 * frame / kRateHz, 0.9 + 0.1 * (marker % 3)};
}

// The exact projections of the markers into every camera of the ring rig,
// [frame][camera].
std::vector<std::vector<core::CameraFrame>> SceneFrames(const core::Rig& rig) {
  std::vector<std::vector<core::CameraFrame>> frames;
  for (int frame = 0; frame < kFrames; ++frame) {
    std::vector<Eigen::Vector3d> points;
    for (int marker = 0; marker < kMarkers; ++marker) points.push_back(MarkerInWorld(marker, frame));
    frames.push_back(testing::ProjectPoints(rig, points, 0.0, 1, frame).frames);
  }
  return frames;
}

TakeReconstruction ReconstructAll(const core::Rig& rig, const std::vector<std::vector<core::CameraFrame>>& frames) {
  TakeReconstructor reconstructor(rig, {});
  for (const std::vector<core::CameraFrame>& frame : frames) reconstructor.AddFrame(frame);
  return reconstructor.Finish(nullptr);
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Same columns, same samples, positions and residuals to the bit.
::testing::AssertionResult SameTake(const core::MarkerTrajectories& a, const core::MarkerTrajectories& b) {
  if (a.Names() != b.Names() || a.FrameCount() != b.FrameCount()) {
    return ::testing::AssertionFailure() << "columns or frame counts differ";
  }
  for (int frame = 0; frame < a.FrameCount(); ++frame) {
    for (int marker = 0; marker < a.MarkerCount(); ++marker) {
      const core::MarkerSample& p = a.At(frame, marker);
      const core::MarkerSample& q = b.At(frame, marker);
      if (p.state != q.state || p.camera_mask != q.camera_mask || !SameBits(p.residual_m, q.residual_m) ||
          !SameBits(p.p_in_world.x(), q.p_in_world.x()) || !SameBits(p.p_in_world.y(), q.p_in_world.y()) ||
          !SameBits(p.p_in_world.z(), q.p_in_world.z())) {
        return ::testing::AssertionFailure() << "frame " << frame << ", column " << marker << " differs";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// NaN and infinite centroids given to AddFrame are skipped before
// correspondence: the take is the clean one to the bit, they are counted,
// and the report warns about them.
TEST(TakeReconstructionBadInput, NonFiniteCentroidsAreSkippedCountedAndNeverTriangulated) {
  const core::Rig rig = testing::MakeRingRig();
  const std::vector<std::vector<core::CameraFrame>> clean = SceneFrames(rig);
  std::vector<std::vector<core::CameraFrame>> dirty = clean;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  int inserted = 0;
  for (int frame = 0; frame < kFrames; frame += 3) {
    for (core::CameraFrame& camera_frame : dirty[static_cast<std::size_t>(frame)]) {
      for (const Eigen::Vector2d& bad : {Eigen::Vector2d(nan, 300.0), Eigen::Vector2d(640.0, inf),
                                         Eigen::Vector2d(-inf, -inf), Eigen::Vector2d(nan, nan)}) {
        core::Centroid centroid;
        centroid.position_px = bad;
        // First and last, so that the indices of the good ones move.
        camera_frame.centroids.insert(camera_frame.centroids.begin(), centroid);
        camera_frame.centroids.push_back(centroid);
        inserted += 2;
      }
    }
  }
  ASSERT_EQ(inserted, 10 * 8 * 8);

  const TakeReconstruction expected = ReconstructAll(rig, clean);
  const TakeReconstruction result = ReconstructAll(rig, dirty);
  ASSERT_EQ(expected.report.measured_samples, kFrames * kMarkers);
  EXPECT_TRUE(SameTake(result.take, expected.take));
  const FrameReconstructionStats& stats = result.report.frame_stats;
  EXPECT_EQ(stats.non_finite_centroids, inserted);
  EXPECT_EQ(stats.outside_image_centroids, 0);
  EXPECT_EQ(stats.unused_centroids, expected.report.frame_stats.unused_centroids);
  EXPECT_EQ(stats.new_points + stats.predicted_points,
            expected.report.frame_stats.new_points + expected.report.frame_stats.predicted_points);
  EXPECT_EQ(result.report.tracking.tracks_kept, expected.report.tracking.tracks_kept);
  EXPECT_TRUE(expected.report.warnings.empty());
  ASSERT_EQ(result.report.warnings.size(), 1u);
  EXPECT_EQ(result.report.warnings[0],
            std::to_string(inserted) + " centroids with a position that is not finite were skipped");
}

// A frame in which no camera saw anything, and one camera's dropped frame,
// cost only themselves: the tracks run through, the gap is filled.
TEST(TakeReconstructionBadInput, EmptyAndDroppedFramesCostOnlyThemselves) {
  const core::Rig rig = testing::MakeRingRig();
  std::vector<std::vector<core::CameraFrame>> frames = SceneFrames(rig);
  for (core::CameraFrame& camera_frame : frames[12]) camera_frame.centroids.clear();
  frames[20][5].dropped = true;
  frames[20][5].centroids.clear();
  const TakeReconstruction result = ReconstructAll(rig, frames);
  EXPECT_EQ(result.report.frames, kFrames);
  EXPECT_EQ(result.report.frame_stats.dropped_cameras, 1);
  EXPECT_EQ(result.report.markers, kMarkers);
  EXPECT_EQ(result.report.measured_samples, (kFrames - 1) * kMarkers);
  EXPECT_EQ(result.report.filled_samples, kMarkers);
  EXPECT_EQ(result.report.missing_samples, 0);
}

TEST(TakeReconstructionBadInput, FramesThatDoNotFitTheRigAreAnError) {
  const core::Rig rig = testing::MakeRingRig();
  const std::vector<std::vector<core::CameraFrame>> frames = SceneFrames(rig);
  TakeReconstructor reconstructor(rig, {});
  std::vector<core::CameraFrame> short_frame = frames[0];
  short_frame.pop_back();
  EXPECT_THROW(reconstructor.AddFrame(short_frame), core::Error);
  reconstructor.AddFrame(frames[1]);
  EXPECT_THROW(reconstructor.AddFrame(frames[1]), core::Error);  // not after the previous frame
  EXPECT_THROW(reconstructor.AddFrame(frames[0]), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate

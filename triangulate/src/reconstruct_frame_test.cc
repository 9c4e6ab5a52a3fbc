#include "opticap/triangulate/reconstruct_frame.h"

#include <bit>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

using testing::ProjectedFrame;

// The true point all of a reconstructed point's blobs come from; -1 when
// they come from different points or from extra blobs.
int TruthOf(const FramePoint& point, const ProjectedFrame& scene) {
  int truth = -2;
  for (const BlobRef& blob : point.blobs) {
    const auto& of_camera = scene.point_of_centroid[static_cast<std::size_t>(blob.camera)];
    const int p = of_camera[static_cast<std::size_t>(blob.centroid)];
    if (truth == -2) truth = p;
    if (p != truth) return -1;
  }
  return truth;
}

void AddGhosts(ProjectedFrame& scene, int per_camera, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> x(5.0, 1275.0), y(5.0, 1019.0);
  for (std::size_t c = 0; c < scene.frames.size(); ++c) {
    for (int g = 0; g < per_camera; ++g) {
      core::Centroid ghost;
      ghost.position_px = {x(random), y(random)};
      scene.frames[c].centroids.push_back(ghost);
      scene.point_of_centroid[c].push_back(-1);
    }
  }
}

class ReconstructFrameTest : public ::testing::Test {
 protected:
  core::Rig rig_ = testing::MakeRingRig();
  PreparedRig prepared_{rig_};
  TriangulationOptions options_;

  std::vector<Eigen::Vector3d> Volume(int count, std::uint32_t seed) const {
    return testing::RandomPoints(count, {0.0, 0.0, 1.0}, {1.0, 1.0, 1.0}, 0.05, seed);
  }
  int SeenThrice(const std::vector<Eigen::Vector3d>& points) const {
    int count = 0;
    for (const Eigen::Vector3d& p : points) count += testing::ViewCount(rig_, p) >= 3 ? 1 : 0;
    return count;
  }
  // Every point comes from one true point, each true point at most once;
  // returns the largest error.
  double CheckAgainstTruth(const FramePoints& result, const ProjectedFrame& scene,
                           const std::vector<Eigen::Vector3d>& truth) const {
    std::set<int> seen;
    double worst = 0.0;
    for (const FramePoint& point : result.points) {
      const int t = TruthOf(point, scene);
      EXPECT_GE(t, 0) << "a point made of blobs of different markers or of ghosts";
      if (t < 0) continue;
      EXPECT_TRUE(seen.insert(t).second) << "marker " << t << " reconstructed twice";
      worst = std::max(worst, (point.p_in_world - truth[static_cast<std::size_t>(t)]).norm());
    }
    return worst;
  }
};

TEST_F(ReconstructFrameTest, ExactProjectionsGiveEveryMarkerSeenThriceWithinANanometre) {
  const std::vector<Eigen::Vector3d> truth = Volume(41, 5);
  const ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  EXPECT_EQ(static_cast<int>(result.points.size()), SeenThrice(truth));
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-9);
  for (const FramePoint& point : result.points) {
    EXPECT_LT(point.residual_m, 1e-9);
    EXPECT_LT(point.reprojection_rms_px, 1e-6);
    EXPECT_EQ(point.prediction, -1);
    EXPECT_EQ(std::popcount(point.camera_mask), static_cast<int>(point.blobs.size()));
    EXPECT_EQ(static_cast<int>(point.blobs.size()), testing::ViewCount(rig_, point.p_in_world));
  }
  EXPECT_EQ(result.stats.new_points, static_cast<int>(result.points.size()));
}

TEST_F(ReconstructFrameTest, NoiseOfFiveHundredthsOfAPixelGivesAnRmsErrorBelowThreeTenthsOfAMillimetre) {
  double sum2 = 0.0;
  int count = 0, expected = 0;
  for (std::uint32_t frame = 0; frame < 5; ++frame) {
    const std::vector<Eigen::Vector3d> truth = Volume(41, 100 + frame);
    const ProjectedFrame scene = testing::ProjectPoints(rig_, truth, 0.05, 200 + frame);
    const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
    CheckAgainstTruth(result, scene, truth);
    expected += SeenThrice(truth);
    for (const FramePoint& point : result.points) {
      const int t = TruthOf(point, scene);
      if (t < 0) continue;
      sum2 += (point.p_in_world - truth[static_cast<std::size_t>(t)]).squaredNorm();
      ++count;
    }
  }
  EXPECT_EQ(count, expected);
  const double rms_m = std::sqrt(sum2 / count);
  std::cout << "3D RMS error with 0.05 px noise: " << rms_m * 1e3 << " mm over " << count << " points\n";
  EXPECT_LT(rms_m, 0.3e-3);
}

TEST_F(ReconstructFrameTest, TwoCamerasMakeAPointOnlyWithAPrediction) {
  const std::vector<Eigen::Vector3d> truth = {{0.2, -0.1, 1.1}};
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  for (std::size_t c = 2; c < scene.frames.size(); ++c) scene.frames[c].centroids.clear();
  ASSERT_EQ(scene.frames[0].centroids.size(), 1u);
  ASSERT_EQ(scene.frames[1].centroids.size(), 1u);
  EXPECT_TRUE(ReconstructFrame(prepared_, scene.frames, {}, options_).points.empty());

  const std::vector<Eigen::Vector3d> predictions = {{5.0, 5.0, 5.0}, truth[0] + Eigen::Vector3d(0.01, -0.008, 0.005)};
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, predictions, options_);
  ASSERT_EQ(result.points.size(), 1u);
  EXPECT_EQ(result.points[0].prediction, 1);
  EXPECT_EQ(result.points[0].camera_mask, 0b11u);
  EXPECT_LT((result.points[0].p_in_world - truth[0]).norm(), 1e-9);
  EXPECT_EQ(result.stats.predicted_points, 1);
  EXPECT_EQ(result.stats.new_points, 0);

  // A prediction farther than prediction_radius_px in the images claims nothing.
  const std::vector<Eigen::Vector3d> far = {truth[0] + Eigen::Vector3d(0.1, 0.1, 0.0)};
  EXPECT_TRUE(ReconstructFrame(prepared_, scene.frames, far, options_).points.empty());
}

TEST_F(ReconstructFrameTest, PredictionsContinueTheirMarkersInADenseScene) {
  const std::vector<Eigen::Vector3d> truth = Volume(41, 9);
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth, 0.05, 4);
  AddGhosts(scene, 3, 8);
  std::mt19937 random(2);
  std::normal_distribution<double> offset(0.0, 0.004);
  std::vector<Eigen::Vector3d> predictions;
  for (const Eigen::Vector3d& p : truth) {
    predictions.push_back(p + Eigen::Vector3d(offset(random), offset(random), offset(random)));
  }
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, predictions, options_);
  int seen_twice = 0;
  for (const Eigen::Vector3d& p : truth) seen_twice += testing::ViewCount(rig_, p) >= 2 ? 1 : 0;
  EXPECT_EQ(result.stats.predicted_points, seen_twice);
  EXPECT_EQ(result.stats.new_points, 0);
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-3);
  for (const FramePoint& point : result.points) EXPECT_EQ(point.prediction, TruthOf(point, scene));
}

TEST_F(ReconstructFrameTest, GhostBlobsMakeNoPoint) {
  const std::vector<Eigen::Vector3d> truth = Volume(41, 6);
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  AddGhosts(scene, 10, 7);
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  EXPECT_EQ(static_cast<int>(result.points.size()), SeenThrice(truth));
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-9);
  EXPECT_GE(result.stats.unused_centroids, 80);

  // Ghosts alone, and a ghost "point" consistent in two cameras only.
  ProjectedFrame ghosts = testing::ProjectPoints(rig_, std::vector<Eigen::Vector3d>{{0.3, 0.3, 1.0}});
  for (std::size_t c = 2; c < ghosts.frames.size(); ++c) ghosts.frames[c].centroids.clear();
  AddGhosts(ghosts, 10, 9);
  EXPECT_TRUE(ReconstructFrame(prepared_, ghosts.frames, {}, options_).points.empty());
}

TEST_F(ReconstructFrameTest, APredictionKeepsItsBlobFromABetterSupportedGhost) {
  // Marker m seen by cameras 0, 1, 2; a ghost g on camera 0's ray through m,
  // farther away, seen by cameras 3, 4, 5, so (m0, g3, g4, g5) has more rays
  // than the true (m0, m1, m2).
  const Eigen::Vector3d m(0.0, 0.0, 1.25);
  const Eigen::Vector3d c0 = rig_.cameras[0].CentreInWorld();
  const Eigen::Vector3d g = c0 + 1.3 * (m - c0);
  ProjectedFrame scene = testing::ProjectPoints(rig_, std::vector<Eigen::Vector3d>{m, g});
  for (std::size_t c = 0; c < scene.frames.size(); ++c) {
    std::vector<core::Centroid> kept;
    std::vector<int> kept_truth;
    for (std::size_t i = 0; i < scene.frames[c].centroids.size(); ++i) {
      const int p = scene.point_of_centroid[c][i];
      if ((p == 0 && c <= 2) || (p == 1 && c >= 3 && c <= 5)) {
        kept.push_back(scene.frames[c].centroids[i]);
        kept_truth.push_back(p);
      }
    }
    ASSERT_EQ(kept.size(), c <= 5 ? 1u : 0u) << "camera " << c;
    scene.frames[c].centroids = kept;
    scene.point_of_centroid[c] = kept_truth;
  }
  const FramePoints without = ReconstructFrame(prepared_, scene.frames, {}, options_);
  ASSERT_EQ(without.points.size(), 1u);
  EXPECT_EQ(without.points[0].camera_mask, 0b111001u);  // the ghost took m's blob in camera 0

  const std::vector<Eigen::Vector3d> predictions = {m + Eigen::Vector3d(0.005, 0.0, -0.005)};
  const FramePoints with = ReconstructFrame(prepared_, scene.frames, predictions, options_);
  ASSERT_GE(with.points.size(), 1u);
  EXPECT_EQ(with.points[0].prediction, 0);
  EXPECT_EQ(with.points[0].camera_mask, 0b111u);
  EXPECT_LT((with.points[0].p_in_world - m).norm(), 1e-9);
}

TEST_F(ReconstructFrameTest, MarkersTwentyMillimetresApartAreResolved) {
  for (const Eigen::Vector3d& step : {Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0.02, 0),
                                      Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0.0115, 0.0115, 0.0115)}) {
    const std::vector<Eigen::Vector3d> truth = {{0.1, 0.2, 1.0}, Eigen::Vector3d(0.1, 0.2, 1.0) + step};
    for (const double noise_px : {0.0, 0.05}) {
      const ProjectedFrame scene = testing::ProjectPoints(rig_, truth, noise_px, 12);
      const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
      ASSERT_EQ(result.points.size(), 2u) << step.transpose() << " noise " << noise_px;
      EXPECT_LT(CheckAgainstTruth(result, scene, truth), noise_px > 0 ? 1e-3 : 1e-9);
    }
  }
}

TEST_F(ReconstructFrameTest, EachBlobServesOnePoint) {
  const std::vector<Eigen::Vector3d> truth = Volume(200, 13);
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth, 0.05, 14);
  AddGhosts(scene, 5, 15);
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  std::set<std::pair<int, int>> used;
  for (const FramePoint& point : result.points) {
    for (const BlobRef& blob : point.blobs) {
      EXPECT_TRUE(used.insert({blob.camera, blob.centroid}).second) << blob.camera << " " << blob.centroid;
    }
  }
  EXPECT_EQ(static_cast<int>(result.points.size()), SeenThrice(truth));
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-3);
}

TEST_F(ReconstructFrameTest, AMergedBlobMayServeTwoPoints) {
  // Two markers on one ray of camera 0: one blob there, flagged merged.
  const Eigen::Vector3d a(0.2, 0.1, 1.2);
  const Eigen::Vector3d c0 = rig_.cameras[0].CentreInWorld();
  const Eigen::Vector3d b = a + 0.06 * (a - c0).normalized();
  const std::vector<Eigen::Vector3d> truth = {a, b};
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  ASSERT_EQ(scene.frames[0].centroids.size(), 2u);
  scene.frames[0].centroids.pop_back();
  scene.point_of_centroid[0].pop_back();
  for (const bool merged : {false, true}) {
    scene.frames[0].centroids[0].merged = merged;
    const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
    ASSERT_EQ(result.points.size(), 2u);
    int with_camera0 = 0;
    for (const FramePoint& point : result.points) with_camera0 += (point.camera_mask & 1u) ? 1 : 0;
    EXPECT_EQ(with_camera0, merged ? 2 : 1);
    for (const FramePoint& point : result.points) {
      EXPECT_LT(std::min((point.p_in_world - a).norm(), (point.p_in_world - b).norm()), 1e-9);
    }
  }
}

TEST_F(ReconstructFrameTest, ABlobGoesToThePointItFitsBest) {
  // Camera 0 sees marker a and, 1 px beside it, the farther marker b as one
  // blob (a's). b is seen by every camera, a not by camera 5, so b's
  // candidate has more rays and is accepted first, taking the blob within
  // its gates; the blob must end with a, and both points be exact.
  const Eigen::Vector3d a(0.1, 0.2, 1.0);
  const Eigen::Vector3d c0 = rig_.cameras[0].CentreInWorld();
  const Eigen::Vector3d along = (a - c0).normalized();
  const Eigen::Vector3d across = along.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d b = a + 0.06 * along + 0.004 * across;
  const std::vector<Eigen::Vector3d> truth = {a, b};
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  const auto remove = [&scene](std::size_t camera, int marker) {
    for (std::size_t i = 0; i < scene.point_of_centroid[camera].size(); ++i) {
      if (scene.point_of_centroid[camera][i] != marker) continue;
      scene.frames[camera].centroids.erase(scene.frames[camera].centroids.begin() + static_cast<std::ptrdiff_t>(i));
      scene.point_of_centroid[camera].erase(scene.point_of_centroid[camera].begin() + static_cast<std::ptrdiff_t>(i));
      return;
    }
    FAIL() << "marker " << marker << " not seen by camera " << camera;
  };
  remove(0, 1);
  remove(5, 0);
  const double gap_px = (*rig_.cameras[0].ProjectToPixel(a) - *rig_.cameras[0].ProjectToPixel(b)).norm();
  ASSERT_GT(gap_px, 0.7);
  ASSERT_LT(gap_px, 1.3);
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  ASSERT_EQ(result.points.size(), 2u);
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-9);
  for (const FramePoint& point : result.points) {
    EXPECT_EQ((point.camera_mask & 1u) != 0, (point.p_in_world - a).norm() < 1e-6);
  }
}

TEST_F(ReconstructFrameTest, AnElongatedBlobThatDisagreesIsLeftOut) {
  // One marker seen by the first `cameras` cameras; the last one's blob is
  // moved `offset_px` off (two touching markers the detector did not flag
  // merged) and is round or elongated.
  const Eigen::Vector3d truth(0.2, -0.1, 1.1);
  const auto reconstruct = [&](std::size_t cameras, double offset_px, double roundness, bool predicted) {
    ProjectedFrame scene = testing::ProjectPoints(rig_, std::vector<Eigen::Vector3d>{truth});
    for (std::size_t c = cameras; c < scene.frames.size(); ++c) scene.frames[c].centroids.clear();
    core::Centroid& blob = scene.frames[cameras - 1].centroids.at(0);
    blob.position_px += Eigen::Vector2d(offset_px * 0.6, offset_px * 0.8);
    blob.roundness = roundness;
    const std::vector<Eigen::Vector3d> predictions = {truth + Eigen::Vector3d(0.003, -0.002, 0.001)};
    const FramePoints result = ReconstructFrame(prepared_, scene.frames,
                                                predicted ? std::span<const Eigen::Vector3d>(predictions)
                                                          : std::span<const Eigen::Vector3d>(), options_);
    EXPECT_EQ(result.points.size(), 1u);
    EXPECT_EQ(result.stats.unused_centroids, 0);  // the left-out blob stays explained
    return result.points.empty() ? FramePoint{} : result.points[0];
  };
  // Three rays of a prediction: a round blob cannot be told from the
  // others and stays; an elongated one is left out and the point is exact.
  const FramePoint round = reconstruct(3, 1.3, 1.0, true);
  EXPECT_EQ(round.camera_mask, 0b111u);
  EXPECT_GT((round.p_in_world - truth).norm(), 1e-3);
  const FramePoint elongated = reconstruct(3, 1.3, 0.6, true);
  EXPECT_EQ(elongated.camera_mask, 0b011u);
  EXPECT_LT((elongated.p_in_world - truth).norm(), 1e-9);
  // An elongated blob that agrees with the others stays.
  EXPECT_EQ(reconstruct(3, 0.05, 0.6, true).camera_mask, 0b111u);
  // A new point keeps its minimum of three rays.
  EXPECT_EQ(reconstruct(3, 1.3, 0.6, false).camera_mask, 0b111u);
  // Four rays, the blob 0.6 px off: below what makes any ray an outlier,
  // but enough for an elongated one.
  EXPECT_EQ(reconstruct(4, 0.6, 1.0, false).camera_mask, 0b1111u);
  const FramePoint four = reconstruct(4, 0.6, 0.6, false);
  EXPECT_EQ(four.camera_mask, 0b0111u);
  EXPECT_LT((four.p_in_world - truth).norm(), 1e-9);
}

TEST_F(ReconstructFrameTest, ASecondWrongBlobHeldInByAnElongatedOneGoesWithIt) {
  // One marker of a prediction seen by the first `cameras` cameras: the
  // second-last one's blob is elongated and off (two touching markers), the
  // last one's round and off, by more than the ray gate allows once the
  // elongated blob no longer pulls the point its way, or enough to be an
  // outlier once it is alone. Neither is an outlier while the other pulls
  // the point; both go, and the point is exact (with four cameras it keeps
  // the two rays a prediction needs).
  const Eigen::Vector3d truth(0.2, -0.1, 1.1);
  const std::vector<Eigen::Vector3d> predictions = {truth + Eigen::Vector3d(0.003, -0.002, 0.001)};
  struct Case {
    std::size_t cameras;
    double elongated_px;
    double round_px;
  };
  for (const Case& c : {Case{4, 0.8, 1.2}, Case{5, 0.8, 1.2}, Case{6, 0.8, 1.4}, Case{7, 0.6, 1.2}}) {
    SCOPED_TRACE(::testing::Message() << c.cameras << " cameras, " << c.elongated_px << " px elongated, "
                                      << c.round_px << " px round");
    ProjectedFrame scene = testing::ProjectPoints(rig_, std::vector<Eigen::Vector3d>{truth});
    for (std::size_t i = c.cameras; i < scene.frames.size(); ++i) scene.frames[i].centroids.clear();
    core::Centroid& elongated = scene.frames[c.cameras - 2].centroids.at(0);
    elongated.position_px += Eigen::Vector2d(c.elongated_px * 0.6, c.elongated_px * 0.8);
    elongated.roundness = 0.7;
    scene.frames[c.cameras - 1].centroids.at(0).position_px += Eigen::Vector2d(c.round_px * 0.8, -c.round_px * 0.6);
    const FramePoints result = ReconstructFrame(prepared_, scene.frames, predictions, options_);
    ASSERT_EQ(result.points.size(), 1u);
    EXPECT_EQ(result.stats.unused_centroids, 0);  // the left-out blobs stay explained
    EXPECT_EQ(result.points[0].camera_mask, (1u << (c.cameras - 2)) - 1);
    EXPECT_LT((result.points[0].p_in_world - truth).norm(), 1e-9);
  }
}

TEST_F(ReconstructFrameTest, ADroppedCameraContributesNothing) {
  const std::vector<Eigen::Vector3d> truth = Volume(41, 16);
  ProjectedFrame scene = testing::ProjectPoints(rig_, truth);
  scene.frames[3].dropped = true;  // its centroids stay, and must be ignored
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  EXPECT_EQ(result.stats.dropped_cameras, 1);
  EXPECT_FALSE(result.points.empty());
  for (const FramePoint& point : result.points) EXPECT_EQ(point.camera_mask & (1u << 3), 0u);
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-9);
}

TEST_F(ReconstructFrameTest, NonFiniteAndOutsideImageCentroidsAreSkippedAndCounted) {
  const std::vector<Eigen::Vector3d> truth = Volume(20, 17);
  ProjectedFrame clean = testing::ProjectPoints(rig_, truth);
  ProjectedFrame scene = clean;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector2d& bad : {Eigen::Vector2d(nan, 100.0), Eigen::Vector2d(-3.0, 200.0),
                                     Eigen::Vector2d(600.0, 1024.0), Eigen::Vector2d(1e300, 1e300)}) {
    core::Centroid centroid;
    centroid.position_px = bad;
    scene.frames[2].centroids.insert(scene.frames[2].centroids.begin(), centroid);
    scene.point_of_centroid[2].insert(scene.point_of_centroid[2].begin(), -1);
  }
  const FramePoints result = ReconstructFrame(prepared_, scene.frames, {}, options_);
  EXPECT_EQ(result.stats.non_finite_centroids, 1);
  EXPECT_EQ(result.stats.outside_image_centroids, 3);
  EXPECT_EQ(result.points.size(), ReconstructFrame(prepared_, clean.frames, {}, options_).points.size());
  EXPECT_LT(CheckAgainstTruth(result, scene, truth), 1e-9);  // centroid indices still refer to the input
}

TEST_F(ReconstructFrameTest, FramesThatDoNotFitTheRigAreAnError) {
  const ProjectedFrame scene = testing::ProjectPoints(rig_, Volume(5, 18));
  std::vector<core::CameraFrame> frames = scene.frames;
  frames.pop_back();
  EXPECT_THROW(ReconstructFrame(prepared_, frames, {}, options_), core::Error);
  frames = scene.frames;
  std::swap(frames[0], frames[1]);
  EXPECT_THROW(ReconstructFrame(prepared_, frames, {}, options_), core::Error);
  frames = scene.frames;
  frames[4].frame = 7;
  EXPECT_THROW(ReconstructFrame(prepared_, frames, {}, options_), core::Error);
  frames[4].dropped = true;  // a dropped camera's frame index does not matter
  EXPECT_NO_THROW(ReconstructFrame(prepared_, frames, {}, options_));
  TriangulationOptions bad;
  bad.min_rays_new = 1;
  EXPECT_THROW(ReconstructFrame(prepared_, scene.frames, {}, bad), core::Error);
}

TEST_F(ReconstructFrameTest, AReusedWorkspaceGivesTheSameResult) {
  const std::vector<Eigen::Vector3d> truth_a = Volume(41, 19), truth_b = Volume(60, 20);
  ProjectedFrame a = testing::ProjectPoints(rig_, truth_a, 0.05, 21, 10);
  ProjectedFrame b = testing::ProjectPoints(rig_, truth_b, 0.05, 22, 11);
  AddGhosts(a, 3, 23);
  FrameReconstructionWorkspace workspace;
  const FramePoints first = ReconstructFrame(prepared_, a.frames, truth_a, options_, &workspace);
  const FramePoints other = ReconstructFrame(prepared_, b.frames, {}, options_, &workspace);
  const FramePoints again = ReconstructFrame(prepared_, a.frames, truth_a, options_, &workspace);
  const FramePoints fresh = ReconstructFrame(prepared_, a.frames, truth_a, options_);
  EXPECT_EQ(first.frame, 10);
  EXPECT_EQ(other.frame, 11);
  ASSERT_EQ(again.points.size(), fresh.points.size());
  ASSERT_EQ(first.points.size(), fresh.points.size());
  for (std::size_t i = 0; i < fresh.points.size(); ++i) {
    EXPECT_EQ(again.points[i].p_in_world, fresh.points[i].p_in_world);
    EXPECT_EQ(first.points[i].blobs, fresh.points[i].blobs);
  }
}

}  // namespace
}  // namespace opticap::triangulate

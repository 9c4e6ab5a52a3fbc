// IdentifyStandingPose on the synthetic subject and on the first frames of
// real takes (CMU: standing, arms down; HDM05: a T-pose), with the points
// shuffled and ghosts added. HDM_mm_01-02_03_120's T-pose is not fitted
// (its markers sit more than 5 cm RMS from the template's) and is left out.

#include "pose_identification.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "labelling_test_support.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject.h"

namespace opticap::triangulate {
namespace {

namespace fs = std::filesystem;

LabellingTemplate Cmu41() {
  const synthetic::Subject subject = synthetic::MakeCmu41Subject();
  return MakeLabellingTemplate(subject.skeleton, subject.marker_set);
}

struct ShuffledFrame {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> marker_of_point;  // per point: its template marker, -1 a ghost
};

// The labelled samples of `frame` whose names the template knows, plus
// `ghosts` points near the body, in random order.
ShuffledFrame ShuffleFrame(const core::MarkerTrajectories& take, int frame, const LabellingTemplate& labelling,
                           int ghosts, synthetic::SeededRandom& random) {
  ShuffledFrame out;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int c = 0; c < take.MarkerCount(); ++c) {
    const core::MarkerSample& sample = take.At(frame, c);
    const int marker = labelling.Find(take.Names()[static_cast<std::size_t>(c)]);
    if (!sample.Present() || marker < 0) continue;
    out.points.push_back(sample.p_in_world);
    out.marker_of_point.push_back(marker);
    centre += sample.p_in_world;
  }
  centre /= static_cast<double>(std::max<std::size_t>(1, out.points.size()));
  for (int g = 0; g < ghosts; ++g) {
    out.points.push_back(centre + Eigen::Vector3d(random.Uniform(-0.8, 0.8), random.Uniform(-0.8, 0.8),
                                                  random.Uniform(-0.9, 0.9)));
    out.marker_of_point.push_back(-1);
  }
  std::vector<std::size_t> order(out.points.size());
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[static_cast<std::size_t>(random.UniformInt(0, static_cast<int>(i) - 1))]);
  }
  ShuffledFrame shuffled;
  for (const std::size_t i : order) {
    shuffled.points.push_back(out.points[i]);
    shuffled.marker_of_point.push_back(out.marker_of_point[i]);
  }
  return shuffled;
}

struct Score {
  int right = 0;
  int wrong = 0;
  std::string wrong_names;
};

Score ScoreIdentification(const PoseIdentification& identification, const ShuffledFrame& frame,
                          const LabellingTemplate& labelling) {
  Score score;
  for (int m = 0; m < labelling.MarkerCount(); ++m) {
    const int j = identification.point_of_marker[static_cast<std::size_t>(m)];
    if (j < 0) continue;
    if (frame.marker_of_point[static_cast<std::size_t>(j)] == m) {
      ++score.right;
    } else {
      ++score.wrong;
      const int truth = frame.marker_of_point[static_cast<std::size_t>(j)];
      score.wrong_names += " " + labelling.names[static_cast<std::size_t>(m)] + "←" +
                           (truth < 0 ? std::string("ghost") : labelling.names[static_cast<std::size_t>(truth)]);
    }
  }
  return score;
}

TEST(IdentifyStandingPose, FindsEveryMarkerOfTheSyntheticSubjectInItsTPose) {
  const LabellingTemplate labelling = Cmu41();
  synthetic::SeededRandom random(3);
  for (const double heading_deg : {0.0, 73.0, 190.0}) {
    ShuffledFrame frame;
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(heading_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int m = 0; m < labelling.MarkerCount(); ++m) {
      frame.points.push_back(Eigen::Vector3d(1.0, -2.0, 0.0) +
                             1.08 * (turn * labelling.reference_in_world[static_cast<std::size_t>(m)]));
      frame.marker_of_point.push_back(m);
    }
    const std::optional<PoseIdentification> identification = IdentifyStandingPose(labelling, frame.points);
    ASSERT_TRUE(identification.has_value()) << heading_deg;
    const Score score = ScoreIdentification(*identification, frame, labelling);
    EXPECT_EQ(score.right, labelling.MarkerCount()) << heading_deg << score.wrong_names;
    EXPECT_NEAR(identification->scale, 1.08, 0.06);
  }
}

struct RealTake {
  const char* file;
  const char* markerset;   // the built-in marker set the suit wears
  double min_right_share;  // of the markers the fits name, across the frames tried
};

void PrintTo(const RealTake& take, std::ostream* out) { *out << take.file << " (" << take.markerset << ")"; }

class IdentifyRealStandingPose : public testing::TestWithParam<RealTake> {};

// The first two seconds, a frame every quarter second. Real suits differ
// from the template by centimetres (feet, wrists, head), so single frames
// confuse neighbours now and then; LabelTracks votes over many frames.
TEST_P(IdentifyRealStandingPose, NamesMostMarkersOfTheFirstFrames) {
  const fs::path path = fs::path(OPTICAP_SHARED_DATA_DIR) / "c3d" / GetParam().file;
  if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
  const core::MarkerTrajectories take = io::TrajectoriesFromC3d(io::ReadC3d(path));
  const LabellingTemplate labelling = BuiltInLabellingTemplate(GetParam().markerset);
  synthetic::SeededRandom random(11);
  int right = 0, wrong = 0, failed = 0;
  for (int frame = 0; frame < std::min(take.FrameCount(), 240); frame += 30) {
    const ShuffledFrame shuffled = ShuffleFrame(take, frame, labelling, 4, random);
    const std::optional<PoseIdentification> identification = IdentifyStandingPose(labelling, shuffled.points);
    if (!identification) {
      ++failed;
      continue;
    }
    const Score score = ScoreIdentification(*identification, shuffled, labelling);
    right += score.right;
    wrong += score.wrong;
    std::cout << GetParam().file << " frame " << frame << ": " << score.right << " right, " << score.wrong
              << " wrong, RMS " << identification->rms_m * 1000 << " mm, scale " << identification->scale
              << score.wrong_names << "\n";
  }
  EXPECT_EQ(failed, 0);
  EXPECT_GE(right, GetParam().min_right_share * (right + wrong)) << right << " right, " << wrong << " wrong";
}

INSTANTIATE_TEST_SUITE_P(CmuAndHdm05, IdentifyRealStandingPose,
                         testing::Values(RealTake{"85_02.c3d", "cmu41", 0.9}, RealTake{"135_02.c3d", "cmu41", 0.9},
                                         RealTake{"85_12.c3d", "cmu41", 0.9},
                                         // The hdm05 suit was measured on this take's T-pose.
                                         RealTake{"HDM_bd_05-01_01_120.c3d", "hdm05", 0.9},
                                         // This subject wears RBAC on the left scapula and
                                         // stands with the feet wide and the arms swung back.
                                         RealTake{"HDM_mm_01-02_03_120.c3d", "hdm05", 0.7}),
                         [](const testing::TestParamInfo<RealTake>& info) { return TestNameOfFile(info.param.file); });

}  // namespace
}  // namespace opticap::triangulate

#include "opticap/triangulate/label_tracks.h"

#include <iostream>

#include <gtest/gtest.h>

#include "labelling_test_support.h"
#include "opticap/core/error.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/subject.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::triangulate {
namespace {

LabellingTemplate Cmu41Template() {
  const synthetic::Subject subject = synthetic::MakeCmu41Subject();
  return MakeLabellingTemplate(subject.skeleton, subject.marker_set);
}

core::MarkerTrajectories Walk(double height_m, int frames) {
  synthetic::SubjectOptions subject_options;
  subject_options.height_m = height_m;
  const synthetic::Subject subject = synthetic::MakeCmu41Subject(subject_options);
  synthetic::ProceduralMotionOptions motion;
  motion.kind = synthetic::MotionKind::kWalk;
  motion.frame_count = frames;
  return synthetic::MarkerTrajectoriesFromMotion(subject, synthetic::MakeProceduralMotion(subject, motion));
}

TEST(LabellingTemplate, MergesFixedJointsAndPlacesMarkers) {
  const synthetic::Subject subject = synthetic::MakeCmu41Subject();
  const LabellingTemplate labelling = MakeLabellingTemplate(subject.skeleton, subject.marker_set);
  ASSERT_EQ(labelling.MarkerCount(), 41);
  // No segment for an End Site; the head's four markers share one segment.
  for (const LabellingSegment& segment : labelling.segments) {
    EXPECT_NE(subject.skeleton.joint(segment.joint).type, core::JointType::kFixed) << segment.name;
  }
  const int head = labelling.segment_of_marker[labelling.Find("LFHD")];
  EXPECT_EQ(labelling.segments[head].name, "Head");
  EXPECT_EQ(labelling.segments[head].markers.size(), 4u);
  EXPECT_EQ(labelling.segment_of_marker[labelling.Find("LTOE")],
            labelling.segment_of_marker[labelling.Find("LTOE")]);
  // Reference positions are the T-pose's.
  const synthetic::PosedSubject tpose = synthetic::PoseSubject(subject, core::Pose::Reference(subject.skeleton));
  for (int m = 0; m < 41; ++m) {
    EXPECT_LT((labelling.reference_in_world[m] - tpose.markers_in_world[m]).norm(), 1e-12) << labelling.names[m];
  }
  // Parents come first and children point back.
  for (int s = 0; s < labelling.SegmentCount(); ++s) {
    EXPECT_LT(labelling.segments[s].parent, s);
    for (const int child : labelling.segments[s].children) EXPECT_EQ(labelling.segments[child].parent, s);
  }
}

TEST(LabellingTemplate, FindsNamesWithAndWithoutSubjectPrefix) {
  const LabellingTemplate labelling = Cmu41Template();
  EXPECT_EQ(labelling.Find("Male:LFHD"), labelling.Find("LFHD"));
  EXPECT_EQ(labelling.Find("Bastian:RBAC"), labelling.Find("RBAC"));
  EXPECT_GE(labelling.Find("LFHD"), 0);
  EXPECT_EQ(labelling.Find("*0"), -1);
  EXPECT_GE(labelling.Find("C7"), 0);
  EXPECT_EQ(labelling.Find("a:b:C7"), labelling.Find("C7"));
}

TEST(LabellingTemplate, RejectsRepeatedNames) {
  synthetic::Subject subject = synthetic::MakeCmu41Subject();
  subject.marker_set.markers[1].name = "Male:" + subject.marker_set.markers[0].name;
  EXPECT_THROW(MakeLabellingTemplate(subject.skeleton, subject.marker_set), core::Error);
}

TEST(LabellingOptions, CheckRejectsNonsense) {
  LabellingOptions options;
  EXPECT_NO_THROW(options.Check());
  options.min_scale = 1.5;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.identification_window_s = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  EXPECT_THROW(LabelTracks({}, Cmu41Template(), 10, 0.0), core::Error);
}

TEST(LabelTracks, NoTracksGiveAnEmptyTake) {
  LabellingReport report;
  const core::MarkerTrajectories result = LabelTracks({}, Cmu41Template(), 50, 120.0, {}, &report);
  EXPECT_EQ(result.MarkerCount(), 41);
  EXPECT_EQ(result.FrameCount(), 50);
  EXPECT_EQ(result.MissingCount(), 50 * 41);
  EXPECT_EQ(report.markers_never_found.size(), 41u);
}

struct SyntheticCase {
  double height_m;
  std::uint64_t seed;
};

class LabelSyntheticWalk : public testing::TestWithParam<SyntheticCase> {};

// The synthetic subject walking, cut into tracks with gaps of 1 to 30
// frames, shuffled, with ghosts: every sample under its own name, no
// ghost labelled.
TEST_P(LabelSyntheticWalk, LabelsEverySampleRightAndNoGhost) {
  const SyntheticCase& test = GetParam();
  const core::MarkerTrajectories truth = Walk(test.height_m, 720);
  synthetic::SeededRandom random(test.seed);
  TrackCutting cutting;
  cutting.min_run_frames = 40;
  cutting.max_run_frames = 400;
  const TestTracks tracks = ShuffledTracksWithGhosts(truth, cutting, 12, random);

  const LabellingTemplate labelling = Cmu41Template();
  LabellingReport report;
  const core::MarkerTrajectories result =
      LabelTracks(tracks.tracks, labelling, truth.FrameCount(), truth.RateHz(), {}, &report);
  const LabellingScore score = ScoreLabelling(TrackedTruth(truth, tracks), result, labelling);
  std::cout << "height " << test.height_m << " m: " << tracks.tracks.size() << " tracks, " << score.right << " / "
            << score.truth_samples << " samples right (" << 100.0 * score.RightFraction() << " %), " << score.wrong
            << " wrong, scale " << report.scale << ", " << report.tracks_unlabelled << " unlabelled, "
            << report.splits << " splits, " << report.identification_windows << " windows\n";
  EXPECT_EQ(score.right, score.truth_samples);
  EXPECT_EQ(score.wrong, 0);
  EXPECT_EQ(report.swaps_detected, 0);
  EXPECT_TRUE(report.markers_never_found.empty());
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    if (tracks.truth_column[t] >= 0) continue;
    for (const TrackLabelPart& part : report.track_labels[t]) EXPECT_EQ(part.marker, -1) << "ghost track " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Heights, LabelSyntheticWalk,
                         testing::Values(SyntheticCase{1.75, 1}, SyntheticCase{1.55, 2}, SyntheticCase{1.95, 3}),
                         [](const testing::TestParamInfo<SyntheticCase>& info) {
                           return "Height" + std::to_string(static_cast<int>(info.param.height_m * 100)) + "cm";
                         });

// Two tracks exchange their markers mid-take (a tracker's swap): both are
// cut there and every part labelled with its own marker again.
TEST(LabelTracks, DetectsAndFixesASwappedPairOfTracks) {
  const core::MarkerTrajectories truth = Walk(1.75, 720);
  synthetic::SeededRandom random(11);
  TestTracks tracks = CutIntoTracks(truth, TrackCutting{}, random);  // one track per marker
  const LabellingTemplate labelling = Cmu41Template();
  const auto track_of = [&](const char* name) {
    for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
      if (labelling.Find(truth.Names()[tracks.truth_column[t]]) == labelling.Find(name)) return t;
    }
    return tracks.tracks.size();
  };
  const std::size_t a = track_of("LKNE"), b = track_of("RWRA");
  ASSERT_LT(a, tracks.tracks.size());
  ASSERT_LT(b, tracks.tracks.size());
  const std::int64_t swap_frame = 500;
  for (std::int64_t f = swap_frame; f < truth.FrameCount(); ++f) {
    std::swap(tracks.tracks[a].samples[static_cast<std::size_t>(f)], tracks.tracks[b].samples[static_cast<std::size_t>(f)]);
  }
  ShuffleTracks(random, tracks);

  LabellingReport report;
  const core::MarkerTrajectories result =
      LabelTracks(tracks.tracks, labelling, truth.FrameCount(), truth.RateHz(), {}, &report);
  const LabellingScore score = ScoreLabelling(TrackedTruth(truth, tracks), result, labelling);
  std::cout << "swap: " << score.right << " / " << score.truth_samples << " samples right, " << score.wrong
            << " wrong, " << report.splits << " splits, " << report.swaps_detected << " swaps detected\n";
  EXPECT_GE(report.swaps_detected, 1);
  EXPECT_EQ(score.wrong, 0);
  EXPECT_EQ(score.right, score.truth_samples);
}

}  // namespace
}  // namespace opticap::triangulate

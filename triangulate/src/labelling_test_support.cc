#include "labelling_test_support.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "opticap/core/body_template.h"

namespace opticap::triangulate {
namespace {

TrackSample SampleOf(const core::MarkerSample& sample) {
  TrackSample out;
  out.p_in_world = sample.p_in_world;
  out.residual_m = sample.residual_m;
  out.camera_mask = sample.camera_mask;
  out.present = true;
  return out;
}

int NextInterval(synthetic::SeededRandom& random, int low, int high) {
  return high <= 0 ? -1 : random.UniformInt(std::max(1, low), std::max(1, high));
}

}  // namespace

TestTracks CutIntoTracks(const core::MarkerTrajectories& truth, const TrackCutting& cutting,
                         synthetic::SeededRandom& random) {
  TestTracks result;
  for (int column = 0; column < truth.MarkerCount(); ++column) {
    Track current;
    const auto close = [&]() {
      if (!current.samples.empty()) {
        current.id = static_cast<int>(result.tracks.size());
        result.tracks.push_back(std::move(current));
        result.truth_column.push_back(column);
      }
      current = Track{};
    };
    int until_gap = NextInterval(random, cutting.min_run_frames, cutting.max_run_frames);
    int until_cut = NextInterval(random, cutting.min_cut_frames, cutting.max_cut_frames);
    int gap_left = 0;
    for (int f = 0; f < truth.FrameCount(); ++f) {
      const core::MarkerSample& sample = truth.At(f, column);
      if (gap_left > 0) {
        --gap_left;
        close();
        continue;
      }
      if (!sample.Present()) {
        close();
        continue;
      }
      if (until_cut == 0) {
        close();
        until_cut = NextInterval(random, cutting.min_cut_frames, cutting.max_cut_frames);
      }
      if (current.samples.empty()) current.first_frame = f;
      current.samples.push_back(SampleOf(sample));
      if (until_cut > 0) --until_cut;
      if (until_gap > 0 && --until_gap == 0) {
        close();
        gap_left = random.UniformInt(cutting.min_gap_frames, cutting.max_gap_frames);
        until_gap = NextInterval(random, cutting.min_run_frames, cutting.max_run_frames);
      }
    }
    close();
  }
  return result;
}

void AddGhostTracks(const core::MarkerTrajectories& truth, int count, synthetic::SeededRandom& random,
                    TestTracks& tracks) {
  const int frames = truth.FrameCount();
  if (frames < 2 || truth.MarkerCount() == 0) return;
  for (int g = 0; g < count; ++g) {
    Track ghost;
    ghost.id = static_cast<int>(tracks.tracks.size());
    const int length = std::min(frames, random.UniformInt(5, 200));
    ghost.first_frame = random.UniformInt(0, frames - length);
    const int marker = random.UniformInt(0, truth.MarkerCount() - 1);
    const Eigen::Vector3d offset(random.Normal(), random.Normal(), random.Normal());
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
    for (int f = ghost.first_frame; f < frames; ++f) {
      if (truth.At(f, marker).Present()) {
        anchor = truth.At(f, marker).p_in_world;
        break;
      }
    }
    Eigen::Vector3d p = anchor + Eigen::Vector3d(random.Uniform(-0.5, 0.5), random.Uniform(-0.5, 0.5), 0.0);
    if (g % 3 == 0) p.z() = random.Uniform(0.0, 0.1);
    for (int i = 0; i < length; ++i) {
      const int f = ghost.first_frame + i;
      TrackSample sample;
      sample.present = true;
      sample.residual_m = 0.001;
      switch (g % 3) {
        case 0:  // still
          sample.p_in_world = p;
          break;
        case 1:  // off a marker, following it
          if (!truth.At(f, marker).Present()) {
            sample.present = false;
            break;
          }
          sample.p_in_world = truth.At(f, marker).p_in_world + random.Uniform(0.03, 0.08) * offset.normalized();
          break;
        default:  // wandering
          p += Eigen::Vector3d(random.Normal(0.0, 0.005), random.Normal(0.0, 0.005), random.Normal(0.0, 0.005));
          sample.p_in_world = p;
          break;
      }
      ghost.samples.push_back(sample);
    }
    while (!ghost.samples.empty() && !ghost.samples.back().present) ghost.samples.pop_back();
    while (!ghost.samples.empty() && !ghost.samples.front().present) {
      ghost.samples.erase(ghost.samples.begin());
      ++ghost.first_frame;
    }
    if (ghost.samples.empty()) continue;
    tracks.tracks.push_back(std::move(ghost));
    tracks.truth_column.push_back(-1);
  }
}

void ShuffleTracks(synthetic::SeededRandom& random, TestTracks& tracks) {
  for (int i = static_cast<int>(tracks.tracks.size()) - 1; i > 0; --i) {
    const int j = random.UniformInt(0, i);
    std::swap(tracks.tracks[i], tracks.tracks[j]);
    std::swap(tracks.truth_column[i], tracks.truth_column[j]);
  }
  for (std::size_t i = 0; i < tracks.tracks.size(); ++i) tracks.tracks[i].id = static_cast<int>(i);
}

TestTracks ShuffledTracksWithGhosts(const core::MarkerTrajectories& truth, const TrackCutting& cutting, int ghosts,
                                    synthetic::SeededRandom& random) {
  TestTracks tracks = CutIntoTracks(truth, cutting, random);
  AddGhostTracks(truth, ghosts, random, tracks);
  ShuffleTracks(random, tracks);
  return tracks;
}

core::MarkerTrajectories TrackedTruth(const core::MarkerTrajectories& truth, const TestTracks& tracks) {
  core::MarkerTrajectories tracked(truth.Names(), truth.FrameCount(), truth.RateHz(), truth.FirstFrame());
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    const int column = tracks.truth_column[t];
    if (column < 0) continue;
    const Track& track = tracks.tracks[t];
    for (std::size_t i = 0; i < track.samples.size(); ++i) {
      const std::int64_t f = track.first_frame + static_cast<std::int64_t>(i);
      if (track.samples[i].present && f >= 0 && f < truth.FrameCount()) {
        tracked.At(static_cast<int>(f), column) = truth.At(static_cast<int>(f), column);
      }
    }
  }
  return tracked;
}

LabellingScore ScoreLabelling(const core::MarkerTrajectories& truth, const core::MarkerTrajectories& labelled,
                              const LabellingTemplate& labelling_template) {
  LabellingScore score;
  std::vector<int> column_of_marker(labelling_template.MarkerCount(), -1);
  for (int column = 0; column < truth.MarkerCount(); ++column) {
    const int marker = labelling_template.Find(truth.Names()[column]);
    if (marker >= 0) column_of_marker[marker] = column;
  }
  const int frames = std::min(truth.FrameCount(), labelled.FrameCount());
  score.wrong_by_marker.assign(static_cast<std::size_t>(labelling_template.MarkerCount()), 0);
  for (int marker = 0; marker < labelling_template.MarkerCount(); ++marker) {
    const int column = column_of_marker[marker];
    const int out = labelled.FindMarker(labelling_template.names[marker]);
    for (int f = 0; f < frames; ++f) {
      const bool in_truth = column >= 0 && truth.At(f, column).Present();
      const bool in_output = out >= 0 && labelled.At(f, out).Present();
      const bool same = in_truth && in_output &&
                        (truth.At(f, column).p_in_world - labelled.At(f, out).p_in_world).norm() <= 1e-9;
      score.truth_samples += in_truth;
      score.right += same;
      score.wrong += in_output && !same;
      score.wrong_by_marker[static_cast<std::size_t>(marker)] += in_output && !same;
    }
  }
  return score;
}

LabellingTemplate BuiltInLabellingTemplate(const std::string& name) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate(name);
  return MakeLabellingTemplate(body.skeleton, body.marker_set);
}

std::string TestNameOfFile(const std::string& file) {
  std::string name = file.substr(0, file.find('.'));
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

}  // namespace opticap::triangulate

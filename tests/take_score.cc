#include "take_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "csv_table.h"
#include "opticap/core/marker_set.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"

namespace opticap::tests {

void PrintScore(const std::string& what, const TakeScore& score) {
  std::printf("%s: %d/%d markers, %.3f %% of %lld visible samples reconstructed, RMS %.4f mm, max %.3f mm, "
              "%lld swaps, %lld ghost samples (%.4f %%), %lld filled (max error %.3f mm)\n",
              what.c_str(), score.markers_found, score.truth_markers, score.ReconstructedPercent(),
              static_cast<long long>(score.expected), score.rms_error_m * 1000.0, score.max_error_m * 1000.0,
              static_cast<long long>(score.swaps), static_cast<long long>(score.ghosts), score.GhostPercent(),
              static_cast<long long>(score.filled), score.max_filled_error_m * 1000.0);
}

core::MarkerTrajectories ReadTake(const std::filesystem::path& path) { return io::TrajectoriesFromC3d(io::ReadC3d(path)); }

TakeScore ScoreTake(const std::filesystem::path& folder, const core::MarkerTrajectories& take) {
  const core::MarkerTrajectories truth = ReadTake(folder / "truth.c3d");
  EXPECT_EQ(take.FrameCount(), truth.FrameCount());
  const int frames = std::min(take.FrameCount(), truth.FrameCount());

  // Cameras seeing each (frame, truth marker).
  std::map<std::string, int> truth_index;
  for (int m = 0; m < truth.MarkerCount(); ++m) truth_index[truth.Names()[static_cast<std::size_t>(m)]] = m;
  std::vector<int> seen_by(static_cast<std::size_t>(truth.FrameCount() * truth.MarkerCount()), 0);
  const CsvTable truth_2d = ReadCsv(folder / "truth_2d.csv");
  const int frame_column = truth_2d.Column("frame");
  const int marker_column = truth_2d.Column("marker");
  const int visible_column = truth_2d.Column("visible");
  for (const auto& row : truth_2d.rows) {
    if (row[static_cast<std::size_t>(visible_column)] != "1") continue;
    const int frame = std::stoi(row[static_cast<std::size_t>(frame_column)]);
    const auto found = truth_index.find(row[static_cast<std::size_t>(marker_column)]);
    if (found == truth_index.end() || frame >= truth.FrameCount()) continue;
    ++seen_by[static_cast<std::size_t>(frame * truth.MarkerCount() + found->second)];
  }

  // Output column of each truth marker (by name without a subject prefix).
  TakeScore score;
  std::vector<int> column_of_truth(static_cast<std::size_t>(truth.MarkerCount()), -1);
  for (int m = 0; m < truth.MarkerCount(); ++m) {
    const std::string_view name = core::WithoutSubjectPrefix(truth.Names()[static_cast<std::size_t>(m)]);
    if (name.starts_with('*')) continue;  // an unlabelled point of the original take
    ++score.truth_markers;
    for (int c = 0; c < take.MarkerCount(); ++c) {
      if (core::WithoutSubjectPrefix(take.Names()[static_cast<std::size_t>(c)]) == name) {
        column_of_truth[static_cast<std::size_t>(m)] = c;
      }
    }
  }
  std::vector<bool> found(static_cast<std::size_t>(truth.MarkerCount()), false);
  double sum_squared = 0.0;
  std::int64_t right = 0;
  for (int frame = 0; frame < frames; ++frame) {
    for (int m = 0; m < truth.MarkerCount(); ++m) {
      const int column = column_of_truth[static_cast<std::size_t>(m)];
      const core::MarkerSample& true_sample = truth.At(frame, m);
      if (column >= 0 && true_sample.Present() &&
          seen_by[static_cast<std::size_t>(frame * truth.MarkerCount() + m)] >= 2) {
        ++score.expected;
        const core::MarkerSample& sample = take.At(frame, column);
        if (sample.state == core::SampleState::kMeasured &&
            (sample.p_in_world - true_sample.p_in_world).norm() < kWrongSampleM) {
          ++score.reconstructed;
        }
      }
    }
    for (int c = 0; c < take.MarkerCount(); ++c) {
      const core::MarkerSample& sample = take.At(frame, c);
      if (!sample.Present()) continue;
      // The truth marker of this column, and the nearest truth marker.
      int own = -1;
      for (int m = 0; m < truth.MarkerCount(); ++m) {
        if (column_of_truth[static_cast<std::size_t>(m)] == c) own = m;
      }
      double nearest_m = 1e9;
      for (int m = 0; m < truth.MarkerCount(); ++m) {
        if (m == own || !truth.At(frame, m).Present()) continue;
        nearest_m = std::min(nearest_m, (sample.p_in_world - truth.At(frame, m).p_in_world).norm());
      }
      const bool own_present = own >= 0 && truth.At(frame, own).Present();
      const double own_error_m = own_present ? (sample.p_in_world - truth.At(frame, own).p_in_world).norm() : 1e9;
      if (sample.state == core::SampleState::kFilled) {
        ++score.filled;
        if (own_present) score.max_filled_error_m = std::max(score.max_filled_error_m, own_error_m);
        continue;
      }
      ++score.measured;
      if (own_error_m < kWrongSampleM) {
        found[static_cast<std::size_t>(own)] = true;
        sum_squared += own_error_m * own_error_m;
        score.max_error_m = std::max(score.max_error_m, own_error_m);
        ++right;
      } else if (nearest_m < kWrongSampleM) {
        ++score.swaps;
      } else {
        ++score.ghosts;
      }
    }
  }
  score.rms_error_m = right > 0 ? std::sqrt(sum_squared / static_cast<double>(right)) : 0.0;
  for (int m = 0; m < truth.MarkerCount(); ++m) {
    if (column_of_truth[static_cast<std::size_t>(m)] < 0 &&
        core::WithoutSubjectPrefix(truth.Names()[static_cast<std::size_t>(m)]).starts_with('*')) {
      continue;
    }
    if (found[static_cast<std::size_t>(m)]) {
      ++score.markers_found;
    } else {
      score.missing_names.push_back(truth.Names()[static_cast<std::size_t>(m)]);
    }
  }
  return score;
}

}  // namespace opticap::tests

#include "label_pair_model.h"

#include <algorithm>

namespace opticap::triangulate {

LabelPairModel LabelPairModel::Learn(const LabellingWorkspace& workspace, int max_frames) {
  LabelPairModel model;
  const int markers = workspace.MarkerCount();
  model.marker_count_ = markers;
  model.pairs_.assign(static_cast<std::size_t>(markers) * static_cast<std::size_t>(markers), RobustStats{});
  model.partners_.assign(markers, {});

  const std::int64_t frames = workspace.FrameCount();
  const std::int64_t step = std::max<std::int64_t>(1, (frames + max_frames - 1) / std::max(1, max_frames));
  std::vector<std::vector<double>> distances(static_cast<std::size_t>(markers) * static_cast<std::size_t>(markers));
  std::vector<const Eigen::Vector3d*> at(markers);
  for (std::int64_t f = 0; f < frames; f += step) {
    for (int m = 0; m < markers; ++m) at[m] = workspace.LabelledAt(m, f);
    for (int a = 0; a < markers; ++a) {
      if (at[a] == nullptr) continue;
      for (int b = a + 1; b < markers; ++b) {
        if (at[b] != nullptr) distances[model.Index(a, b)].push_back((*at[a] - *at[b]).norm());
      }
    }
  }
  for (int a = 0; a < markers; ++a) {
    for (int b = a + 1; b < markers; ++b) {
      const RobustStats stats = RobustStatsOf(distances[model.Index(a, b)]);
      model.pairs_[model.Index(a, b)] = stats;
      model.pairs_[model.Index(b, a)] = stats;
    }
  }
  for (int a = 0; a < markers; ++a) {
    std::vector<int>& partners = model.partners_[a];
    for (int b = 0; b < markers; ++b) {
      const RobustStats& stats = model.Pair(a, b);
      if (b != a && stats.count >= kMinPairSamples && stats.sd <= kMaxPartnerSdM) partners.push_back(b);
    }
    std::sort(partners.begin(), partners.end(),
              [&](int x, int y) { return model.Pair(a, x).sd < model.Pair(a, y).sd; });
    if (partners.size() > static_cast<std::size_t>(kMaxPartners)) partners.resize(kMaxPartners);
  }
  return model;
}

}  // namespace opticap::triangulate

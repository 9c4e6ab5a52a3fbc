#pragma once
// An unlabelled 3D trajectory: one marker followed from frame to frame by
// the tracker, before labelling gives it a name.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace opticap::triangulate {

struct TrackSample {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();  // metres; meaningless when !present
  double residual_m = 0.0;        // the reconstruction's residual (FramePoint::residual_m)
  std::uint32_t camera_mask = 0;  // the cameras that saw it
  bool present = false;           // false in a short occlusion the track survived
};

struct Track {
  int id = -1;                    // unique within one tracker run
  std::int64_t first_frame = 0;   // frame index of samples[0]
  std::vector<TrackSample> samples;  // samples[i] belongs to frame first_frame + i

  std::int64_t EndFrame() const { return first_frame + static_cast<std::int64_t>(samples.size()); }
  bool Covers(std::int64_t frame) const { return frame >= first_frame && frame < EndFrame(); }
  // The sample of `frame`, or nullptr when the track does not cover it or
  // has no measurement there.
  const TrackSample* At(std::int64_t frame) const {
    if (!Covers(frame)) return nullptr;
    const TrackSample& sample = samples[static_cast<std::size_t>(frame - first_frame)];
    return sample.present ? &sample : nullptr;
  }
};

}  // namespace opticap::triangulate

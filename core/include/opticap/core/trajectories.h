#pragma once
// Labelled 3D marker trajectories: a frames × markers table of samples in the
// world frame (metres), with each sample's residual, contributing cameras and
// state. The in-memory form of a C3D take.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

enum class SampleState : std::uint8_t {
  kMissing,   // no position
  kMeasured,  // reconstructed from camera rays
  kFilled,    // interpolated or filled by a gap filler, not measured
};

struct MarkerSample {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();  // metres; meaningless when missing
  double residual_m = 0.0;                              // reconstruction residual; 0 for filled
  std::uint32_t camera_mask = 0;                        // bit i: camera i contributed
  SampleState state = SampleState::kMissing;

  bool Present() const { return state != SampleState::kMissing; }
};

class MarkerTrajectories {
 public:
  MarkerTrajectories() = default;
  MarkerTrajectories(std::vector<std::string> marker_names, int frame_count, double rate_hz,
                     int first_frame = 1);

  int FrameCount() const { return frame_count_; }
  int MarkerCount() const { return static_cast<int>(names_.size()); }
  double RateHz() const { return rate_hz_; }
  // Frame number of frame index 0 as a C3D file numbers it (1-based).
  int FirstFrame() const { return first_frame_; }
  const std::vector<std::string>& Names() const { return names_; }
  // Index of a marker name; -1 when absent. Exact match.
  int FindMarker(std::string_view name) const;

  MarkerSample& At(int frame, int marker) { return samples_[Index(frame, marker)]; }
  const MarkerSample& At(int frame, int marker) const { return samples_[Index(frame, marker)]; }

  std::int64_t MissingCount() const;

 private:
  std::size_t Index(int frame, int marker) const {
    return static_cast<std::size_t>(frame) * names_.size() + static_cast<std::size_t>(marker);
  }

  std::vector<std::string> names_;
  int frame_count_ = 0;
  double rate_hz_ = 0.0;
  int first_frame_ = 1;
  std::vector<MarkerSample> samples_;  // frames outer
};

}  // namespace opticap::core

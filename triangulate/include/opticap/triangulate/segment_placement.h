#pragma once
// Where a rigid segment is at one frame, from the points of it that are seen
// there: the proper rotation (and optionally the scale) that best carries
// the points' reference-pose positions onto their observed ones (Kabsch's
// problem, solved by Horn's unit quaternion; by the SVD where that is
// poorly determined).

#include <optional>
#include <span>

#include <Eigen/Core>

namespace opticap::triangulate {

// p_in_world = observed_centroid + scale · world_from_reference · (p_in_reference − reference_centroid)
struct SegmentPlacement {
  Eigen::Matrix3d world_from_reference = Eigen::Matrix3d::Identity();
  Eigen::Vector3d reference_centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d observed_centroid = Eigen::Vector3d::Zero();
  double scale = 1.0;
  double rms_m = 0.0;  // RMS distance of the observed points from the placed reference ones

  Eigen::Vector3d Place(const Eigen::Vector3d& p_in_reference) const {
    return observed_centroid + scale * (world_from_reference * (p_in_reference - reference_centroid));
  }
};

// Least squares over the point pairs, rotation proper (det +1). With
// estimate_scale the scale is fitted too, else `scale` is kept. nullopt for
// fewer than 3 points, points on a line, or sizes that differ.
std::optional<SegmentPlacement> FitSegmentPlacement(std::span<const Eigen::Vector3d> reference,
                                                    std::span<const Eigen::Vector3d> observed, double scale,
                                                    bool estimate_scale);

}  // namespace opticap::triangulate

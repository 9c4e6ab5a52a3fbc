#pragma once
// The rotation that best carries one set of vectors onto another about the
// origin (Kabsch, without translation): the proper rotation R minimising
// Σ |R · from_i − to_i|², from the SVD of Σ to_i · from_iᵀ with the sign of
// its smallest singular direction chosen so that det R = +1.

#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::core {

// Needs as many `from` as `to` (else core::Error). Vectors all parallel to
// one line leave the turn about it undetermined: R is then one of the
// rotations that fit best.
Eigen::Quaterniond RotationFit(std::span<const Eigen::Vector3d> from, std::span<const Eigen::Vector3d> to);

}  // namespace opticap::core

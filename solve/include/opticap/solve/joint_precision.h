#pragma once
// How precisely a marker set fixes each joint of a pose: the Cramér–Rao
// bound of one frame's markers alone. With independent Gaussian noise of
// noise_m per coordinate on every seen marker, no unbiased estimate of the
// pose from that frame can do better than the covariance
//   C = noise_m² · (JᵀJ)⁺,  J = ∂(seen markers' positions)/∂(pose tangent),
// and a joint's position and world orientation vary by G C Gᵀ, G their
// derivative. What the markers do not fix at all (a twist two marker-less
// joints share, a segment whose markers are all missing) has no bound: a
// joint that moves with it gets an infinite sigma. Priors (smoothness, rest
// pull, limits) and filtering can do better than the bound, only by
// knowing more than the frame.
//
// Derivatives are central differences of forward kinematics, each tangent
// coordinate stepped on its joint's own parametrisation (a quaternion block
// by q ⊗ Exp(δ), as the solver moves it).

#include <cstdint>
#include <vector>

#include "opticap/solve/frame_markers.h"
#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

struct JointPrecision {
  // 1-sigma along the least precise direction: of the joint's world
  // position (metres) and of its world orientation (radians).
  double position_sigma_m = 0.0;
  double orientation_sigma_rad = 0.0;
};

// Per joint of `model` at the pose `parameters`, from the markers `seen`
// (FrameMarkers::seen; their positions are not used). Throws core::Error
// when the sizes do not match the model or noise_m is negative.
std::vector<JointPrecision> JointPrecisionOf(const SkeletonModel& model, const std::vector<double>& parameters,
                                             const std::vector<std::uint8_t>& seen, double noise_m);

}  // namespace opticap::solve

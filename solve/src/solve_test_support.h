#pragma once
// Synthetic takes with exact truth for the solver tests: a built-in subject
// moving procedurally, its markers where forward kinematics puts them
// (optionally with noise and missing samples), and a comparison of solved
// motions with the true one.

#include <cstdint>
#include <vector>

#include "opticap/core/body_template.h"
#include "opticap/core/motion.h"
#include "opticap/core/trajectories.h"
#include "opticap/synthetic/procedural_motion.h"

namespace opticap::solve {

struct SyntheticTake {
  core::BodyTemplate subject;
  core::Motion truth;
  core::MarkerTrajectories markers;
};

struct SyntheticTakeOptions {
  synthetic::MotionKind motion = synthetic::MotionKind::kWalk;
  int frame_count = 120;
  double noise_m = 0.0;             // per coordinate, Gaussian
  double missing_fraction = 0.0;    // of all samples, at random
  std::uint64_t seed = 1;
};

SyntheticTake MakeSyntheticTake(const core::BodyTemplate& subject, const SyntheticTakeOptions& options);

// Worst differences between a solved motion and the truth on one skeleton:
// joint positions (world), local rotations (angle of R_trueᵀ R_solved) and
// world orientations, over the frames given (all when empty).
struct MotionErrors {
  double max_position_m = 0.0;
  double max_local_angle_rad = 0.0;
  double max_world_angle_rad = 0.0;
  int worst_position_joint = -1;
  int worst_local_angle_joint = -1;
  int worst_world_angle_joint = -1;
  // Root mean squares over every compared joint and frame.
  double rms_position_m = 0.0;
  double rms_local_angle_rad = 0.0;
  double rms_world_angle_rad = 0.0;
};

// Which joints a comparison covers, by index.
struct ComparedJoints {
  std::vector<int> positions;
  std::vector<int> local_angles;
  std::vector<int> world_angles;
};

// What the CMU 41-marker set fixes on the CMU-like skeleton, for a subject
// seen whole: every joint's position and world orientation, and every local
// rotation, except where markers fix only a product. No marker sits on
// LowerBack, Neck or Neck1: a twist about the lower back's segment can go to
// LowerBack or Spine, and the head's rotation can be shared three ways
// between Neck, Neck1 and Head, moving Neck1 on a circle. Those local
// rotations and Neck1's position are left out.
ComparedJoints DeterminedJointsOfCmuSkeleton(const core::Skeleton& skeleton);

MotionErrors CompareMotions(const core::Skeleton& skeleton, const core::Motion& truth, const core::Motion& solved,
                            const ComparedJoints& joints, const std::vector<int>& frames = {});

}  // namespace opticap::solve

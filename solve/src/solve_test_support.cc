#include "solve_test_support.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "opticap/core/forward_kinematics.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::solve {

SyntheticTake MakeSyntheticTake(const core::BodyTemplate& subject, const SyntheticTakeOptions& options) {
  SyntheticTake take;
  take.subject = subject;
  synthetic::ProceduralMotionOptions motion;
  motion.kind = options.motion;
  motion.frame_count = options.frame_count;
  take.truth = synthetic::MakeProceduralMotion(subject, motion);
  take.markers = synthetic::MarkerTrajectoriesFromMotion(subject, take.truth);
  synthetic::SeededRandom random(options.seed);
  for (int frame = 0; frame < take.markers.FrameCount(); ++frame) {
    for (int marker = 0; marker < take.markers.MarkerCount(); ++marker) {
      core::MarkerSample& sample = take.markers.At(frame, marker);
      if (options.noise_m > 0.0) {
        for (int axis = 0; axis < 3; ++axis) sample.p_in_world[axis] += random.Normal(0.0, options.noise_m);
      }
      if (options.missing_fraction > 0.0 && random.Uniform() < options.missing_fraction) {
        sample.state = core::SampleState::kMissing;
      }
    }
  }
  return take;
}

ComparedJoints DeterminedJointsOfCmuSkeleton(const core::Skeleton& skeleton) {
  ComparedJoints joints;
  const auto named = [&skeleton](std::initializer_list<const char*> names, int joint) {
    return std::any_of(names.begin(), names.end(),
                       [&](const char* name) { return skeleton.joint(joint).name == name; });
  };
  for (int joint = 0; joint < skeleton.JointCount(); ++joint) {
    if (!named({"Neck1"}, joint)) joints.positions.push_back(joint);
    joints.world_angles.push_back(joint);
    if (!named({"LowerBack", "Spine", "Neck", "Neck1", "Head"}, joint)) joints.local_angles.push_back(joint);
  }
  // Neck and Neck1 have no marker; their world frames are the solver's choice too.
  std::erase_if(joints.world_angles, [&](int joint) { return named({"LowerBack", "Neck", "Neck1"}, joint); });
  return joints;
}

MotionErrors CompareMotions(const core::Skeleton& skeleton, const core::Motion& truth, const core::Motion& solved,
                            const ComparedJoints& joints, const std::vector<int>& frames) {
  std::vector<int> compared = frames;
  if (compared.empty()) {
    compared.resize(truth.FrameCount());
    std::iota(compared.begin(), compared.end(), 0);
  }
  MotionErrors errors;
  double position_squares = 0.0, local_squares = 0.0, world_squares = 0.0;
  for (int frame : compared) {
    const core::WorldPose true_world = core::ForwardKinematics(skeleton, truth.frames[frame]);
    const core::WorldPose solved_world = core::ForwardKinematics(skeleton, solved.frames[frame]);
    for (int joint : joints.positions) {
      const double error = (true_world.joint_in_world[joint] - solved_world.joint_in_world[joint]).norm();
      position_squares += error * error;
      if (error > errors.max_position_m) {
        errors.max_position_m = error;
        errors.worst_position_joint = joint;
      }
    }
    for (int joint : joints.local_angles) {
      const double error =
          truth.frames[frame].local_rotations[joint].angularDistance(solved.frames[frame].local_rotations[joint]);
      local_squares += error * error;
      if (error > errors.max_local_angle_rad) {
        errors.max_local_angle_rad = error;
        errors.worst_local_angle_joint = joint;
      }
    }
    for (int joint : joints.world_angles) {
      const double error = true_world.world_from_joint[joint].angularDistance(solved_world.world_from_joint[joint]);
      world_squares += error * error;
      if (error > errors.max_world_angle_rad) {
        errors.max_world_angle_rad = error;
        errors.worst_world_angle_joint = joint;
      }
    }
  }
  const auto rms = [&compared](double squares, std::size_t joints) {
    const double count = static_cast<double>(compared.size() * joints);
    return count > 0 ? std::sqrt(squares / count) : 0.0;
  };
  errors.rms_position_m = rms(position_squares, joints.positions.size());
  errors.rms_local_angle_rad = rms(local_squares, joints.local_angles.size());
  errors.rms_world_angle_rad = rms(world_squares, joints.world_angles.size());
  return errors;
}

}  // namespace opticap::solve

opticap_add_library(solve
  SOURCES
    # the model and its kinematics
    src/skeleton_model.cc
    src/skeleton_data.cc
    src/frame_markers.cc
    src/marker_binding.cc
    # one frame's inverse kinematics
    src/ik_options.cc
    src/quaternion_tangent.cc
    src/ray_manifold.cc
    src/marker_cost.cc
    src/joint_priors.cc
    src/initial_pose.cc
    src/joint_precision.cc
    src/pose_blocks.cc
    src/pose_solver.cc
    # a whole take
    src/take_solver.cc
    # the subject
    src/frame_range.cc
    src/subject_scale.cc
    src/subject_calibration.cc
    # another skeleton
    src/retargeting.cc
  PUBLIC_DEPS opticap::core
  PRIVATE_DEPS opticap::triangulate Ceres::ceres
)

# Synthetic subjects with their exact marker positions, for the solver tests.
opticap_add_test_support(opticap_solve_test_support SOURCES src/solve_test_support.cc
  DEPS opticap::solve opticap::synthetic)

opticap_add_test(solve skeleton_model_test SOURCES src/skeleton_model_test.cc DEPS opticap::solve)
opticap_add_test(solve joint_precision_test SOURCES src/joint_precision_test.cc
                 DEPS opticap::solve opticap_solve_test_support)
opticap_add_test(solve ray_manifold_test SOURCES src/ray_manifold_test.cc DEPS opticap::solve Ceres::ceres)
opticap_add_test(solve cost_gradient_test SOURCES src/cost_gradient_test.cc
                 DEPS opticap::solve opticap_solve_test_support Ceres::ceres)
opticap_add_test(solve pose_solver_test SOURCES src/pose_solver_test.cc
                 DEPS opticap::solve opticap_solve_test_support opticap::triangulate)
opticap_add_test(solve frame_range_test SOURCES src/frame_range_test.cc DEPS opticap::solve)
opticap_add_test(solve subject_calibration_test SOURCES src/subject_calibration_test.cc
                 DEPS opticap::solve opticap::synthetic)
opticap_add_test(solve retargeting_test SOURCES src/retargeting_test.cc DEPS opticap::solve opticap::synthetic)

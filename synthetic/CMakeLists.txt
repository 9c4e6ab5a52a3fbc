# Each part of the synthetic capture adds its sources to its own list.

# Seeded random numbers.
set(OPTICAP_SYNTHETIC_RANDOM_SOURCES src/seeded_random.cc)
# Subject (skeleton, marker set, body capsules) and motions.
set(OPTICAP_SYNTHETIC_SUBJECT_SOURCES
  src/joint_angles.cc
  src/subject_pose.cc
  src/body_joints.cc
  src/leg_placement.cc
  src/gait_motion.cc
  src/jump_motion.cc
  src/range_of_motion.cc
  src/procedural_motion.cc
  src/bvh_motion_binding.cc)
# Camera rigs.
set(OPTICAP_SYNTHETIC_RIG_SOURCES src/rig_generator.cc)
# Marker imaging, visibility, ghosts.
set(OPTICAP_SYNTHETIC_IMAGING_SOURCES
  src/marker_imaging.cc src/undistortion_grid.cc src/radiance_tile.cc src/background_noise.cc
  src/ray_reach.cc src/visibility.cc src/ghosts.cc)
# Calibration objects: boards, wand, L-frame.
set(OPTICAP_SYNTHETIC_CALIBRATION_SOURCES
  src/apriltag_family.cc src/aruco_marker_bits.cc src/board_texture.cc src/board_rendering.cc src/board_poses.cc src/wand.cc
  src/lframe.cc)
# Scenes and the capture that writes them out.
set(OPTICAP_SYNTHETIC_SCENE_SOURCES
  src/scene.cc src/scene_file.cc src/capture.cc src/marker_sequence.cc src/calibration_capture.cc)

opticap_add_library(synthetic
  SOURCES
    ${OPTICAP_SYNTHETIC_RANDOM_SOURCES}
    ${OPTICAP_SYNTHETIC_SUBJECT_SOURCES}
    ${OPTICAP_SYNTHETIC_RIG_SOURCES}
    ${OPTICAP_SYNTHETIC_IMAGING_SOURCES}
    ${OPTICAP_SYNTHETIC_CALIBRATION_SOURCES}
    ${OPTICAP_SYNTHETIC_SCENE_SOURCES}
  PUBLIC_DEPS opticap::core opticap::io
  PRIVATE_DEPS glm::glm apriltag::apriltag tomlplusplus::tomlplusplus opencv_core opencv_aruco
)

opticap_add_test(synthetic seeded_random_test SOURCES src/seeded_random_test.cc DEPS opticap::synthetic)

# Tests of the subject and motions.
opticap_add_test(synthetic joint_angles_test SOURCES src/joint_angles_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic subject_test SOURCES src/subject_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic subject_pose_test SOURCES src/subject_pose_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic procedural_motion_test SOURCES src/procedural_motion_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic bvh_motion_binding_test SOURCES src/bvh_motion_binding_test.cc DEPS opticap::synthetic)

# Tests of the rigs.
opticap_add_test(synthetic rig_generator_test SOURCES src/rig_generator_test.cc DEPS opticap::synthetic)

# Tests of imaging.
opticap_add_test(synthetic marker_imaging_test SOURCES src/marker_imaging_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic undistortion_grid_test SOURCES src/undistortion_grid_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic visibility_test SOURCES src/visibility_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic ghosts_test SOURCES src/ghosts_test.cc DEPS opticap::synthetic)

# Tests of the calibration objects.
opticap_add_test(synthetic board_rendering_test SOURCES src/board_rendering_test.cc
  DEPS opticap::synthetic apriltag::apriltag opencv_core opencv_imgproc opencv_calib3d opencv_aruco)
opticap_add_test(synthetic board_poses_test SOURCES src/board_poses_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic wand_test SOURCES src/wand_test.cc DEPS opticap::synthetic)
opticap_add_test(synthetic lframe_test SOURCES src/lframe_test.cc DEPS opticap::synthetic)

# Tests of scenes.
opticap_add_test(synthetic capture_test SOURCES src/capture_test.cc DEPS opticap::synthetic)

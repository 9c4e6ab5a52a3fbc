opticap_add_library(core
  SOURCES
    src/body_template.cc
    src/calibration_board.cc
    src/calibration_objects.cc
    src/camera.cc
    src/cmu41_template.cc
    src/error.cc
    src/euler.cc
    src/forward_kinematics.cc
    src/image.cc
    src/marker_set.cc
    src/motion.cc
    src/natural_order.cc
    src/rig.cc
    src/rotation_fit.cc
    src/shortest_arc.cc
    src/skeleton.cc
    src/trajectories.cc
  PUBLIC_DEPS Eigen3::Eigen
)

opticap_add_test(core body_template_test SOURCES src/body_template_test.cc DEPS opticap::core)
opticap_add_test(core calibration_board_test SOURCES src/calibration_board_test.cc DEPS opticap::core)
opticap_add_test(core calibration_objects_test SOURCES src/calibration_objects_test.cc DEPS opticap::core)
opticap_add_test(core camera_test SOURCES src/camera_test.cc DEPS opticap::core)
opticap_add_test(core euler_test SOURCES src/euler_test.cc DEPS opticap::core)
opticap_add_test(core forward_kinematics_test SOURCES src/forward_kinematics_test.cc DEPS opticap::core)
opticap_add_test(core image_test SOURCES src/image_test.cc DEPS opticap::core)
opticap_add_test(core natural_order_test SOURCES src/natural_order_test.cc DEPS opticap::core)
opticap_add_test(core rotation_fit_test SOURCES src/rotation_fit_test.cc DEPS opticap::core)
opticap_add_test(core shortest_arc_test SOURCES src/shortest_arc_test.cc DEPS opticap::core)
opticap_add_test(core skeleton_test SOURCES src/skeleton_test.cc DEPS opticap::core)

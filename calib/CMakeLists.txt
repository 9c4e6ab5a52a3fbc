# Rig calibration: intrinsics from boards, extrinsics from boards or a wand,
# the floor from an L-frame or from a board lying on it, and the quality report.
set(calib_sources
  # the session folder
  src/session_layout.cc
  src/session_calibration.cc
  src/session_report.cc
  # wand and floor
  src/board_pose.cc
  src/point_views.cc
  src/wand_detection.cc
  src/wand_calibration.cc
  src/floor_calibration.cc
  src/floor_board_calibration.cc
  # intrinsics
  src/intrinsic_calibration.cc
  # extrinsics from boards
  src/board_extrinsics.cc
  # pictures
  src/calibration_pictures.cc
  src/raster_canvas.cc
)

opticap_add_library(calib
  SOURCES ${calib_sources}
  PUBLIC_DEPS opticap::core opticap::detect
  PRIVATE_DEPS opticap::io nlohmann_json::nlohmann_json Ceres::ceres opencv_core opencv_calib3d
)

opticap_add_test(calib session_layout_test SOURCES src/session_layout_test.cc DEPS opticap::calib)
opticap_add_test(calib intrinsic_calibration_test SOURCES src/intrinsic_calibration_test.cc
  DEPS opticap::calib opticap::synthetic Ceres::ceres opencv_core opencv_calib3d)
opticap_add_test(calib wand_detection_test SOURCES src/wand_detection_test.cc DEPS opticap::calib opticap::synthetic)
opticap_add_test(calib wand_calibration_test SOURCES src/wand_calibration_test.cc DEPS opticap::calib opticap::synthetic)
opticap_add_test(calib floor_calibration_test SOURCES src/floor_calibration_test.cc DEPS opticap::calib opticap::synthetic)
opticap_add_test(calib intrinsic_calibration_real_data_test SOURCES src/intrinsic_calibration_real_data_test.cc
  DEPS opticap::calib nlohmann_json::nlohmann_json LABELS real_data)
opticap_add_test(calib board_extrinsics_test SOURCES src/board_extrinsics_test.cc DEPS opticap::calib opticap::synthetic)
opticap_add_test(calib calibration_pictures_test SOURCES src/calibration_pictures_test.cc
  DEPS opticap::calib opticap::synthetic opencv_core opencv_imgcodecs)
opticap_add_test(calib floor_board_calibration_test SOURCES src/floor_board_calibration_test.cc
  DEPS opticap::calib opticap::synthetic)

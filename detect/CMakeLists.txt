opticap_add_library(detect
  SOURCES
    src/blob_detector.cc
    src/detect_capture.cc
    src/board_detector.cc
    src/aruco_board_detector.cc
  PUBLIC_DEPS opticap::core
  PRIVATE_DEPS opticap::io opencv_core opencv_imgproc opencv_calib3d opencv_aruco apriltag::apriltag
)

# The OpenCV pipeline DetectBlobs is compared with: one routine for the
# equality test here and the speed ratio in bench/blob_detect_bench.cc.
# Not part of opticap_detect, which does not depend on OpenCV.
add_library(opticap_detect_opencv_baseline STATIC EXCLUDE_FROM_ALL src/opencv_blob_baseline.cc)
target_include_directories(opticap_detect_opencv_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opticap_detect_opencv_baseline PUBLIC opticap::detect Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc)

opticap_add_test(detect blob_detector_test SOURCES src/blob_detector_test.cc
  DEPS opticap::detect opticap::synthetic)
opticap_add_test(detect blob_detector_opencv_test SOURCES src/blob_detector_opencv_test.cc
  DEPS opticap::detect opticap_detect_opencv_baseline opticap::synthetic)

# Board corners on rendered boards against the renderer's truth, and on the
# real photographs in OPTICAP_SHARED_DATA_DIR/calib against OpenCV 4.6's.
opticap_add_test(detect board_detector_test SOURCES src/board_detector_test.cc
  DEPS opticap::detect opticap::synthetic opticap::io nlohmann_json::nlohmann_json opencv_core opencv_imgproc
    opencv_calib3d)

# ChArUco boards and Kalibr-printed AprilGrids through OpenCV aruco, on
# rendered boards against the renderer's truth and on real photographs of a
# Kalibr grid in OPTICAP_SHARED_DATA_DIR/calib.
opticap_add_test(detect aruco_board_detector_test SOURCES src/aruco_board_detector_test.cc
  DEPS opticap::detect opticap::synthetic opencv_core opencv_imgproc opencv_calib3d opencv_aruco opencv_imgcodecs)

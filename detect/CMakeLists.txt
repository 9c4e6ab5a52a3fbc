opticap_add_library(detect
  SOURCES
    src/blob_detector.cc
    src/detect_capture.cc
  PUBLIC_DEPS opticap::core
  PRIVATE_DEPS opticap::io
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

opticap_add_library(detect
  SOURCES
    src/blob_detector.cc
    src/detect_capture.cc
  PUBLIC_DEPS opticap::core
  PRIVATE_DEPS opticap::io
)

opticap_add_test(detect blob_detector_test SOURCES src/blob_detector_test.cc
  DEPS opticap::detect opticap::synthetic)
opticap_add_test(detect blob_detector_opencv_test SOURCES src/blob_detector_opencv_test.cc
  DEPS opticap::detect opticap::synthetic opencv_core opencv_imgproc)

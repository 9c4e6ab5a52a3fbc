# Cross-module and command-line tests, run against the built `opticap`.
add_library(opticap_test_support STATIC run_command.cc csv_table.cc shared_data.cc take_score.cc)
target_include_directories(opticap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opticap_test_support PUBLIC GTest::gtest opticap::io)
target_compile_definitions(opticap_test_support
  PUBLIC OPTICAP_CLI_PATH="$<TARGET_FILE:opticap>"
  PRIVATE OPTICAP_SHARED_DATA_DIR="${OPTICAP_SHARED_DATA_DIR}")

function(opticap_add_cli_test name)
  opticap_add_test(tests ${name} SOURCES ${name}.cc
    DEPS opticap_test_support nlohmann_json::nlohmann_json Eigen3::Eigen ${ARGN})
  add_dependencies(tests_${name} opticap)
endfunction()

opticap_add_cli_test(cli_c3d_test)
opticap_add_cli_test(cli_bvh_test)
opticap_add_cli_test(cli_bad_input_test)
opticap_add_cli_test(cli_rig_test opticap::synthetic opticap::io)
opticap_add_cli_test(cli_toml_info_test opticap::io)
opticap_add_cli_test(cli_synth_test opticap::io)
opticap_add_cli_test(cli_detect_test opticap::io)
opticap_add_cli_test(cli_calibrate_test opticap::io)
opticap_add_cli_test(cli_reconstruct_test opticap::synthetic opticap::io)
opticap_add_cli_test(cli_solve_test opticap::synthetic opticap::io)

# core::Camera's projection against cv::projectPoints.
opticap_add_test(tests projection_opencv_test SOURCES projection_opencv_test.cc
  DEPS opticap::synthetic opencv_core opencv_calib3d)

# Reconstruction accuracy against the synthetic truth (synth → detect →
# reconstruct). Prefixed accuracy/ rather than tests/: end-to-end runs over
# whole takes, kept out of the sanitizer stage for its time.
opticap_add_test(accuracy reconstruct_accuracy_test SOURCES reconstruct_accuracy_test.cc
  DEPS opticap_test_support opticap::io nlohmann_json::nlohmann_json Eigen3::Eigen)
add_dependencies(accuracy_reconstruct_accuracy_test opticap)

# Rig calibration against the synthetic truth (synth --scene calibration →
# calibrate; then the walk reconstructed with the calibrated rig).
opticap_add_test(accuracy calibration_accuracy_test SOURCES calibration_accuracy_test.cc
  DEPS opticap_test_support opticap::io nlohmann_json::nlohmann_json Eigen3::Eigen)
add_dependencies(accuracy_calibration_accuracy_test opticap)

# Rig calibration of real photographs against OpenCV's and mrcal's results.
opticap_add_test(accuracy calibrate_real_data_test SOURCES calibrate_real_data_test.cc
  DEPS opticap_test_support opticap::io nlohmann_json::nlohmann_json Eigen3::Eigen LABELS real_data)
add_dependencies(accuracy_calibrate_real_data_test opticap)

# The skeleton solver on real takes: calibration and IK residuals against the goal.
opticap_add_test(accuracy solve_real_data_test SOURCES solve_real_data_test.cc
  DEPS opticap_test_support opticap::solve opticap::io LABELS real_data)

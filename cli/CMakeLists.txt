add_executable(opticap
  main.cc
  command_line.cc
  file_kind.cc
  info_command.cc
  c3d_info.cc
  bvh_info.cc
  rig_info.cc
  body_template_info.cc
  board_info.cc
  scene_info.cc
  recording_info.cc
  frame_recording_info.cc
  convert_command.cc
  synth_command.cc
  detect_command.cc
  calibrate_command.cc
  observation_recording_info.cc
  gap_fill_report.cc
  reconstruct_command.cc
  solve_command.cc
)
target_link_libraries(opticap PRIVATE opticap::io opticap::synthetic opticap::detect opticap::calib opticap::triangulate opticap::solve nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus)
# Eigen, nlohmann/json and the common std headers, parsed once for the
# executable rather than once per source (cmake/library_pch.h; each source
# still includes what it uses). -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON builds
# without.
target_precompile_headers(opticap PRIVATE ${PROJECT_SOURCE_DIR}/cmake/library_pch.h <nlohmann/json.hpp>)
opticap_unity_build(opticap)

# A small take written by opticap's own C3D writer, for the README's main job.
add_executable(opticap_sample_take sample_take_main.cc)
target_link_libraries(opticap_sample_take PRIVATE opticap::io)
set(OPTICAP_SAMPLE_TAKE ${PROJECT_BINARY_DIR}/sample/sample_take.c3d)
add_custom_command(
  OUTPUT ${OPTICAP_SAMPLE_TAKE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/sample
  COMMAND opticap_sample_take ${OPTICAP_SAMPLE_TAKE}
  DEPENDS opticap_sample_take
  COMMENT "Writing the sample take")
add_custom_target(sample_take ALL DEPENDS ${OPTICAP_SAMPLE_TAKE})

opticap_add_library(io
  SOURCES
    src/c3d_file.cc
    src/c3d_byte_order.cc
    src/c3d_byte_source.cc
    src/c3d_bytes.cc
    src/c3d_events.cc
    src/c3d_frame_decoder.cc
    src/c3d_frame_layout.cc
    src/c3d_header.cc
    src/c3d_parameter_section.cc
    src/c3d_parameter_values.cc
    src/c3d_preamble.cc
    src/c3d_reader.cc
    src/c3d_stream.cc
    src/c3d_trajectories.cc
    src/c3d_writer.cc
    src/csv_text.cc
    src/marker_csv.cc
    src/trc_writer.cc
    src/atomic_file.cc
    src/bvh_file.cc
    src/bvh_joint_csv.cc
    src/bvh_motion.cc
    src/bvh_reader.cc
    src/bvh_summary.cc
    src/bvh_units.cc
    src/bvh_up_axis.cc
    src/bvh_writer.cc
    src/board_file.cc
    src/calibration_object_file.cc
    src/body_template_file.cc
    src/rig_file.cc
    src/toml_document.cc
    src/rodrigues.cc
    src/image_file.cc
    src/crc32.cc
    src/frame_payload_codec.cc
    src/record_file.cc
    src/frame_recording.cc
    src/observation_recording.cc
    src/observation_frames.cc
  PUBLIC_DEPS opticap::core
  PRIVATE_DEPS tomlplusplus::tomlplusplus opencv_core PNG::PNG JPEG::JPEG
)

# jpeglib.h defines macros with common names (LOCAL, GLOBAL, EXTERN, FAR,
# TRUE) that must not reach the other sources of a unity batch.
set_source_files_properties(src/image_file.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# The tests share io_test_support (fresh folders, file text, C3D parameter
# builders, sample comparisons); the reader's tests also c3d_test_file_builder.
opticap_add_test_support(opticap_io_test_support SOURCES src/io_test_support.cc src/c3d_test_file_builder.cc
  DEPS opticap::io)

# C3D reader: unit tests on hand-built files, and checks against the
# reference summaries of the real files in OPTICAP_SHARED_DATA_DIR/c3d.
opticap_add_test(io c3d_reader_test
  SOURCES src/c3d_reader_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io c3d_byte_order_test
  SOURCES src/c3d_byte_order_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io c3d_frame_decoder_test
  SOURCES src/c3d_frame_decoder_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io c3d_stream_test
  SOURCES src/c3d_stream_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io c3d_reference_test
  SOURCES src/c3d_reference_test.cc src/c3d_test_sha256.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)

# C3D writer, trajectory conversion, CSV and TRC export: synthetic files and
# real-file round trips (OPTICAP_SHARED_DATA_DIR/c3d).
opticap_add_test(io c3d_writer_test SOURCES src/c3d_writer_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io c3d_trajectories_test SOURCES src/c3d_trajectories_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io marker_csv_test SOURCES src/marker_csv_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)
opticap_add_test(io trc_writer_test SOURCES src/trc_writer_test.cc
  DEPS opticap::io opticap_io_test_support nlohmann_json::nlohmann_json)

# BVH reader, conversion to skeleton and motion, writer, joint-position CSV,
# summary; checks against Blender's importer on the real files in
# OPTICAP_SHARED_DATA_DIR/bvh.
opticap_add_test(io bvh_reader_test SOURCES src/bvh_reader_test.cc DEPS opticap::io opticap_io_test_support)
opticap_add_test(io bvh_motion_test SOURCES src/bvh_motion_test.cc DEPS opticap::io opticap_io_test_support)
opticap_add_test(io bvh_writer_test SOURCES src/bvh_writer_test.cc DEPS opticap::io opticap_io_test_support)
opticap_add_test(io bvh_joint_csv_test SOURCES src/bvh_joint_csv_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io bvh_summary_test SOURCES src/bvh_summary_test.cc DEPS opticap::io opticap_io_test_support)
opticap_add_test(io bvh_reference_test SOURCES src/bvh_reference_test.cc
  DEPS opticap::io opticap_io_test_support LABELS real_data)

# Calibration board file (board.toml): round trips and bad input.
opticap_add_test(io board_file_test SOURCES src/board_file_test.cc DEPS opticap::io opticap_io_test_support)

# Body template file (skeleton, marker set, capsules): round trips of the
# built-in templates, bad input, labels against the real CMU and HDM05 takes.
opticap_add_test(io body_template_file_test SOURCES src/body_template_file_test.cc
  DEPS opticap::io opticap_io_test_support)

# Rig file (TOML, anipose/Pose2Sim layout; OpenCV YAML export), Rodrigues
# vectors against cv::Rodrigues, image files, frame recordings.
opticap_add_test(io rig_file_test SOURCES src/rig_file_test.cc
  DEPS opticap::io opticap_io_test_support opencv_core)
opticap_add_test(io rodrigues_test SOURCES src/rodrigues_test.cc DEPS opticap::io opencv_core opencv_calib3d)
opticap_add_test(io image_file_test SOURCES src/image_file_test.cc
  DEPS opticap::io opticap_io_test_support opencv_core opencv_imgcodecs ZLIB::ZLIB JPEG::JPEG)
opticap_add_test(io frame_payload_codec_test SOURCES src/frame_payload_codec_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io record_file_test SOURCES src/record_file_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io frame_recording_test SOURCES src/frame_recording_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io observation_recording_test SOURCES src/observation_recording_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io observation_frames_test SOURCES src/observation_frames_test.cc
  DEPS opticap::io opticap_io_test_support)
opticap_add_test(io calibration_object_file_test SOURCES src/calibration_object_file_test.cc
  DEPS opticap::io opticap_io_test_support)

# libFuzzer targets for the io parsers. Needs clang; the top-level
# CMakeLists.txt adds this folder when OPTICAP_FUZZ is ON (with
# OPTICAP_SANITIZE for ASan/UBSan):
#   CXX=clang++ cmake -S . -B build-fuzz -DOPTICAP_FUZZ=ON -DOPTICAP_SANITIZE=ON
# Each fuzzer is one <name>.cc and one CTest entry io/<name>: a bounded run
# from a seed corpus put together at test time.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OPTICAP_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()

# Coverage feedback from the code under test.
target_compile_options(opticap_io PRIVATE -fsanitize=fuzzer-no-link)
target_compile_options(opticap_core PRIVATE -fsanitize=fuzzer-no-link)

set(OPTICAP_FUZZ_ARGS -runs=20000 -max_len=65536 -max_total_time=60 -timeout=10
    -rss_limit_mb=2048 -malloc_limit_mb=1024)

# opticap_add_fuzzer(<name> [SEED_SCRIPT <script.cmake>] [SEED_DIR <dir>] [DICT <file>]
#                    [FOLDER <test prefix>] [DEPS <targets>...])
#   SEED_SCRIPT  run with cmake -P -DSEED_DIR=... -DDATA_DIR=<shared data> to
#                fill the seed folder (e.g. from OPTICAP_SHARED_DATA_DIR)
#   SEED_DIR     a folder of seeds kept in the source tree
#   DICT         a libFuzzer dictionary
#   FOLDER       the CTest name prefix (default io); DEPS what it links
#                (default opticap::io)
function(opticap_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SEED_SCRIPT;SEED_DIR;DICT;FOLDER" "DEPS" ${ARGN})
  if(NOT ARG_FOLDER)
    set(ARG_FOLDER io)
  endif()
  if(NOT ARG_DEPS)
    set(ARG_DEPS opticap::io)
  endif()
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/io/fuzz)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)

  set(seeds ${CMAKE_CURRENT_BINARY_DIR}/${name}_seeds)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  if(ARG_SEED_SCRIPT)
    add_test(NAME ${ARG_FOLDER}/${name}_seeds
      COMMAND ${CMAKE_COMMAND} -DSEED_DIR=${seeds} -DCORPUS_DIR=${corpus}
              -DDATA_DIR=${OPTICAP_SHARED_DATA_DIR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_SEED_SCRIPT})
  else()
    add_test(NAME ${ARG_FOLDER}/${name}_seeds COMMAND ${CMAKE_COMMAND} -E make_directory ${seeds} ${corpus})
  endif()
  set_tests_properties(${ARG_FOLDER}/${name}_seeds PROPERTIES FIXTURES_SETUP ${name}_seeds LABELS "${ARG_FOLDER};fuzz")

  set(args ${OPTICAP_FUZZ_ARGS})
  if(ARG_DICT)
    list(APPEND args -dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  set(folders ${corpus} ${seeds})
  if(ARG_SEED_DIR)
    list(APPEND folders ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_SEED_DIR})
  endif()
  add_test(NAME ${ARG_FOLDER}/${name} COMMAND $<TARGET_FILE:${name}> ${args} ${folders})
  set_tests_properties(${ARG_FOLDER}/${name} PROPERTIES
    FIXTURES_REQUIRED ${name}_seeds TIMEOUT 180 LABELS "${ARG_FOLDER};fuzz")
endfunction()

opticap_add_fuzzer(c3d_reader_fuzz SEED_SCRIPT make_c3d_seed_corpus.cmake)
opticap_add_fuzzer(bvh_reader_fuzz SEED_SCRIPT make_bvh_seed_corpus.cmake SEED_DIR bvh_corpus DICT bvh.dict)

# Rig files, body template files, frame and observation recordings: seeds
# kept in the source tree; short runs (a few seconds each) as their parsers
# are small.
block()
  set(OPTICAP_FUZZ_ARGS -runs=500000 -max_len=16384 -max_total_time=5 -timeout=10
      -rss_limit_mb=2048 -malloc_limit_mb=1024)
  opticap_add_fuzzer(rig_file_fuzz SEED_DIR rig_corpus DICT rig.dict)
  opticap_add_fuzzer(body_template_file_fuzz SEED_DIR body_template_corpus DICT body_template.dict)
  opticap_add_fuzzer(frame_recording_fuzz SEED_DIR frame_recording_corpus)
  opticap_add_fuzzer(observation_recording_fuzz SEED_DIR observation_recording_corpus)
  # PNG, PGM and JPEG (grey, colour, progressive) through ReadImageFile and
  # ReadGreyImageFile.
  opticap_add_fuzzer(image_file_fuzz SEED_DIR image_corpus)
endblock()

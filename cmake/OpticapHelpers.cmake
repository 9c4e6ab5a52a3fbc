# opticap_add_library(NAME dir SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Declares opticap_<dir> with alias opticap::<dir>; public headers live in
# <dir>/include/opticap/<dir>/.
function(opticap_add_library dir)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(opticap_${dir} ${ARG_SOURCES})
  add_library(opticap::${dir} ALIAS opticap_${dir})
  target_include_directories(opticap_${dir} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(opticap_${dir} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# opticap_add_test(dir name SOURCES ... DEPS ... [LABELS label])
# One GoogleTest executable per *_test.cc, registered as <dir>/<name>.
function(opticap_add_test dir name)
  cmake_parse_arguments(ARG "" "LABELS" "SOURCES;DEPS" ${ARGN})
  if(NOT OPTICAP_BUILD_TESTS)
    return()
  endif()
  set(target ${dir}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    OPTICAP_SHARED_DATA_DIR="${OPTICAP_SHARED_DATA_DIR}"
    OPTICAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # One label per test: the folder, or the LABELS given (e.g. real_data).
  # (gtest_discover_tests of CMake 3.25 flattens a list given in PROPERTIES,
  # so a test cannot carry two.)
  set(label ${dir})
  if(ARG_LABELS)
    set(label ${ARG_LABELS})
  endif()
  gtest_discover_tests(${target}
    TEST_PREFIX "${dir}/${name}."
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label})
endfunction()

# opticap_add_test_support(name SOURCES ... DEPS ...)
# A static library of code several test executables share (fixtures, file
# builders, test rigs), compiled once rather than once per test.
function(opticap_add_test_support name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT OPTICAP_BUILD_TESTS)
    return()
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} GTest::gtest GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    OPTICAP_SHARED_DATA_DIR="${OPTICAP_SHARED_DATA_DIR}"
    OPTICAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

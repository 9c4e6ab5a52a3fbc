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
  # With clang (the sanitizer build), Eigen and the common std headers are
  # precompiled once for the library (cmake/library_pch.h), each library with
  # its own flags. Making the header costs about what parsing it in four
  # sources does, so small libraries go without. Not with GCC: at -O3 it then
  # warns (-Warray-bounds, inside std::string) on io/src/c3d_preamble.cc,
  # which it does not without the precompiled header.
  list(LENGTH ARG_SOURCES source_count)
  if(source_count GREATER_EQUAL 8 AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_precompile_headers(opticap_${dir} PRIVATE ${PROJECT_SOURCE_DIR}/cmake/library_pch.h)
  endif()
  opticap_unity_build(opticap_${dir})
endfunction()

# opticap_unity_build(target)
# With OPTICAP_UNITY_BUILD, the target's sources compile in batches of up to
# eight, each batch one translation unit: the headers (Eigen, std, the
# project's own) are parsed and their templates instantiated once per batch
# rather than once per source. Sources a batch shares must not define the
# same name in an anonymous namespace; a source that cannot join a batch sets
# SKIP_UNITY_BUILD_INCLUSION, with the reason beside it.
function(opticap_unity_build target)
  if(OPTICAP_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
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
  opticap_test_compile_settings(${target})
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
  opticap_test_compile_settings(${name})
endfunction()

# opticap_add_test_pch()
# Declares opticap_test_pch, which precompiles cmake/test_pch.h (GoogleTest,
# Eigen, common std headers) once per build tree; the targets of
# opticap_add_test and opticap_add_test_support reuse that one header rather
# than parsing those headers again in every test file.
# Configure with -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON to build without it
# (e.g. to check that each test file includes what it uses).
function(opticap_add_test_pch)
  if(NOT OPTICAP_BUILD_TESTS)
    return()
  endif()
  add_library(opticap_test_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/test_pch.cc)
  target_link_libraries(opticap_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen)
  opticap_test_compile_settings(opticap_test_pch)
endfunction()

# opticap_test_compile_settings(target)
# What every test target compiles with. A precompiled header is only valid
# with the flags and macros it was made with, so opticap_test_pch and the
# targets reusing it all get theirs here. Where they differ, clang stops with
# an error; GCC would fall back to parsing the headers, silently but for
# -Winvalid-pch, which is made an error too.
function(opticap_test_compile_settings target)
  target_compile_definitions(${target} PRIVATE
    OPTICAP_SHARED_DATA_DIR="${OPTICAP_SHARED_DATA_DIR}"
    OPTICAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Test code at -O1 in Release: it compiles in about 70% of the time of -O3,
  # and the tests run as fast, their time being spent in the libraries they
  # call, which stay at -O3.
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1> $<$<CXX_COMPILER_ID:GNU>:-Werror=invalid-pch>)
  if(target STREQUAL "opticap_test_pch")
    target_precompile_headers(opticap_test_pch PRIVATE ${PROJECT_SOURCE_DIR}/cmake/test_pch.h)
  else()
    target_precompile_headers(${target} REUSE_FROM opticap_test_pch)
  endif()
endfunction()

cmake_minimum_required(VERSION 3.25)
project(opticap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OPTICAP_BUILD_TESTS "Build the test suite" ON)
option(OPTICAP_BUILD_BENCH "Build the benchmarks" ON)
option(OPTICAP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(OPTICAP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# The libraries and `opticap` compile their sources in batches (unity build,
# opticap_unity_build in cmake/OpticapHelpers.cmake), which about halves
# their compile time in a clean build such as CI's. On by default so that a
# name clash between two sources of a batch shows in every build, not first
# in CI. OFF compiles each source alone: quicker rebuilds after editing one
# file, and a check that each source includes what it uses.
option(OPTICAP_UNITY_BUILD "Compile the libraries' sources in batches" ON)

add_compile_options(-Wall -Wextra)
if(OPTICAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# lld links several times faster than GNU ld, which counts for the many test
# executables (the ASan ones most); scripts/install-deps.sh installs it.
option(OPTICAP_USE_LLD "Link with lld where the compiler can use it" ON)
if(OPTICAP_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld OPTICAP_HAVE_LLD)
  if(OPTICAP_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(OpticapHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
# imgcodecs serves only the tests (an independent PNG reader to compare
# with). The libraries read and write PNG with libpng: imgcodecs brings ~140
# shared libraries (GDAL, GDCM, ...) into a program, ~0.2 CPU-s of dynamic
# loading at each start of `opticap`.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(PNG REQUIRED)
# JPEG reading (io::ReadImageFile): calibration photographs are JPEGs.
find_package(JPEG REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(glm REQUIRED)
find_package(apriltag REQUIRED)
find_package(Ceres 2.1 REQUIRED)

if(OPTICAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Real data shipped beside the repository (see ../shared/data/README.md).
set(OPTICAP_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder holding the real captures used by the tests")
# After OPTICAP_SHARED_DATA_DIR: the test header is made with it defined.
opticap_add_test_pch()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(synthetic)
add_subdirectory(detect)
add_subdirectory(calib)
add_subdirectory(triangulate)
add_subdirectory(solve)
add_subdirectory(cli)
if(OPTICAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(OPTICAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(OPTICAP_FUZZ)
  add_subdirectory(io/fuzz)
  add_subdirectory(synthetic/fuzz)
endif()

// The one source of opticap_test_pch (cmake/OpticapHelpers.cmake): CMake
// makes a precompiled header only for a target that compiles something, and
// this file gives it that; it compiles to an object with nothing in it.

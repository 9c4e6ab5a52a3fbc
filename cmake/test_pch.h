#pragma once
// The headers nearly every test file includes, precompiled once per build
// tree (target opticap_test_pch in cmake/OpticapHelpers.cmake) and reused by
// every test executable and test-support library, so that GoogleTest and
// Eigen are parsed once rather than once per test file. Each test file still
// includes what it uses. nlohmann/json and gmock stay out: few test files use
// them, and GCC reads the whole precompiled header into every compilation,
// which costs the others more than those few save.

#include "library_pch.h"

#include <bit>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <set>

#include <gtest/gtest.h>

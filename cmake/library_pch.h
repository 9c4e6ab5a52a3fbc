#pragma once
// The headers most library sources include, precompiled once per library in
// clang builds (opticap_add_library in cmake/OpticapHelpers.cmake) so that
// Eigen and the common std headers are parsed once per library rather than
// once per source file; the test header (test_pch.h) starts with them too.
// Each source still includes what it uses.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

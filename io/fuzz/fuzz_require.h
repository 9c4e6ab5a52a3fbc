#pragma once
// The fuzz targets' check of an invariant: a broken one aborts, which
// libFuzzer reports with the input that broke it.

#include <cstdlib>

namespace opticap::fuzz {

inline void Require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace opticap::fuzz

#pragma once
// Φ(z), the standard normal distribution's cumulative distribution function:
// the fraction of a unit Gaussian below z.

#include <cmath>

namespace opticap::synthetic {

inline double StandardNormalCdf(double z) { return 0.5 * std::erfc(-z * 0.70710678118654752440); }  // 1/√2

}  // namespace opticap::synthetic

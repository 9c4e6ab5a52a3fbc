#pragma once
// The dark background of a sensor image and its read noise, filled at close
// to memory speed.
//
// With noise, each pixel is round(dark + read noise) in grey levels, the
// read noise Gaussian (its distribution is exact to 1/65536 in probability,
// through a quantile table of 65536 grey levels, so the tails end near
// ±4.3 sigma). A pool of 2^17 such pixels (at least four rows) is drawn
// per image, and each image row is a copy of a stretch of the pool starting
// at a random offset. Rows are independent of each other; within a frame a
// pool pixel recurs about (width × height / 2^17) times, in different rows
// and columns, which a blob detector cannot tell from fresh noise.

#include "opticap/core/image.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

// Fills the whole image with background_level (a fraction of full scale),
// plus Gaussian read noise of standard deviation noise_sigma (fraction of
// full scale) when `noise`, drawn from `random`.
void FillBackground(double background_level, bool noise, double noise_sigma, SeededRandom& random,
                    core::Image& image);

}  // namespace opticap::synthetic

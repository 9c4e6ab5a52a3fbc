#pragma once
// Linear assignment: pair rows with columns, each used at most once, so that
// the total cost of the pairs is least (the Hungarian method). The tracker
// uses it to hand unclaimed points to live tracks.

#include <vector>

#include <Eigen/Core>

namespace opticap::triangulate {

// For each row of `cost`, the column it is paired with, or -1. Exactly
// min(rows, cols) pairs are made and their summed cost is minimal; a caller
// that allows "no pair" gives such pairs a cost of 0 and negative costs to
// the pairs it wants, then drops the zero-cost pairs from the answer.
// Throws core::Error when a cost is not finite. O(n² m) for n = min(rows,
// cols), m = max(rows, cols).
std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost);

}  // namespace opticap::triangulate

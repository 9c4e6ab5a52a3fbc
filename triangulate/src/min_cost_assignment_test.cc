#include "opticap/triangulate/min_cost_assignment.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

double TotalCost(const Eigen::MatrixXd& cost, const std::vector<int>& col_of_row) {
  double total = 0.0;
  for (std::size_t row = 0; row < col_of_row.size(); ++row) {
    if (col_of_row[row] >= 0) total += cost(static_cast<Eigen::Index>(row), col_of_row[row]);
  }
  return total;
}

// The least total over every way of pairing min(rows, cols) rows with
// distinct columns, by enumerating column permutations.
double BruteForceMinimum(const Eigen::MatrixXd& cost) {
  const bool transpose = cost.rows() > cost.cols();
  const Eigen::MatrixXd wide = transpose ? Eigen::MatrixXd(cost.transpose()) : cost;
  std::vector<int> cols(static_cast<std::size_t>(wide.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0.0;
    for (Eigen::Index row = 0; row < wide.rows(); ++row) total += wide(row, cols[static_cast<std::size_t>(row)]);
    best = std::min(best, total);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(MinCostAssignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> value(-5.0, 5.0);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::MatrixXd cost(size(random), size(random));
    for (Eigen::Index i = 0; i < cost.size(); ++i) cost(i) = value(random);
    const std::vector<int> col_of_row = MinCostAssignment(cost);
    ASSERT_EQ(col_of_row.size(), static_cast<std::size_t>(cost.rows()));
    std::vector<int> used;
    for (int col : col_of_row) {
      if (col >= 0) used.push_back(col);
    }
    ASSERT_EQ(used.size(), static_cast<std::size_t>(std::min(cost.rows(), cost.cols())));
    std::sort(used.begin(), used.end());
    EXPECT_EQ(std::adjacent_find(used.begin(), used.end()), used.end()) << "a column used twice";
    EXPECT_NEAR(TotalCost(cost, col_of_row), BruteForceMinimum(cost), 1e-9) << "trial " << trial;
  }
}

TEST(MinCostAssignment, PrefersTheGlobalOptimumToTheGreedyChoice) {
  // Greedy best-first would take (0,0) = 1 and then be left with (1,1) = 10.
  Eigen::MatrixXd cost(2, 2);
  cost << 1.0, 2.0,
          2.0, 10.0;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{1, 0}));
}

TEST(MinCostAssignment, EmptyAndInvalidInput) {
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(3, 0)), (std::vector<int>{-1, -1, -1}));
  EXPECT_TRUE(MinCostAssignment(Eigen::MatrixXd(0, 4)).empty());
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(2, 2);
  cost(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MinCostAssignment(cost), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate

#include "opticap/triangulate/min_cost_assignment.h"

#include <algorithm>
#include <limits>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

// Shortest augmenting paths with row and column potentials, for a matrix
// with no more rows than columns: row i is added by growing a tree of
// tight edges from it (Dijkstra on reduced costs) until it reaches a free
// column, then the path is flipped. Index 0 is the virtual start column.
std::vector<int> AssignRowsToColumns(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  std::vector<double> row_potential(static_cast<std::size_t>(rows) + 1, 0.0);
  std::vector<double> col_potential(static_cast<std::size_t>(cols) + 1, 0.0);
  std::vector<int> row_of_col(static_cast<std::size_t>(cols) + 1, 0);  // 1-based row; 0 = free
  std::vector<int> previous_col(static_cast<std::size_t>(cols) + 1, 0);
  std::vector<double> slack(static_cast<std::size_t>(cols) + 1);
  std::vector<char> in_tree(static_cast<std::size_t>(cols) + 1);

  for (int row = 1; row <= rows; ++row) {
    row_of_col[0] = row;
    int col = 0;
    std::fill(slack.begin(), slack.end(), kInfinity);
    std::fill(in_tree.begin(), in_tree.end(), 0);
    do {
      in_tree[static_cast<std::size_t>(col)] = 1;
      const int tree_row = row_of_col[static_cast<std::size_t>(col)];
      double delta = kInfinity;
      int next_col = 0;
      for (int j = 1; j <= cols; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (in_tree[uj]) continue;
        const double reduced = cost(tree_row - 1, j - 1) - row_potential[static_cast<std::size_t>(tree_row)] -
                               col_potential[uj];
        if (reduced < slack[uj]) {
          slack[uj] = reduced;
          previous_col[uj] = col;
        }
        if (slack[uj] < delta) {
          delta = slack[uj];
          next_col = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (in_tree[uj]) {
          row_potential[static_cast<std::size_t>(row_of_col[uj])] += delta;
          col_potential[uj] -= delta;
        } else {
          slack[uj] -= delta;
        }
      }
      col = next_col;
    } while (row_of_col[static_cast<std::size_t>(col)] != 0);
    // Flip the augmenting path back to the start.
    do {
      const int before = previous_col[static_cast<std::size_t>(col)];
      row_of_col[static_cast<std::size_t>(col)] = row_of_col[static_cast<std::size_t>(before)];
      col = before;
    } while (col != 0);
  }

  std::vector<int> col_of_row(static_cast<std::size_t>(rows), -1);
  for (int j = 1; j <= cols; ++j) {
    const int row = row_of_col[static_cast<std::size_t>(j)];
    if (row != 0) col_of_row[static_cast<std::size_t>(row - 1)] = j - 1;
  }
  return col_of_row;
}

}  // namespace

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost) {
  if (!cost.allFinite()) throw core::Error("assignment: every cost must be finite");
  if (cost.rows() == 0 || cost.cols() == 0) return std::vector<int>(static_cast<std::size_t>(cost.rows()), -1);
  if (cost.rows() <= cost.cols()) return AssignRowsToColumns(cost);
  const std::vector<int> row_of_col = AssignRowsToColumns(cost.transpose());
  std::vector<int> col_of_row(static_cast<std::size_t>(cost.rows()), -1);
  for (std::size_t col = 0; col < row_of_col.size(); ++col) {
    col_of_row[static_cast<std::size_t>(row_of_col[col])] = static_cast<int>(col);
  }
  return col_of_row;
}

}  // namespace opticap::triangulate

#pragma once
// Dense travel-cost matrix the route solvers take (STYLE.md rule 3: the solvers see cost(i, j)
// only). Node 0 is the robot / start; costs are travel times in seconds for the planner (any
// consistent unit for TSPLIB instances). Asymmetric matrices are allowed.

#include <string_view>
#include <vector>

namespace stem::route {

class CostMatrix {
 public:
  CostMatrix() = default;
  /// n x n matrix filled with `fill`; n >= 0.
  explicit CostMatrix(int n, double fill = 0.0);
  /// Row-major data of an n x n matrix; throws stem::Error unless data.size() == n * n.
  CostMatrix(int n, std::vector<double> row_major);
  /// Builds from rows; throws stem::Error naming the row unless the rows form a square matrix.
  static CostMatrix fromRows(const std::vector<std::vector<double>>& rows);

  int size() const { return n_; }
  /// Cost of travelling from node `from` to node `to` (row = from).
  double operator()(int from, int to) const { return data_[index(from, to)]; }
  double& operator()(int from, int to) { return data_[index(from, to)]; }
  const std::vector<double>& data() const { return data_; }

  /// Throws stem::Error "<owner>.cost(i, j) = v: must be finite and >= 0" for the first bad entry
  /// (the diagonal is checked too).
  void validate(std::string_view owner = "CostMatrix") const;
  /// True when |c(i, j) - c(j, i)| <= tolerance for all pairs.
  bool isSymmetric(double tolerance = 0.0) const;

 private:
  std::size_t index(int from, int to) const {
    return static_cast<std::size_t>(from) * static_cast<std::size_t>(n_) +
           static_cast<std::size_t>(to);
  }
  int n_ = 0;
  std::vector<double> data_;
};

}  // namespace stem::route

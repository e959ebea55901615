#include "stem/route/cost_matrix.h"

#include <cmath>

#include "stem/core/error.h"

namespace stem::route {

CostMatrix::CostMatrix(int n, double fill) {
  if (n < 0) fail("CostMatrix: size = ", n, ": must be >= 0");
  n_ = n;
  data_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), fill);
}

CostMatrix::CostMatrix(int n, std::vector<double> row_major) {
  if (n < 0) fail("CostMatrix: size = ", n, ": must be >= 0");
  const std::size_t expected = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  if (row_major.size() != expected) {
    fail("CostMatrix: ", row_major.size(), " values for a ", n, " x ", n,
         " matrix: must be exactly ", expected);
  }
  n_ = n;
  data_ = std::move(row_major);
}

CostMatrix CostMatrix::fromRows(const std::vector<std::vector<double>>& rows) {
  const int n = static_cast<int>(rows.size());
  CostMatrix matrix(n);
  for (int i = 0; i < n; ++i) {
    if (static_cast<int>(rows[static_cast<std::size_t>(i)].size()) != n) {
      fail("CostMatrix: row ", i, " has ", rows[static_cast<std::size_t>(i)].size(),
           " entries: the matrix must be square (", n, " x ", n, ")");
    }
    for (int j = 0; j < n; ++j)
      matrix(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  }
  return matrix;
}

void CostMatrix::validate(std::string_view owner) const {
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) {
      const double c = (*this)(i, j);
      if (!std::isfinite(c) || c < 0.0) {
        fail(owner, ".cost(", i, ", ", j, ") = ", c, ": must be finite and >= 0");
      }
    }
  }
}

bool CostMatrix::isSymmetric(double tolerance) const {
  for (int i = 0; i < n_; ++i) {
    for (int j = i + 1; j < n_; ++j) {
      if (std::abs((*this)(i, j) - (*this)(j, i)) > tolerance) return false;
    }
  }
  return true;
}

}  // namespace stem::route

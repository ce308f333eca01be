#pragma once
// |L⁻¹ b|² for a small lower-triangular L (one Gaussian's Mahalanobis term), by forward substitution written
// out: at the sizes of a query (d ≤ ~20) it costs less than Eigen's triangular solver and its temporaries.

#include <Eigen/Core>

namespace tipgrasp::learning::detail {

/// b_i = residual(i); y = L⁻¹ b is written to y[0..d) (scratch of at least d entries); returns |y|².
template <class Residual>
double forwardSubstitutionSquaredNorm(const Eigen::MatrixXd& L, Residual&& residual, double* y) {
  double y2 = 0;
  for (Eigen::Index i = 0; i < L.rows(); ++i) {
    double v = residual(i);
    for (Eigen::Index j = 0; j < i; ++j) v -= L(i, j) * y[j];
    y[i] = v / L(i, i);
    y2 += y[i] * y[i];
  }
  return y2;
}

}  // namespace tipgrasp::learning::detail

#pragma once
// |L⁻¹ b|² for a small lower-triangular L (one Gaussian's Mahalanobis term) with L⁻¹ computed once, when the
// Gaussian is made: at the sizes of a query (d ≤ ~20) the product, written out over L⁻¹'s lower triangle,
// has no chain of divisions (forward substitution's, each waiting on the last) and costs less than Eigen's
// triangular solver and its temporaries.

#include <Eigen/Core>

namespace tipgrasp::learning::detail {

/// L⁻¹ of a lower-triangular L with a positive diagonal (a Cholesky factor); lower-triangular too.
inline Eigen::MatrixXd lowerTriangularInverse(const Eigen::MatrixXd& L) {
  Eigen::MatrixXd L_inv = Eigen::MatrixXd::Identity(L.rows(), L.cols());
  L.triangularView<Eigen::Lower>().solveInPlace(L_inv);
  return L_inv.triangularView<Eigen::Lower>();
}

/// b_j = residual(j); y = L⁻¹ b is written to y[0..d) (scratch of at least d entries), L_inv = L⁻¹ as
/// lowerTriangularInverse gives it; returns |y|².
template <class Residual>
double whitenedSquaredNorm(const Eigen::MatrixXd& L_inv, Residual&& residual, double* y) {
  const Eigen::Index d = L_inv.rows();
  for (Eigen::Index i = 0; i < d; ++i) y[i] = 0.0;
  for (Eigen::Index j = 0; j < d; ++j) {  // column j of L⁻¹ (column-major), its lower part
    const double b = residual(j);
    const double* column = L_inv.data() + j * d;
    for (Eigen::Index i = j; i < d; ++i) y[i] += column[i] * b;
  }
  double y2 = 0;
  for (Eigen::Index i = 0; i < d; ++i) y2 += y[i] * y[i];
  return y2;
}

}  // namespace tipgrasp::learning::detail

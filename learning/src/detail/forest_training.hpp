#pragma once
// Growing one tree of the regression forest (internal to learning/: RegressionForest::train calls it per
// tree).
#include <Eigen/Core>
#include <vector>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/learning/regression_forest.hpp"

namespace tipgrasp::learning::detail {

// One tree over the columns `idx` (with repeats: a bootstrap) of Z = [X; 1; Y], X of D inputs and Y of d
// outputs per column, grown with `options` and its own generator.
RegressionForest::Tree growTree(const Eigen::MatrixXd& Z, int D, int d,
                                const RegressionForestOptions& options, Rng rng, std::vector<int> idx);

// A leaf's terms derived from its L (made or loaded): log det L, L⁻¹ and tr Σ.
void deriveFromCholesky(RegressionForest::Leaf& leaf);

}  // namespace tipgrasp::learning::detail

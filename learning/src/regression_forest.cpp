#include "tipgrasp/learning/regression_forest.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/forest_training.hpp"
#include "detail/parallel.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::learning {
namespace {

const double kLog2Pi = std::log(2.0 * std::numbers::pi);

}  // namespace

Json toJson(const RegressionForestOptions& o) {
  return Json{{"num_trees", o.num_trees},
              {"max_depth", o.max_depth},
              {"min_samples_split", o.min_samples_split},
              {"min_samples_leaf", o.min_samples_leaf},
              {"features_per_split", o.features_per_split},
              {"thresholds_per_feature", o.thresholds_per_feature},
              {"split_samples", o.split_samples},
              {"bootstrap", o.bootstrap},
              {"prior_precision", o.prior_precision},
              {"noise_floor", o.noise_floor}};
}

std::shared_ptr<const RegressionForest> RegressionForest::train(const Eigen::MatrixXd& X,
                                                                const Eigen::MatrixXd& Y,
                                                                const RegressionForestOptions& o, Rng& rng) {
  if (X.cols() != Y.cols() || X.rows() < 1 || Y.rows() < 1)
    throw InvalidArgument(describeMismatch(
        "RegressionForest::train", "inputs and outputs with equal sample counts",
        std::to_string(X.cols()) + " inputs of dimension " + std::to_string(X.rows()) + ", " +
            std::to_string(Y.cols()) + " outputs of dimension " + std::to_string(Y.rows())));
  if (!X.allFinite() || !Y.allFinite())
    throw InvalidArgument(
        describeMismatch("RegressionForest::train", "finite samples", "NaN or infinite values"));
  if (o.num_trees < 1 || o.max_depth < 0 || o.min_samples_split < 2 || o.min_samples_leaf < 1 ||
      o.thresholds_per_feature < 1 || o.features_per_split < 0 || !(o.prior_precision > 0) ||
      !(o.noise_floor > 0) || o.split_samples < 0 ||
      (o.split_samples > 0 && o.split_samples < 2 * o.min_samples_leaf))
    throw InvalidArgument(
        describeMismatch("RegressionForestOptions",
                         "positive counts, split_samples 0 or ≥ 2 min_samples_leaf, λ > 0, noise floor > 0",
                         toJson(o).dump()));
  if (X.cols() < o.min_samples_split)
    throw InvalidArgument(
        describeMismatch("RegressionForest::train",
                         "at least min_samples_split = " + std::to_string(o.min_samples_split) + " samples",
                         std::to_string(X.cols())));
  const struct {
    int D, d;
    int P() const { return D + 1 + d; }
  } s{static_cast<int>(X.rows()), static_cast<int>(Y.rows())};
  Eigen::MatrixXd Z(s.P(), X.cols());
  Z.topRows(s.D) = X;
  Z.row(s.D).setOnes();
  Z.bottomRows(s.d) = Y;
  std::shared_ptr<RegressionForest> forest(new RegressionForest());
  forest->options_ = o;
  forest->input_dim_ = s.D;
  forest->output_dim_ = s.d;
  forest->trees_.resize(static_cast<std::size_t>(o.num_trees));
  std::vector<std::uint64_t> seeds;
  for (int t = 0; t < o.num_trees; ++t) seeds.push_back(rng.nextSeed());
  const auto N = static_cast<std::uint64_t>(X.cols());
  detail::forEachIndex(static_cast<std::size_t>(o.num_trees), [&](std::size_t t) {
    Rng tree_rng(seeds[t]);
    std::vector<int> idx(N);
    for (std::uint64_t i = 0; i < N; ++i)
      idx[i] = static_cast<int>(o.bootstrap ? tree_rng.uniformIndex(N) : i);
    forest->trees_[t] = detail::growTree(Z, s.D, s.d, o, Rng(tree_rng.nextSeed()), std::move(idx));
  });
  return forest;
}

std::size_t RegressionForest::numLeaves() const {
  std::size_t n = 0;
  for (const auto& t : trees_) n += t.leaves.size();
  return n;
}

const RegressionForest::Leaf& RegressionForest::leafOf(const Tree& tree, const Eigen::VectorXd& x) const {
  int i = 0;
  while (tree.nodes[static_cast<std::size_t>(i)].feature >= 0) {
    const auto& nd = tree.nodes[static_cast<std::size_t>(i)];
    i = x[nd.feature] < nd.threshold ? nd.left : nd.right;
  }
  return tree.leaves[static_cast<std::size_t>(tree.nodes[static_cast<std::size_t>(i)].leaf)];
}

std::vector<TreeGaussian> RegressionForest::treeGaussians(const Eigen::VectorXd& x) const {
  if (x.size() != input_dim_ || !x.allFinite())
    throw InvalidArgument(describeMismatch(
        "RegressionForest::predict", "a finite input of dimension " + std::to_string(input_dim_),
        "dimension " + std::to_string(x.size()) + (x.allFinite() ? "" : ", not finite")));
  Eigen::VectorXd phi(input_dim_ + 1);
  phi.head(input_dim_) = x;
  phi[input_dim_] = 1.0;
  std::vector<TreeGaussian> out;
  for (const auto& t : trees_) {
    const Leaf& leaf = leafOf(t, x);
    const double scale = 1.0 + phi.dot(leaf.A_inv * phi);
    out.push_back({leaf.W * phi, scale * leaf.L * leaf.L.transpose()});
  }
  return out;
}

namespace {

// predict()'s arithmetic over the trees' leaves, with the sizes P = D + 1 and d fixed at compile time where a
// hand's forest has them (Eigen::Dynamic otherwise): at these sizes Eigen unrolls the fixed-size products,
// and the loops of the dynamic ones cost more than their arithmetic (BM_RStarQuery). The leaves' matrices
// are viewed in place. L⁻¹ is stored whole with zeros above the diagonal, so L⁻¹ b is a plain product.
template <int P, int d>
void combineLeaves(const std::vector<const RegressionForest::Leaf*>& leaves, const Eigen::VectorXd& phi_in,
                   Eigen::Index d_rt, ForestPrediction& p) {
  using Vd = Eigen::Matrix<double, d, 1>;
  const Eigen::Index P_rt = phi_in.size();
  const Eigen::Map<const Eigen::Matrix<double, P, 1>> phi(phi_in.data(), P_rt);
  const int T = static_cast<int>(leaves.size());
  thread_local Eigen::MatrixXd mu_scratch;
  thread_local std::vector<double> scale, lp;
  mu_scratch.resize(d_rt, T);
  scale.resize(static_cast<std::size_t>(T));
  lp.resize(static_cast<std::size_t>(T));
  Vd mean = Vd::Zero(d_rt);
  double mean_variance = 0.0;
  for (int t = 0; t < T; ++t) {
    const auto& leaf = *leaves[static_cast<std::size_t>(t)];
    const Eigen::Map<const Eigen::Matrix<double, d, P>> W(leaf.W.data(), d_rt, P_rt);
    const Eigen::Map<const Eigen::Matrix<double, P, P>> A_inv(leaf.A_inv.data(), P_rt, P_rt);
    const Vd mu = W.lazyProduct(phi);
    mu_scratch.col(t) = mu;
    const double st = 1.0 + phi.dot(A_inv.lazyProduct(phi));
    scale[static_cast<std::size_t>(t)] = st;
    mean += mu;
    mean_variance += st * leaf.trace_sigma;
  }
  mean /= T;
  // log p(mean|x) = log (1/T) Σ_t N(mean | μ_t, s_t Σ_t), by log-sum-exp; L⁻¹(mean − μ_t) with the
  // leaf's L⁻¹.
  double mx = -std::numeric_limits<double>::infinity();
  for (int t = 0; t < T; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const auto& leaf = *leaves[ti];
    const Eigen::Map<const Eigen::Matrix<double, d, d>> L_inv(leaf.L_inv.data(), d_rt, d_rt);
    const Vd diff = mean - mu_scratch.col(t);
    const double y2 = L_inv.lazyProduct(diff).squaredNorm();
    const double st = scale[ti];
    lp[ti] = -0.5 * y2 / st - 0.5 * static_cast<double>(d_rt) * (kLog2Pi + std::log(st)) - leaf.log_det_L;
    mx = std::max(mx, lp[ti]);
  }
  double sum = 0;
  for (int t = 0; t < T; ++t) sum += std::exp(lp[static_cast<std::size_t>(t)] - mx);
  p.mean = mean;
  p.mean_variance = mean_variance / T;
  p.log_density = mx + std::log(sum / T);
}

}  // namespace

ForestPrediction RegressionForest::predict(const Eigen::VectorXd& x) const {
  if (x.size() != input_dim_ || !x.allFinite())
    throw InvalidArgument(describeMismatch(
        "RegressionForest::predict", "a finite input of dimension " + std::to_string(input_dim_),
        "dimension " + std::to_string(x.size()) + (x.allFinite() ? "" : ", not finite")));
  // Per-thread scratch (sized once): a query allocates nothing but its result.
  thread_local Eigen::VectorXd phi;
  thread_local std::vector<const Leaf*> leaves;
  const Eigen::Index D = input_dim_, d = output_dim_;
  phi.resize(D + 1);
  phi.head(D) = x;
  phi[D] = 1.0;
  leaves.resize(trees_.size());
  for (std::size_t t = 0; t < trees_.size(); ++t) leaves[t] = &leafOf(trees_[t], x);
  ForestPrediction p;
  // The SDH's (7 joints): R over its 6-entry code, R* over (code, r).
  if (d == 7 && D + 1 == 7)
    combineLeaves<7, 7>(leaves, phi, d, p);
  else if (d == 7 && D + 1 == 8)
    combineLeaves<8, 7>(leaves, phi, d, p);
  else
    combineLeaves<Eigen::Dynamic, Eigen::Dynamic>(leaves, phi, d, p);
  return p;
}

}  // namespace tipgrasp::learning

#pragma once
/// A regression forest with probabilistic linear leaves (paper Sec. III-C; Criminisi & Shotton, "Decision
/// Forests", ch. 5): input x ∈ R^D (a grasp code, or a code and r for R*), output y ∈ R^d (a hand
/// configuration).
///
/// - Each tree is grown on a bootstrap sample; a node tries `features_per_split` random input dimensions with
///   `thresholds_per_feature` thresholds drawn from its samples, and keeps the split of largest information
///   gain for continuous outputs: H(S) = ½ log det Σ_S, Σ_S the residual covariance of the linear model
///   fitted on S (on at most `split_samples` of a large node's samples).
/// - A leaf holds Bayesian linear regression y ~ N(W φ, Σ), φ = [x; 1], with a Gaussian prior of precision λ
///   on W: W = Σ y φᵀ (Σ φ φᵀ + λ I)⁻¹, and the predictive covariance Σ (1 + φᵀ (Σ φ φᵀ + λ I)⁻¹ φ), which
///   grows away from the leaf's data.
/// - The forest's posterior is the average of the trees' Gaussians (Eq. 8); its mean is Θ_γ (Eq. 9) and the
///   posterior density at that mean is R (Eq. 10).
///
/// Immutable after training; const methods are thread-safe.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"

namespace tipgrasp::learning {

struct RegressionForestOptions {
  /// T, the number of trees (paper: 10).
  int num_trees = 10;
  /// Maximum depth; the root has depth 0 (paper: 10).
  int max_depth = 10;
  /// A node with fewer samples is a leaf (paper: 20).
  int min_samples_split = 20;
  /// No split may leave a child with fewer samples.
  int min_samples_leaf = 10;
  /// Random input dimensions tried per node (0: all of them).
  int features_per_split = 0;
  /// Thresholds tried per dimension, drawn from the node's samples.
  int thresholds_per_feature = 12;
  /// A node with more samples than this chooses its split on this many of them, drawn with replacement
  /// (0: on all); the split then partitions all of them. 0 or ≥ 2 · min_samples_leaf; default 4096
  /// (evidence: bench/results/2026-12-24-forest-speed).
  int split_samples = 4096;
  /// Each tree trains on N samples drawn with replacement (false: all samples).
  bool bootstrap = true;
  /// λ, the prior precision of the leaves' regression weights (in units of 1/x²).
  double prior_precision = 1e-4;
  /// Added to every leaf's residual covariance diagonal (squared output units): a leaf that fits its samples
  /// exactly still has a proper Gaussian.
  double noise_floor = 1e-8;
};

Json toJson(const RegressionForestOptions& options);

/// The forest's answer for one input.
struct ForestPrediction {
  /// E[y|x], the mean of the averaged posterior (Eq. 9).
  Eigen::VectorXd mean;
  /// log p(mean | x) (Eq. 10, as a log-density in the output's units).
  double log_density = 0.0;
  /// Mean over the trees of their predictive variances' trace (squared output units): a spread summary.
  double mean_variance = 0.0;
};

/// One tree's predictive Gaussian (for tests and diagnostics).
struct TreeGaussian {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
};

class RegressionForest {
 public:
  /// Trains on X (D × N inputs) and Y (d × N outputs), trees in parallel on all cores; tree t uses a
  /// generator seeded from `rng` before any tree starts, so the result does not depend on scheduling. Throws
  /// InvalidArgument for mismatched sizes, non-finite values, N < min_samples_split, or bad options.
  static std::shared_ptr<const RegressionForest> train(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                                                       const RegressionForestOptions& options, Rng& rng);

  int inputDimension() const { return input_dim_; }
  int outputDimension() const { return output_dim_; }
  int numTrees() const { return static_cast<int>(trees_.size()); }
  const RegressionForestOptions& options() const { return options_; }
  /// Leaves over all trees.
  std::size_t numLeaves() const;

  /// Throws InvalidArgument if x has the wrong size or is not finite.
  ForestPrediction predict(const Eigen::VectorXd& x) const;
  /// The trees' Gaussians at x, in tree order.
  std::vector<TreeGaussian> treeGaussians(const Eigen::VectorXd& x) const;

  /// A self-contained, checksummed byte string (for the memory database); load() reverses it and throws
  /// InvalidArgument on corrupt or foreign bytes.
  std::vector<char> serialize() const;
  static std::shared_ptr<const RegressionForest> deserialize(std::vector<char> bytes);
  /// File versions of the same; save() throws FileError if the file cannot be written.
  void save(const std::filesystem::path& file) const;
  static std::shared_ptr<const RegressionForest> load(const std::filesystem::path& file);

  struct Node {
    int feature = -1;  ///< -1: leaf
    double threshold = 0;
    int left = -1, right = -1;  ///< children (x[feature] < threshold goes left)
    int leaf = -1;              ///< index into the tree's leaves
  };
  struct Leaf {
    Eigen::MatrixXd W;      ///< d × (D + 1)
    Eigen::MatrixXd A_inv;  ///< (D + 1) × (D + 1): (Σ φ φᵀ + λ I)⁻¹
    Eigen::MatrixXd L;      ///< lower Cholesky factor of the residual covariance Σ (d × d)
    double log_det_L = 0;   ///< Σ log diag(L)
    /// Derived from L when the leaf is made or loaded (not stored): L⁻¹ (lower) and tr Σ = |L|².
    Eigen::MatrixXd L_inv;
    double trace_sigma = 0;
    int num_samples = 0;
  };
  struct Tree {
    std::vector<Node> nodes;  ///< nodes[0] is the root
    std::vector<Leaf> leaves;
  };

 private:
  RegressionForest() = default;
  const Leaf& leafOf(const Tree& tree, const Eigen::VectorXd& x) const;
  RegressionForestOptions options_;
  int input_dim_ = 0, output_dim_ = 0;
  std::vector<Tree> trees_;
};

}  // namespace tipgrasp::learning

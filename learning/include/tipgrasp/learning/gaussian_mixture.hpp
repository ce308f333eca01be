#pragma once
/// Gaussian mixture models with full covariances: EM fitting and model selection by BIC (paper Algorithm 2),
/// the density p(Θ|Ω) and the closed form of Eq. 6's integral.
///
/// Data are d × N matrices (one sample per column), in the caller's units (radians for hand configurations).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"

namespace tipgrasp::learning {

/// An immutable mixture Ω = {π_k, μ_k, Σ_k}. Const methods are thread-safe.
class GaussianMixture {
 public:
  GaussianMixture() = default;
  /// Validates (weights ≥ 0 summing to 1 within 1e-9, equal dimensions, symmetric positive definite
  /// covariances) and factorizes. Throws InvalidArgument otherwise.
  GaussianMixture(Eigen::VectorXd weights, std::vector<Eigen::VectorXd> means,
                  std::vector<Eigen::MatrixXd> covariances);

  int dimension() const { return means_.empty() ? 0 : static_cast<int>(means_[0].size()); }
  int numComponents() const { return static_cast<int>(means_.size()); }
  const Eigen::VectorXd& weights() const { return weights_; }
  const std::vector<Eigen::VectorXd>& means() const { return means_; }
  const std::vector<Eigen::MatrixXd>& covariances() const { return covariances_; }

  /// log p(x|Ω) (log-sum-exp over the components). x has dimension().
  double logDensity(const Eigen::VectorXd& x) const;
  double density(const Eigen::VectorXd& x) const;
  /// log(π_k N(x | μ_k, Σ_k)) of columns [begin, begin + n) of X into out (m × n).
  void componentLogDensities(const Eigen::MatrixXd& X, Eigen::Index begin, Eigen::Index n,
                             Eigen::Ref<Eigen::MatrixXd> out) const;
  /// log p of every column of X (d × N), on all cores.
  Eigen::VectorXd logDensities(const Eigen::MatrixXd& X) const;
  /// ∫ N(Θ | c, v I) p(Θ|Ω) dΘ = Σ_k π_k N(c | μ_k, Σ_k + v I) (paper Eq. 6, closed form): v is the VARIANCE
  /// of the isotropic Gaussian around c (the paper's σ), > 0.
  double overlapWithIsotropicGaussian(const Eigen::VectorXd& c, double variance) const;
  /// Free parameters: (m − 1) + m d + m d (d + 1) / 2.
  int numFreeParameters() const;

  /// {"weights", "means", "covariances"} (row-major arrays).
  Json toJson() const;
  static GaussianMixture fromJson(const Json& j);

 private:
  Eigen::VectorXd weights_;
  std::vector<Eigen::VectorXd> means_;
  std::vector<Eigen::MatrixXd> covariances_;
  std::vector<Eigen::MatrixXd> cholesky_;          ///< lower L_k, Σ_k = L_k L_kᵀ
  std::vector<Eigen::MatrixXd> cholesky_inverse_;  ///< L_k⁻¹ (lower), for one-point queries
  std::vector<double> log_normalizer_;             ///< log π_k − d/2 log 2π − log det L_k
};

struct GmmFitOptions {
  /// EM stops after this many iterations (scikit-learn's max_iter).
  int max_iterations = 100;
  /// ... or when the mean log-likelihood per sample changes by less than this (scikit-learn's tol).
  double tolerance = 1e-3;
  /// Added to every covariance's diagonal (scikit-learn's reg_covar), in squared data units.
  double covariance_regularization = 1e-6;
  /// Independent seeded initializations (k-means++ then Lloyd); the best log-likelihood is kept (n_init).
  int restarts = 1;
  /// Lloyd iterations after k-means++ seeding, before EM.
  int kmeans_iterations = 10;
};

Json toJson(const GmmFitOptions& options);

struct GmmFitResult {
  GaussianMixture model;
  /// Σ_n log p(x_n|Ω) of the training data.
  double log_likelihood = 0.0;
  int iterations = 0;
  bool converged = false;
  /// −2 log L + (free parameters) log N.
  double bic = 0.0;
};

/// EM with m components on X (d × N, N ≥ m, finite). Deterministic for a given rng state, whatever the
/// number of cores. Throws InvalidArgument for bad data or options.
GmmFitResult fitGaussianMixture(const Eigen::MatrixXd& X, int num_components, const GmmFitOptions& options,
                                Rng& rng);

struct GmmSelection {
  /// The fit with the smallest BIC.
  GmmFitResult best;
  /// BIC of m = 1..max_components (index m − 1).
  std::vector<double> bic;
};

/// Algorithm 2: fits m = 1..max_components and keeps the smallest BIC.
GmmSelection selectGaussianMixtureByBic(const Eigen::MatrixXd& X, int max_components,
                                        const GmmFitOptions& options, Rng& rng);

}  // namespace tipgrasp::learning

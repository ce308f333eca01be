#pragma once
/// Dreaming (paper Algorithm 1): evolve the grasping manifold M_M towards the experiences M_E.
///
/// Bootstrap (M_M empty): M_M ← N_i uniform samples of C_free. Evolution: Ω ← the GMM over M_M with the m in
/// 1..m̂ of least BIC (Algorithm 2); for each Θ_E ∈ M_E draw
///   N_r = max(β |M_M| / |M_E| · (1/(ρ m) − Σ_k π_k N(Θ_E | μ_k, Σ_k + σ I)), 0)
/// samples of N(Θ_E, σ I), keeping only samples in C_free (Eq. 6 with its integral in closed form); then
/// M_M ← N_i samples drawn uniformly without replacement from S_n ∪ M_M.
///
/// σ: the paper calls σI a covariance; here σ is the VARIANCE of each joint (rad²), the paper's value π/36.

#include <Eigen/Core>
#include <numbers>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"
#include "tipgrasp/learning/gaussian_mixture.hpp"

namespace tipgrasp::learning {

struct DreamingOptions {
  /// N_i, the size of M_M (paper: 10^5).
  std::size_t manifold_samples = 100000;
  /// m̂, the largest number of GMM components tried.
  int max_components = 8;
  /// β, the evolution speed (paper: 1 balanced, 1.5 aggressive, 0.5 conservative).
  double beta = 1.0;
  /// ρ ≥ β, the relaxation (paper: 2).
  double rho = 2.0;
  /// σ, the variance (rad²) of the Gaussian around each experience (paper: π/36).
  double variance = std::numbers::pi / 36.0;
  /// EM settings of every GMM fit: two seeded initializations per m (the better likelihood is kept).
  GmmFitOptions gmm = [] {
    GmmFitOptions g;
    g.restarts = 2;
    return g;
  }();
  /// Draws allowed per requested sample around an experience before giving up on the rest (an experience at
  /// the edge of C_free).
  std::size_t max_draws_per_sample = 50;
};

Json toJson(const DreamingOptions& options);

struct DreamingResult {
  /// The new M_M (d × N_i).
  Eigen::MatrixXd manifold;
  bool bootstrap = false;
  /// |S_n|, the samples kept around the experiences.
  std::size_t new_samples = 0;
  /// N_r per experience (requested) and how many were kept (C_free).
  std::vector<std::size_t> requested, kept;
  /// The BIC-selected GMM (evolution only) and BIC per m.
  GaussianMixture gmm;
  std::vector<double> bic;
  /// Share of Gaussian draws rejected (outside limits or self-colliding).
  double rejection_rate = 0.0;
  /// Seconds: GMM fitting (all m), sampling, resampling (bootstrap: sampling only).
  double gmm_s = 0.0, sampling_s = 0.0, resampling_s = 0.0;
};

/// One dreaming phase. `manifold` is the current M_M (d × N, or 0 columns to bootstrap), `experiences` M_E
/// (d × |M_E|; may be empty, then the manifold is only resampled). Gaussian sampling runs on all cores with
/// generators seeded from `rng` up front: deterministic for a seed. Throws InvalidArgument for mismatched
/// dimensions, non-finite values or bad options; ModelError if C_free yields no bootstrap samples.
DreamingResult dream(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                     const Eigen::MatrixXd& manifold, const Eigen::MatrixXd& experiences,
                     const DreamingOptions& options, Rng& rng);

/// N_r of Eq. 6 for one experience (before rounding): β n_M / n_E (1/(ρ m) − overlap), not clipped at 0.
double requestedSamples(const GaussianMixture& gmm, const Eigen::VectorXd& experience,
                        std::size_t manifold_size, std::size_t num_experiences,
                        const DreamingOptions& options);

}  // namespace tipgrasp::learning

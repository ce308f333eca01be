#pragma once
/// The learned heuristics of the paper: R (Sec. III-C), a regression forest from grasp codes C(F(Θ)) to
/// configurations Θ trained on the grasping manifold M_M (Eq. 7), and R* (Sec. III-D), the same over
/// (C(γ), r) trained on the successful experiences M*_E (Eq. 12).
///
/// R*'s codes are those of the experiences' grasps γ, with the surface's normals, as the planner will ask
/// about them, not C(F(Θ)) with the pads' normals (which meet the surface at up to the validation's 45°):
/// the code's normal terms are where R*'s density is sharpest (evidence: bench/results/INDEX.md).
///
/// Score (how R enters Γ = Q + α R): the forest gives ℓ = log p(Θ_γ | C(γ)) (Eq. 10). A density in a 7-D
/// configuration space has no scale comparable to Q1, so the score is the density relative to that of a
/// typical training sample: R = p / (p + p_ref) = 1 / (1 + exp(ℓ_ref − ℓ)) ∈ (0, 1), with ℓ_ref the median of
/// ℓ over the training samples' own codes. R = 0.5 means "as reachable as a median manifold grasp"; a code
/// the forest cannot place (its leaves' predictive covariance grows away from their data) goes to 0. With Q1
/// of good grasps ~0.1–0.5 (λ = 1/r_max), α = 0.5 lets reachability move Γ by up to about one good grasp's
/// Q1.
///
/// R* is the whole objective when it plans (Γ = R*, Sec. III-D), never added to Q: its score is the log-ratio
/// ℓ − ℓ_ref itself, which keeps ranking candidates where the bounded R would saturate at 1. R*'s ℓ is the
/// joint log-density log p(Θ_γ | x) + log p(x) of its input x = (C(γ), r) and the predicted Θ_γ, with p(x)
/// a GMM over the experiences' inputs (BIC, like Algorithm 2): the posterior alone says how confidently the
/// forest places Θ, not whether γ resembles an experienced grasp. This makes the paper's intent for R*
/// ("it implicitly suppresses grasps that are not robust") explicit; the coverage threshold then separates
/// objects whose grasps are unlike the experiences.
///
/// Θ_γ is the forest's posterior mean, clamped to the joint limits. Immutable; evaluate() is thread-safe.

#include <Eigen/Core>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/reachability_heuristic.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/learning/gaussian_mixture.hpp"
#include "tipgrasp/learning/regression_forest.hpp"

namespace tipgrasp::learning {

struct Experience;

struct ForestHeuristicOptions {
  /// The forest of R (trained on N_i = 10^5 manifold samples).
  RegressionForestOptions forest;
  /// The forest of R*: it trains on thousands of experiences, not 10^5 samples, so its leaves are larger
  /// (30 samples, 60 to split) to keep their 7-D covariances well conditioned.
  RegressionForestOptions rstar_forest = [] {
    RegressionForestOptions o;
    o.min_samples_leaf = 30;
    o.min_samples_split = 60;
    return o;
  }();
  /// R's training codes: besides each manifold sample's exact code C(F(Θ)), this many copies (≥ 0, default 3)
  /// whose fingertip normals are each turned by a random angle of up to code_normal_turn (rad, default 20°;
  /// uniform on that cap, random axis), all with the sample's Θ. The planner asks R about codes of surface
  /// contacts, whose normals are the surface's, while the hand only gets its pads within the validation's 45°
  /// of them. 0 copies or angle: exact codes only. Evidence: bench/results/INDEX.md.
  int code_normal_turn_copies = 3;
  double code_normal_turn = 20.0 * std::numbers::pi / 180.0;
  /// Position weight of the grasp code (1/m); the same as the kd-tree baseline's and the HFTS's.
  double code_position_weight = 10.0;
  /// Weight w of r (1/m) in R*'s input (C(γ), w r), > 0. Default 5. Evidence: bench/results/INDEX.md.
  double centroid_distance_weight = 5.0;
  /// Training samples on which ℓ_ref and the coverage threshold are measured (a seeded subset).
  std::size_t calibration_samples = 2000;
  /// R*'s experience density p(x): a GMM over the experiences' inputs, m = 1..this by BIC (0: none; the
  /// score is then the posterior alone, as in models saved before the density existed).
  int rstar_density_max_components = 12;
  /// Its EM (regularization in squared input units: codes are ~0.1–2).
  GmmFitOptions rstar_density_fit = [] {
    GmmFitOptions o;
    o.restarts = 3;
    o.covariance_regularization = 1e-4;
    return o;
  }();
  /// R*'s coverage threshold: the score at this quantile of the experiences' scores (held out, below). An
  /// object whose best grasp scores lower is not covered by R* (the planner falls back to R).
  double coverage_quantile = 0.05;
  /// Share of R*'s experiences held out to measure that quantile, in [0, 0.9]; 0: on the training samples
  /// themselves. Default 0.2. With a share h, an auxiliary R* is trained on the other 1 − h, and the threshold
  /// is the quantile of its scores on the held-out experiences, relative to the median score of its own
  /// training samples: what a grasp like the experiences but not among them scores (a training sample scores
  /// higher than a new grasp from the same distribution). The model itself is then trained on all of them.
  /// With fewer than 20 to hold out, or fewer than 2 rstar_forest.min_samples_split left, in-sample.
  double coverage_holdout = 0.2;
};

Json toJson(const ForestHeuristicOptions& options);

class ForestHeuristic final : public grasping::ReachabilityHeuristic {
 public:
  enum class Kind { R, RStar };

  /// R over the configurations of M_M (d × N, the hand's actuated joints, rad): codes by forward kinematics.
  /// Throws InvalidArgument for a wrong row count, non-finite entries, or too few samples.
  static std::shared_ptr<const ForestHeuristic> trainR(const kinematics::HandModel& hand,
                                                       const Eigen::MatrixXd& manifold,
                                                       const ForestHeuristicOptions& options, Rng& rng);
  /// R* over experiences (Θ, r): configurations d × N and r (m) per column.
  static std::shared_ptr<const ForestHeuristic> trainRStar(const kinematics::HandModel& hand,
                                                           const Eigen::MatrixXd& configurations,
                                                           const Eigen::VectorXd& centroid_distances,
                                                           const ForestHeuristicOptions& options, Rng& rng);
  /// R* over experiences with the codes of their grasps γ (Eq. 12's C(γ)): codes (f(f−1)) × N with the
  /// options' position weight, configurations d × N, r (m) per column.
  static std::shared_ptr<const ForestHeuristic> trainRStar(const kinematics::HandModel& hand,
                                                           const Eigen::MatrixXd& configurations,
                                                           const Eigen::MatrixXd& codes,
                                                           const Eigen::VectorXd& centroid_distances,
                                                           const ForestHeuristicOptions& options, Rng& rng);

  /// R* over M*_E: each experience's input is (C(γ), r) with γ its stored contacts, or C(F(Θ_E)) for an
  /// experience stored without contacts. Throws InvalidArgument for an empty set or a bad experience.
  static std::shared_ptr<const ForestHeuristic> trainRStar(const kinematics::HandModel& hand,
                                                           const std::vector<Experience>& experiences,
                                                           const ForestHeuristicOptions& options, Rng& rng);

  grasping::ReachabilityEstimate evaluate(const GraspCode& code,
                                          double centroid_distance = 0.0) const override;
  GraspCodeOptions codeOptions() const override { return GraspCodeOptions{code_position_weight_}; }
  std::string name() const override { return kind_ == Kind::R ? "forest" : "rstar"; }

  Kind kind() const { return kind_; }
  const RegressionForest& forest() const { return *forest_; }
  /// ℓ_ref (log-density units of the configuration space, rad).
  double referenceLogDensity() const { return reference_log_density_; }
  /// R*'s experience density (null for R, or an R* saved without one).
  const GaussianMixture* experienceDensity() const { return density_ ? &*density_ : nullptr; }
  /// Scores below this mean "not covered" (see ForestHeuristicOptions::coverage_quantile); in score units.
  double coverageThreshold() const { return coverage_threshold_; }
  /// The content hash of the hand it was trained for.
  std::uint64_t handHash() const { return hand_hash_; }

  /// Checksummed bytes (for the memory database). deserialize() refuses bytes of another hand or a corrupt
  /// blob with InvalidArgument.
  std::vector<char> serialize() const;
  static std::shared_ptr<const ForestHeuristic> deserialize(const kinematics::HandModel& hand,
                                                            std::vector<char> bytes);

 private:
  ForestHeuristic() = default;
  static std::shared_ptr<ForestHeuristic> makeUntrained(Kind kind, const kinematics::HandModel& hand,
                                                        const ForestHeuristicOptions& o);
  void calibrate(const Eigen::MatrixXd& inputs, const ForestHeuristicOptions& o, Rng& rng);
  /// (Θ_γ, ℓ): the posterior mean and log p(Θ_γ|x), plus log p(x) with an experience density.
  std::pair<Eigen::VectorXd, double> logDensity(const Eigen::VectorXd& x) const;
  Kind kind_ = Kind::R;
  std::shared_ptr<const RegressionForest> forest_;
  std::optional<GaussianMixture> density_;
  Eigen::VectorXd lower_, upper_;
  double code_position_weight_ = 10.0, centroid_distance_weight_ = 5.0;
  double reference_log_density_ = 0.0, coverage_threshold_ = 0.0;
  std::uint64_t hand_hash_ = 0;
};

/// Codes C(F(Θ)) of every column (position weight in 1/m): (f(f−1)) × N. With max_normal_turn > 0 (rad, below
/// π/2), each fingertip normal is first turned by a random angle of up to it (uniform on the cap, random
/// axis; seeded, the same for any number of cores).
Eigen::MatrixXd graspCodesOf(const kinematics::HandModel& hand, const Eigen::MatrixXd& configurations,
                             double code_position_weight, double max_normal_turn = 0.0,
                             std::uint64_t seed = 0);

}  // namespace tipgrasp::learning

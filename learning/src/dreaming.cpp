#include "tipgrasp/learning/dreaming.hpp"

#include <chrono>
#include <cmath>

#include "detail/parallel.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::learning {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

Json toJson(const DreamingOptions& o) {
  return Json{{"manifold_samples", o.manifold_samples},
              {"max_components", o.max_components},
              {"beta", o.beta},
              {"rho", o.rho},
              {"variance_rad2", o.variance},
              {"gmm", toJson(o.gmm)},
              {"max_draws_per_sample", o.max_draws_per_sample}};
}

double requestedSamples(const GaussianMixture& gmm, const Eigen::VectorXd& e, std::size_t n_m,
                        std::size_t n_e, const DreamingOptions& o) {
  const double desired = 1.0 / (o.rho * gmm.numComponents());
  return o.beta * static_cast<double>(n_m) / static_cast<double>(n_e) *
         (desired - gmm.overlapWithIsotropicGaussian(e, o.variance));
}

namespace {

void checkDreamInput(const kinematics::HandModel& hand, const Eigen::MatrixXd& M, const Eigen::MatrixXd& E,
                     const DreamingOptions& o) {
  const int d = hand.numActuated();
  if (o.manifold_samples == 0 || o.max_components < 1 || !(o.beta >= 0) || !(o.rho > 0) ||
      !(o.variance > 0) || o.max_draws_per_sample == 0)
    throw InvalidArgument(
        describeMismatch("DreamingOptions", "N_i >= 1, m̂ >= 1, β >= 0, ρ > 0, σ > 0", toJson(o).dump()));
  if ((M.cols() > 0 && M.rows() != d) || (E.cols() > 0 && E.rows() != d))
    throw InvalidArgument(describeMismatch("dream",
                                           std::to_string(d) + " rows (the actuated joints of " +
                                               hand.name() + ") in the manifold and the experiences",
                                           std::to_string(M.rows()) + " and " + std::to_string(E.rows())));
  if (!M.allFinite() || !E.allFinite())
    throw InvalidArgument(describeMismatch("dream", "finite configurations", "NaN or infinite entries"));
}

// Algorithm 1, line 2: M_M ← N_i uniform samples of C_free.
DreamingResult bootstrapManifold(const kinematics::HandModel& hand,
                                 const kinematics::SelfCollisionChecker& checker, const DreamingOptions& o,
                                 Rng& rng) {
  DreamingResult r;
  r.bootstrap = true;
  const auto t = Clock::now();
  const auto s = kinematics::sampleFreeConfigurations(hand, checker, o.manifold_samples, rng);
  if (s.samples.cols() == 0)
    throw ModelError(describeMismatch("C_free of " + hand.name(), "collision-free configurations",
                                      "none in " + std::to_string(s.attempts) + " draws"));
  r.manifold = s.samples;
  r.rejection_rate = s.rejectionRate();
  r.sampling_s = since(t);
  return r;
}

// Lines 5-8: around each experience, N_r samples of N(Θ_E, σI) kept within the limits and in C_free (in
// parallel, one seeded stream per experience). Fills r's requested, kept, new_samples and rejection rate;
// returns each experience's kept samples.
std::vector<Eigen::MatrixXd> sampleAroundExperiences(const kinematics::HandModel& hand,
                                                     const kinematics::SelfCollisionChecker& checker,
                                                     const Eigen::MatrixXd& M, const Eigen::MatrixXd& E,
                                                     const DreamingOptions& o, Rng& rng, DreamingResult& r) {
  const int d = hand.numActuated();
  const auto ne = static_cast<std::size_t>(E.cols());
  r.requested.resize(ne);
  r.kept.resize(ne);
  std::vector<std::uint64_t> seeds(ne);
  for (auto& s : seeds) s = rng.nextSeed();
  std::vector<Eigen::MatrixXd> around(ne);
  std::vector<std::size_t> draws(ne, 0);
  const double sd = std::sqrt(o.variance);
  const auto& lo = hand.lowerLimits();
  const auto& hi = hand.upperLimits();
  detail::forEachIndex(ne, [&](std::size_t i) {
    const Eigen::VectorXd e = E.col(static_cast<Eigen::Index>(i));
    const double nr = std::max(0.0, requestedSamples(r.gmm, e, static_cast<std::size_t>(M.cols()), ne, o));
    const auto want = static_cast<std::size_t>(std::llround(nr));
    r.requested[i] = want;
    Rng g(seeds[i]);
    kinematics::HandData data(hand);
    Eigen::MatrixXd S(d, static_cast<Eigen::Index>(want));
    std::size_t kept = 0;
    Eigen::VectorXd q(d);
    for (std::size_t n = 0; kept < want && n < want * o.max_draws_per_sample; ++n) {
      ++draws[i];
      for (int j = 0; j < d; ++j) q[j] = e[j] + sd * g.normal();
      if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
      if (!kinematics::isFree(hand, checker, q, data)) continue;
      S.col(static_cast<Eigen::Index>(kept++)) = q;
    }
    r.kept[i] = kept;
    around[i] = S.leftCols(static_cast<Eigen::Index>(kept));
  });
  std::size_t total_draws = 0;
  for (std::size_t i = 0; i < ne; ++i) {
    r.new_samples += r.kept[i];
    total_draws += draws[i];
  }
  r.rejection_rate =
      total_draws ? 1.0 - static_cast<double>(r.new_samples) / static_cast<double>(total_draws) : 0.0;
  return around;
}

// Line 10: N_i drawn uniformly without replacement from S_n ∪ M_M (partial Fisher–Yates over indices;
// indices >= |M_M| are new samples).
Eigen::MatrixXd resampleManifold(const Eigen::MatrixXd& M, const std::vector<Eigen::MatrixXd>& around,
                                 std::size_t new_samples, std::size_t manifold_samples, Rng& rng) {
  const std::size_t pool = static_cast<std::size_t>(M.cols()) + new_samples;
  const std::size_t take = std::min(manifold_samples, pool);
  std::vector<std::size_t> idx(pool);
  for (std::size_t i = 0; i < pool; ++i) idx[i] = i;
  for (std::size_t i = 0; i < take; ++i) std::swap(idx[i], idx[i + rng.uniformIndex(pool - i)]);
  std::vector<Eigen::Index> new_col_experience, new_col_index;  // new sample k -> (experience, column)
  new_col_experience.reserve(new_samples);
  for (std::size_t i = 0; i < around.size(); ++i)
    for (Eigen::Index c = 0; c < around[i].cols(); ++c) {
      new_col_experience.push_back(static_cast<Eigen::Index>(i));
      new_col_index.push_back(c);
    }
  Eigen::MatrixXd out(M.rows(), static_cast<Eigen::Index>(take));
  for (std::size_t i = 0; i < take; ++i) {
    const std::size_t k = idx[i];
    if (k < static_cast<std::size_t>(M.cols())) {
      out.col(static_cast<Eigen::Index>(i)) = M.col(static_cast<Eigen::Index>(k));
    } else {
      const std::size_t n = k - static_cast<std::size_t>(M.cols());
      out.col(static_cast<Eigen::Index>(i)) =
          around[static_cast<std::size_t>(new_col_experience[n])].col(new_col_index[n]);
    }
  }
  return out;
}

}  // namespace

DreamingResult dream(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                     const Eigen::MatrixXd& M, const Eigen::MatrixXd& E, const DreamingOptions& o, Rng& rng) {
  checkDreamInput(hand, M, E, o);
  if (M.cols() == 0) return bootstrapManifold(hand, checker, o, rng);
  DreamingResult r;  // Evolution: lines 4-10.
  auto t = Clock::now();
  auto sel = selectGaussianMixtureByBic(M, o.max_components, o.gmm, rng);
  r.gmm = sel.best.model;
  r.bic = sel.bic;
  r.gmm_s = since(t);
  t = Clock::now();
  const auto around = sampleAroundExperiences(hand, checker, M, E, o, rng, r);
  r.sampling_s = since(t);
  t = Clock::now();
  r.manifold = resampleManifold(M, around, r.new_samples, o.manifold_samples, rng);
  r.resampling_s = since(t);
  return r;
}

}  // namespace tipgrasp::learning

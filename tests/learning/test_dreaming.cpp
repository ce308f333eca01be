// Dreaming (Algorithm 1): bootstrap in C_free, N_r per experience against an independent evaluation of Eq. 6,
// the new manifold drawn from S_n ∪ M_M without replacement, |S_n| falling as the manifold moves towards
// repeated experiences, determinism and bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <set>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/dreaming.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;

struct Hand {
  kinematics::HandModel model =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{model};
};
const Hand& hand() {
  static const Hand h;
  return h;
}

DreamingOptions small() {
  DreamingOptions o;
  o.manifold_samples = 4000;
  o.max_components = 4;
  return o;
}

bool allFree(const Eigen::MatrixXd& M) {
  kinematics::HandData d(hand().model);
  for (Eigen::Index i = 0; i < M.cols(); ++i)
    if (!kinematics::isFree(hand().model, hand().checker, M.col(i), d)) return false;
  return true;
}

// Σ_k π_k N(e | μ_k, Σ_k + v I) by LU inverse and determinant.
double overlapDirect(const GaussianMixture& g, const Eigen::VectorXd& e, double v) {
  double s = 0;
  for (int k = 0; k < g.numComponents(); ++k) {
    const Eigen::MatrixXd S = g.covariances()[k] + v * Eigen::MatrixXd::Identity(e.size(), e.size());
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(S);
    const Eigen::VectorXd x = e - g.means()[k];
    s += g.weights()[k] * std::exp(-0.5 * x.dot(lu.inverse() * x)) /
         std::sqrt(std::pow(2 * std::numbers::pi, static_cast<double>(e.size())) * lu.determinant());
  }
  return s;
}

}  // namespace

TEST(Dreaming, BootstrapSamplesCFreeUniformly) {
  Rng rng(1);
  const auto r = dream(hand().model, hand().checker, Eigen::MatrixXd(), Eigen::MatrixXd(), small(), rng);
  EXPECT_TRUE(r.bootstrap);
  ASSERT_EQ(r.manifold.cols(), 4000);
  EXPECT_TRUE(allFree(r.manifold));
  // Algorithm 1 line 2 is exactly uniform C_free sampling: the same draws as the sampler from the same seed.
  Rng again(1);
  EXPECT_EQ(r.manifold,
            kinematics::sampleFreeConfigurations(hand().model, hand().checker, 4000, again).samples);
}

TEST(Dreaming, EvolutionFollowsEquation6AndResamplesWithoutReplacement) {
  Rng rng(2);
  const auto o = small();
  const auto boot = dream(hand().model, hand().checker, Eigen::MatrixXd(), Eigen::MatrixXd(), o, rng);
  const Eigen::MatrixXd E = boot.manifold.leftCols(10);
  const auto r = dream(hand().model, hand().checker, boot.manifold, E, o, rng);
  EXPECT_FALSE(r.bootstrap);
  ASSERT_EQ(r.bic.size(), 4u);
  EXPECT_EQ(r.gmm.numComponents(), 1 + std::min_element(r.bic.begin(), r.bic.end()) - r.bic.begin());
  std::size_t kept = 0;
  for (int i = 0; i < E.cols(); ++i) {
    const double nr = o.beta * 4000.0 / 10.0 *
                      (1.0 / (o.rho * r.gmm.numComponents()) - overlapDirect(r.gmm, E.col(i), o.variance));
    EXPECT_EQ(r.requested[i], static_cast<std::size_t>(std::llround(std::max(0.0, nr))))
        << "experience " << i;
    EXPECT_LE(r.kept[i], r.requested[i]);
    kept += r.kept[i];
  }
  EXPECT_EQ(kept, r.new_samples);
  EXPECT_GT(r.new_samples, 0u);
  ASSERT_EQ(r.manifold.cols(), 4000);
  EXPECT_TRUE(allFree(r.manifold));
  // Without replacement: no old column appears twice; the share of new columns is hypergeometric with mean
  // N_i |S_n| / (N_i + |S_n|).
  std::set<std::vector<double>> old;
  for (Eigen::Index i = 0; i < boot.manifold.cols(); ++i)
    old.insert(std::vector<double>(boot.manifold.col(i).data(), boot.manifold.col(i).data() + 7));
  std::set<std::vector<double>> seen;
  std::size_t fresh = 0;
  for (Eigen::Index i = 0; i < r.manifold.cols(); ++i) {
    std::vector<double> c(r.manifold.col(i).data(), r.manifold.col(i).data() + 7);
    EXPECT_TRUE(seen.insert(c).second) << "a sample drawn twice";
    fresh += old.count(c) == 0;
  }
  const double n = 4000, s = static_cast<double>(r.new_samples), mean = n * s / (n + s);
  const double sd = std::sqrt(n * (s / (n + s)) * (n / (n + s)) * (s / (n + s - 1)));
  EXPECT_NEAR(static_cast<double>(fresh), mean, 5 * sd + 1);
}

TEST(Dreaming, NewSamplesFallAsTheManifoldMovesToTheExperiences) {
  // P.1 in miniature: 20 experiences from two kinds of grasp (two configurations, each perturbed by 0.03 rad,
  // as grasps of two objects are), dreamt on repeatedly; |S_n| must fall.
  Rng rng(3);
  auto o = small();
  o.manifold_samples = 3000;
  const auto boot = dream(hand().model, hand().checker, Eigen::MatrixXd(), Eigen::MatrixXd(), o, rng);
  Eigen::MatrixXd E(7, 20);
  kinematics::HandData data(hand().model);
  for (int i = 0; i < 20;) {
    const Eigen::VectorXd q =
        boot.manifold.col(i % 2) + 0.03 * Eigen::VectorXd::NullaryExpr(7, [&] { return rng.normal(); });
    if (kinematics::isFree(hand().model, hand().checker, q, data)) E.col(i++) = q;
  }
  Eigen::MatrixXd M = boot.manifold;
  std::vector<std::size_t> sizes;
  for (int g = 0; g < 15; ++g) {
    const auto r = dream(hand().model, hand().checker, M, E, o, rng);
    sizes.push_back(r.new_samples);
    M = r.manifold;
  }
  EXPECT_GT(sizes.front(), 100u);
  EXPECT_LT(sizes.back(), sizes.front() / 4) << sizes.front() << " -> " << sizes.back();
}

TEST(Dreaming, SameSeedSameManifoldAndBadInput) {
  auto o = small();
  o.manifold_samples = 1500;
  Rng a(4), b(4);
  const auto ba = dream(hand().model, hand().checker, Eigen::MatrixXd(), Eigen::MatrixXd(), o, a);
  const auto bb = dream(hand().model, hand().checker, Eigen::MatrixXd(), Eigen::MatrixXd(), o, b);
  EXPECT_EQ(ba.manifold, bb.manifold);
  const auto ea = dream(hand().model, hand().checker, ba.manifold, ba.manifold.leftCols(5), o, a);
  const auto eb = dream(hand().model, hand().checker, bb.manifold, bb.manifold.leftCols(5), o, b);
  EXPECT_EQ(ea.manifold, eb.manifold);
  Eigen::MatrixXd E = ba.manifold.leftCols(3);
  E(0, 1) = std::nan("");
  EXPECT_THROW(dream(hand().model, hand().checker, ba.manifold, E, o, a), InvalidArgument);
  EXPECT_THROW(dream(hand().model, hand().checker, ba.manifold, Eigen::MatrixXd::Zero(5, 3), o, a),
               InvalidArgument);
  o.variance = 0;
  EXPECT_THROW(dream(hand().model, hand().checker, ba.manifold, ba.manifold.leftCols(3), o, a),
               InvalidArgument);
}

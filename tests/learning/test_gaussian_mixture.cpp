// GMM: recovery of seeded synthetic mixtures, BIC model selection, densities against a direct formula, the
// closed form of Eq. 6 against Monte Carlo, determinism across thread counts, and bad input.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/learning/gaussian_mixture.hpp"

using namespace tipgrasp;
using namespace tipgrasp::learning;

namespace {

Eigen::VectorXd normalVector(Rng& rng, int d) {
  Eigen::VectorXd v(d);
  for (int i = 0; i < d; ++i) v[i] = rng.normal();
  return v;
}

struct Truth {
  Eigen::VectorXd w;
  std::vector<Eigen::VectorXd> mu;
  std::vector<Eigen::MatrixXd> cov;
};

// Three well-separated 3-D components with random full covariances.
Truth threeComponents() {
  Rng rng(11);
  Truth t;
  t.w = Eigen::Vector3d(0.5, 0.3, 0.2);
  t.mu = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(6, 0, 1), Eigen::Vector3d(0, 7, -2)};
  for (int k = 0; k < 3; ++k) {
    Eigen::MatrixXd A(3, 3);
    for (int i = 0; i < 9; ++i) A.data()[i] = 0.5 * rng.normal();
    t.cov.push_back(A * A.transpose() + 0.2 * Eigen::MatrixXd::Identity(3, 3));
  }
  return t;
}

Eigen::MatrixXd sample(const Truth& t, int n, Rng& rng) {
  Eigen::MatrixXd X(t.mu[0].size(), n);
  for (int i = 0; i < n; ++i) {
    double u = rng.uniform01();
    int k = 0;
    while (k + 1 < t.w.size() && u >= t.w[k]) u -= t.w[k++];
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(t.cov[k]).matrixL();
    X.col(i) = t.mu[k] + L * normalVector(rng, static_cast<int>(t.mu[0].size()));
  }
  return X;
}

// log N(x|μ,Σ) from the inverse and determinant (LU), independent of the Cholesky path under test.
double logNormalDirect(const Eigen::VectorXd& x, const Eigen::VectorXd& mu, const Eigen::MatrixXd& S) {
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(S);
  const Eigen::VectorXd d = x - mu;
  return -0.5 * d.dot(lu.inverse() * d) - 0.5 * std::log(lu.determinant()) -
         0.5 * static_cast<double>(x.size()) * std::log(2 * std::numbers::pi);
}

}  // namespace

TEST(GaussianMixture, RecoversSeededMixture) {
  const Truth t = threeComponents();
  Rng data_rng(5);
  const Eigen::MatrixXd X = sample(t, 6000, data_rng);
  Rng rng(1);
  GmmFitOptions o;
  o.restarts = 3;
  const auto fit = fitGaussianMixture(X, 3, o, rng);
  EXPECT_TRUE(fit.converged);
  for (int k = 0; k < 3; ++k) {
    int j = 0;
    double best = 1e9;
    for (int c = 0; c < 3; ++c)
      if ((fit.model.means()[c] - t.mu[k]).norm() < best) best = (fit.model.means()[j = c] - t.mu[k]).norm();
    EXPECT_LT(best, 0.1) << "component " << k;
    EXPECT_NEAR(fit.model.weights()[j], t.w[k], 0.02) << "component " << k;
    EXPECT_LT((fit.model.covariances()[j] - t.cov[k]).norm() / t.cov[k].norm(), 0.12) << "component " << k;
  }
}

TEST(GaussianMixture, BicPicksTheTrueNumberOfComponents) {
  const Truth t = threeComponents();
  Rng data_rng(6);
  const Eigen::MatrixXd X = sample(t, 3000, data_rng);
  Rng rng(2);
  GmmFitOptions o;
  o.restarts = 2;
  const auto sel = selectGaussianMixtureByBic(X, 6, o, rng);
  ASSERT_EQ(sel.bic.size(), 6u);
  EXPECT_EQ(sel.best.model.numComponents(), 3);
  EXPECT_DOUBLE_EQ(sel.best.bic, *std::min_element(sel.bic.begin(), sel.bic.end()));
}

TEST(GaussianMixture, DensityMatchesDirectFormula) {
  const Truth t = threeComponents();
  const GaussianMixture g(t.w, t.mu, t.cov);
  Rng rng(3);
  const Eigen::MatrixXd X = sample(t, 50, rng);
  const Eigen::VectorXd batch = g.logDensities(X);
  for (int i = 0; i < X.cols(); ++i) {
    double p = 0;
    for (int k = 0; k < 3; ++k) p += t.w[k] * std::exp(logNormalDirect(X.col(i), t.mu[k], t.cov[k]));
    EXPECT_NEAR(g.logDensity(X.col(i)), std::log(p), 1e-9);
    EXPECT_NEAR(batch[i], std::log(p), 1e-9);
  }
  // Far from every component: log-sum-exp keeps a finite log-density where the density underflows.
  const Eigen::Vector3d far(80, 80, 80);
  EXPECT_TRUE(std::isfinite(g.logDensity(far)));
  EXPECT_LT(g.logDensity(far), -700);
  // In 7 dimensions (R*'s input for the SDH, which logDensity computes with a fixed-size product).
  const int D = 7;
  const Eigen::Vector3d w(0.5, 0.3, 0.2);
  std::vector<Eigen::VectorXd> mu;
  std::vector<Eigen::MatrixXd> cov;
  for (int k = 0; k < 3; ++k) {
    mu.push_back(Eigen::VectorXd::NullaryExpr(D, [&] { return rng.normal(); }));
    const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(D, D, [&] { return rng.normal(); });
    cov.push_back(B * B.transpose() / D + 0.1 * Eigen::MatrixXd::Identity(D, D));
  }
  const GaussianMixture g7(w, mu, cov);
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd x =
        mu[static_cast<std::size_t>(i % 3)] + Eigen::VectorXd::NullaryExpr(D, [&] { return rng.normal(); });
    double p = 0;
    for (int k = 0; k < 3; ++k) p += w[k] * std::exp(logNormalDirect(x, mu[k], cov[k]));
    EXPECT_NEAR(g7.logDensity(x), std::log(p), 1e-9 * (1 + std::abs(std::log(p))));
  }
}

TEST(GaussianMixture, Eq6ClosedFormMatchesMonteCarlo) {
  // A 7-D mixture (the SDH's configuration space dimension) and the paper's variance σ = π/36.
  Rng rng(4);
  std::vector<Eigen::VectorXd> mu;
  std::vector<Eigen::MatrixXd> cov;
  for (int k = 0; k < 2; ++k) {
    mu.push_back(0.3 * normalVector(rng, 7));
    Eigen::MatrixXd A(7, 7);
    for (int i = 0; i < 49; ++i) A.data()[i] = 0.2 * rng.normal();
    cov.push_back(A * A.transpose() + 0.05 * Eigen::MatrixXd::Identity(7, 7));
  }
  const GaussianMixture g(Eigen::Vector2d(0.7, 0.3), mu, cov);
  const double v = std::numbers::pi / 36;
  const Eigen::VectorXd c = 0.2 * normalVector(rng, 7);
  const int n = 200000;
  Eigen::MatrixXd S(7, n);
  for (int i = 0; i < n; ++i) S.col(i) = c + std::sqrt(v) * normalVector(rng, 7);
  const Eigen::ArrayXd p = g.logDensities(S).array().exp();
  const double mc = p.mean();
  const double se = std::sqrt((p - mc).square().sum() / (n - 1) / n);
  const double closed = g.overlapWithIsotropicGaussian(c, v);
  EXPECT_NEAR(closed, mc, 4 * se) << "closed " << closed << " monte carlo " << mc << " ± " << se;
  EXPECT_GT(closed, 0);
}

TEST(GaussianMixture, SameSeedSameModelOnAnyNumberOfCores) {
  const Truth t = threeComponents();
  Rng data_rng(7);
  const Eigen::MatrixXd X = sample(t, 5000, data_rng);
  auto fit = [&] {
    Rng rng(9);
    return fitGaussianMixture(X, 3, {}, rng);
  };
  const auto a = fit();
  GmmFitResult b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = fit();
  }
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.model.means()[k], b.model.means()[k]);
    EXPECT_EQ(a.model.covariances()[k], b.model.covariances()[k]);
  }
}

TEST(GaussianMixture, JsonRoundTrip) {
  const Truth t = threeComponents();
  const GaussianMixture g(t.w, t.mu, t.cov);
  const auto h = GaussianMixture::fromJson(Json::parse(g.toJson().dump()));
  const Eigen::Vector3d x(0.3, 1.0, -0.5);
  EXPECT_NEAR(g.logDensity(x), h.logDensity(x), 1e-12);
}

TEST(GaussianMixture, BadInputIsRefusedClearly) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(3, 100);
  Rng rng(1);
  X(1, 7) = std::nan("");
  try {
    fitGaussianMixture(X, 2, {}, rng);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
  X(1, 7) = 0;
  EXPECT_THROW(fitGaussianMixture(X, 101, {}, rng), InvalidArgument);
  EXPECT_THROW(fitGaussianMixture(Eigen::MatrixXd(3, 0), 1, {}, rng), InvalidArgument);
  const Truth t = threeComponents();
  auto bad = t.cov;
  bad[1] = -bad[1];
  EXPECT_THROW(GaussianMixture(t.w, t.mu, bad), InvalidArgument);
  EXPECT_THROW(GaussianMixture(Eigen::Vector3d(0.5, 0.5, 0.5), t.mu, t.cov), InvalidArgument);
  const GaussianMixture g(t.w, t.mu, t.cov);
  EXPECT_THROW(g.logDensity(Eigen::Vector2d(0, 0)), InvalidArgument);
  EXPECT_THROW(g.overlapWithIsotropicGaussian(Eigen::Vector3d(0, 0, 0), 0.0), InvalidArgument);
}

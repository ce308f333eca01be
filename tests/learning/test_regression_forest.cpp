// Regression forest: recovers a known piecewise-linear map, calibrated predictive intervals, uncertainty that
// grows away from the data, determinism, save/load, corrupt bytes and bad input.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/learning/regression_forest.hpp"

using namespace tipgrasp;
using namespace tipgrasp::learning;

namespace {

// y = A1 x + b1 for x0 < 0.5, else A2 x + b2 (x ∈ [0,1]²), plus N(0, σ²) noise per output.
struct PiecewiseLinear {
  int out = 2;
  double sigma = 0.05;
  Eigen::VectorXd f(const Eigen::Vector2d& x) const {
    Eigen::VectorXd y(out);
    if (x[0] < 0.5) {
      y[0] = 1.0 + 2.0 * x[0] - 1.0 * x[1];
      if (out > 1) y[1] = -0.5 + 0.5 * x[1];
    } else {
      y[0] = 3.0 - 2.0 * x[0] + 1.5 * x[1];
      if (out > 1) y[1] = 1.0 - 1.0 * x[0];
    }
    return y;
  }
  void sample(int n, Rng& rng, Eigen::MatrixXd& X, Eigen::MatrixXd& Y) const {
    X.resize(2, n);
    Y.resize(out, n);
    for (int i = 0; i < n; ++i) {
      const double x0 = rng.uniform01(), x1 = rng.uniform01();
      X(0, i) = x0;
      X(1, i) = x1;
      const Eigen::VectorXd y = f(Eigen::Vector2d(x0, x1));
      for (int k = 0; k < out; ++k) Y(k, i) = y[k] + sigma * rng.normal();
    }
  }
};

// A forest (default options) trained on n samples of `truth` drawn with data_seed, trained with train_seed.
std::shared_ptr<const RegressionForest> trainedOn(const PiecewiseLinear& truth, int n,
                                                  std::uint64_t data_seed, std::uint64_t train_seed) {
  Rng rng(data_seed);
  Eigen::MatrixXd X, Y;
  truth.sample(n, rng, X, Y);
  Rng train_rng(train_seed);
  return RegressionForest::train(X, Y, {}, train_rng);
}

}  // namespace

TEST(RegressionForest, RecoversPiecewiseLinearMap) {
  PiecewiseLinear truth;
  Rng rng(1);
  Eigen::MatrixXd X, Y, Xt, Yt;
  truth.sample(4000, rng, X, Y);
  truth.sample(1000, rng, Xt, Yt);
  Rng train_rng(2);
  const auto forest = RegressionForest::train(X, Y, {}, train_rng);
  double se = 0;
  for (int i = 0; i < Xt.cols(); ++i)
    se += (forest->predict(Xt.col(i)).mean - truth.f(Xt.col(i))).squaredNorm();
  const double rmse = std::sqrt(se / Xt.cols() / truth.out);
  // The noise-free error is a small fraction of the noise: the leaves are linear, so only leaves that
  // straddle x0 = 0.5 err at all.
  EXPECT_LT(rmse, 0.5 * truth.sigma) << "rmse " << rmse;
}

TEST(RegressionForest, PredictiveIntervalsAreCalibrated) {
  PiecewiseLinear truth;
  truth.out = 1;
  Rng rng(3);
  Eigen::MatrixXd X, Y, Xt, Yt;
  truth.sample(4000, rng, X, Y);
  truth.sample(2000, rng, Xt, Yt);
  Rng train_rng(4);
  const auto forest = RegressionForest::train(X, Y, {}, train_rng);
  int in1 = 0, in2 = 0;
  for (int i = 0; i < Xt.cols(); ++i) {
    // Mean and variance of the averaged mixture (Eq. 8).
    const auto g = forest->treeGaussians(Xt.col(i));
    double m = 0, m2 = 0;
    for (const auto& t : g) {
      m += t.mean[0] / g.size();
      m2 += (t.covariance(0, 0) + t.mean[0] * t.mean[0]) / g.size();
    }
    const double s = std::sqrt(m2 - m * m);
    const double r = std::abs(Yt(0, i) - m);
    in1 += r <= s;
    in2 += r <= 2 * s;
  }
  const double c1 = double(in1) / Xt.cols(), c2 = double(in2) / Xt.cols();
  EXPECT_NEAR(c1, 0.683, 0.06) << "1 sigma coverage";
  EXPECT_NEAR(c2, 0.954, 0.03) << "2 sigma coverage";
}

TEST(RegressionForest, DensityFallsAwayFromTheData) {
  PiecewiseLinear truth;
  const auto forest = trainedOn(truth, 3000, 5, 6);
  const double inside = forest->predict(Eigen::Vector2d(0.25, 0.5)).log_density;
  const double outside = forest->predict(Eigen::Vector2d(4.0, 6.0)).log_density;
  // Inside: the posterior's density at its mean is about that of N(0, σ² I) at 0.
  EXPECT_NEAR(inside, -std::log(2 * M_PI * truth.sigma * truth.sigma), 1.0);
  EXPECT_LT(outside, inside - 3.0);
}

// predict() (per-thread scratch, leaves' L⁻¹ precomputed) against Eq. 8-10 written out from the trees'
// Gaussians with Eigen's LLT: the mean of the tree means, and log (1/T) Σ_t N(mean | μ_t, Σ_t), also after a
// save/load round trip (L⁻¹ is derived, not stored).
namespace {

// Oracle: Eqs. 8–10 written out from the trees' Gaussians (treeGaussians) with Eigen's LLT.
void expectPredictionIsTheTreesGaussiansWrittenOut(const RegressionForest& forest, const Eigen::VectorXd& x) {
  const auto trees = forest.treeGaussians(x);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(forest.outputDimension());
  for (const auto& t : trees) mean += t.mean / static_cast<double>(trees.size());
  double density = 0;
  for (const auto& t : trees) {
    const Eigen::LLT<Eigen::MatrixXd> llt(t.covariance);
    const Eigen::VectorXd r = mean - t.mean;
    const double maha = r.dot(llt.solve(r));
    const double log_det = 2 * Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
    density += std::exp(-0.5 * (maha + log_det + static_cast<double>(r.size()) * std::log(2 * M_PI))) /
               static_cast<double>(trees.size());
  }
  const auto p = forest.predict(x);
  EXPECT_LT((p.mean - mean).norm(), 1e-12 * (1 + mean.norm()));
  EXPECT_NEAR(p.log_density, std::log(density), 1e-9 * (1 + std::abs(std::log(density))));
}

}  // namespace

TEST(RegressionForest, PredictionMatchesTheTreesGaussiansWrittenOut) {
  const PiecewiseLinear truth;
  const auto trained = trainedOn(truth, 2000, 8, 9);
  const auto loaded = RegressionForest::deserialize(trained->serialize());
  for (const auto* forest : {trained.get(), loaded.get()})
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.25, 0.5), Eigen::Vector2d(-0.7, 0.1),
                                     Eigen::Vector2d(0.9, -0.8), Eigen::Vector2d(3.0, 4.0)})
      expectPredictionIsTheTreesGaussiansWrittenOut(*forest, x);
}

TEST(RegressionForest, PredictionAtTheHandsSizesMatchesTheTreesGaussiansWrittenOut) {
  // predict() has fixed-size kernels for 7 outputs (the SDH's joints) over 6 or 7 inputs (R's code, R*'s
  // code and r); the dynamic one serves the rest (the test above, 2 → 2, and 5 → 7 here).
  for (const int D : {6, 7, 5}) {
    Rng rng(static_cast<std::uint64_t>(20 + D));
    const int n = 1500, d = 7;
    const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(d, D, [&] { return rng.normal(); });
    Eigen::MatrixXd X(D, n), Y(d, n);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < D; ++k) X(k, i) = rng.uniform(-1.0, 1.0);
      Y.col(i) = M * X.col(i) + (X(0, i) > 0 ? 1.0 : -1.0) * Eigen::VectorXd::Ones(d);
      for (int k = 0; k < d; ++k) Y(k, i) += 0.05 * rng.normal();
    }
    Rng train_rng(3);
    const auto forest = RegressionForest::train(X, Y, {}, train_rng);
    for (int i = 0; i < 5; ++i) {
      Eigen::VectorXd x(D);
      for (int k = 0; k < D; ++k) x[k] = rng.uniform(-1.2, 1.2);
      SCOPED_TRACE("D = " + std::to_string(D));
      expectPredictionIsTheTreesGaussiansWrittenOut(*forest, x);
    }
  }
}

TEST(RegressionForest, SameSeedSameForestAndSaveLoadRoundTrip) {
  PiecewiseLinear truth;
  Rng rng(7);
  Eigen::MatrixXd X, Y;
  truth.sample(1500, rng, X, Y);
  Rng a(8), b(8), c(9);
  const auto fa = RegressionForest::train(X, Y, {}, a);
  const auto fb = RegressionForest::train(X, Y, {}, b);
  const auto fc = RegressionForest::train(X, Y, {}, c);
  EXPECT_EQ(fa->serialize(), fb->serialize());
  EXPECT_NE(fa->serialize(), fc->serialize());
  // Named by the process: the Release and sanitizer suites may run this test at the same time.
  const auto file = std::filesystem::temp_directory_path() /
                    ("tipgrasp_test_forest_" + std::to_string(::getpid()) + ".bin");
  fa->save(file);
  const auto loaded = RegressionForest::load(file);
  std::filesystem::remove(file);
  for (double x0 : {0.1, 0.6, 0.9}) {
    const Eigen::Vector2d x(x0, 0.3);
    EXPECT_EQ(fa->predict(x).mean, loaded->predict(x).mean);
    EXPECT_EQ(fa->predict(x).log_density, loaded->predict(x).log_density);
  }
  EXPECT_EQ(loaded->numLeaves(), fa->numLeaves());
}

// The trees train in parallel, each from a seed drawn before any starts: one thread or all give the same
// forest, byte for byte.
TEST(RegressionForest, OneThreadOrAllTrainTheSameForest) {
  PiecewiseLinear truth;
  Rng rng(21);
  Eigen::MatrixXd X, Y;
  truth.sample(6000, rng, X, Y);
  RegressionForestOptions o;
  o.split_samples = 1000;  // the subsets drawn too
  Rng a(22), b(22);
  const auto all = RegressionForest::train(X, Y, o, a);
  std::vector<char> one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = RegressionForest::train(X, Y, o, b)->serialize();
  }
  EXPECT_EQ(all->serialize(), one);
}

// Choosing a large node's split on a random subset of its samples (split_samples) costs no accuracy beyond
// the forest's own randomness: on 20 000 samples of the piecewise-linear map, over three seeds, the held-out
// RMS error with subsets of 2000 differs from the error with every sample by less than two forests trained
// on every sample with different seeds differ (plus 2%), and all are below the noise σ.
TEST(RegressionForest, SplitsChosenOnSubsetsPredictAsWell) {
  PiecewiseLinear truth;
  double full = 0, other = 0, subset = 0;
  for (std::uint64_t seed : {31u, 32u, 33u}) {
    Rng rng(seed);
    Eigen::MatrixXd X, Y, Xt, Yt;
    truth.sample(20000, rng, X, Y);
    truth.sample(2000, rng, Xt, Yt);
    RegressionForestOptions all, sub;
    all.split_samples = 0;
    sub.split_samples = 2000;
    Rng ta(seed + 100), tb(seed + 100), tc(seed + 200);
    const auto fa = RegressionForest::train(X, Y, all, ta);
    const auto fb = RegressionForest::train(X, Y, sub, tb);
    const auto fc = RegressionForest::train(X, Y, all, tc);
    for (Eigen::Index i = 0; i < Xt.cols(); ++i) {
      const Eigen::VectorXd truth_y = truth.f(Xt.col(i));
      full += (fa->predict(Xt.col(i)).mean - truth_y).squaredNorm();
      subset += (fb->predict(Xt.col(i)).mean - truth_y).squaredNorm();
      other += (fc->predict(Xt.col(i)).mean - truth_y).squaredNorm();
    }
  }
  const double n = 3 * 2000 * truth.out;
  const double rms_full = std::sqrt(full / n), rms_subset = std::sqrt(subset / n),
               rms_other = std::sqrt(other / n);
  std::printf("held-out RMS: all samples %.5f (another seed %.5f), subsets %.5f\n", rms_full, rms_other,
              rms_subset);
  EXPECT_LT(std::abs(rms_subset - rms_full), std::abs(rms_other - rms_full) + 0.02 * rms_full);
  EXPECT_LT(rms_full, truth.sigma);
  EXPECT_LT(rms_subset, truth.sigma);
}

namespace {

// The trailing checksum of serialized bytes (fnv1a of the rest) made to fit their edited content.
void refreshChecksum(std::vector<char>& bytes) {
  const std::uint64_t sum = fnv1a(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
}

}  // namespace

// A forest saved before split_samples existed (format 01: no such field) still loads, as trained on all
// samples, and predicts as it did.
TEST(RegressionForest, FormatOneStillLoads) {
  PiecewiseLinear truth;
  Rng rng(41);
  Eigen::MatrixXd X, Y;
  truth.sample(800, rng, X, Y);
  Rng t(42);
  const auto f = RegressionForest::train(X, Y, {}, t);
  auto bytes = f->serialize();
  // 02 → 01: the magic's last digit, the 4 bytes of split_samples after the header (8 + 9·4 + 2·8), and
  // the checksum.
  bytes[7] = '1';
  const std::size_t at = 8 + 9 * 4 + 2 * 8;
  bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at),
              bytes.begin() + static_cast<std::ptrdiff_t>(at) + 4);
  refreshChecksum(bytes);
  const auto old = RegressionForest::deserialize(bytes);
  EXPECT_EQ(old->options().split_samples, 0);
  for (double x0 : {0.2, 0.7}) {
    const Eigen::Vector2d x(x0, 0.4);
    EXPECT_EQ(old->predict(x).mean, f->predict(x).mean);
  }
}

TEST(RegressionForest, CorruptBytesAndBadInputAreRefused) {
  PiecewiseLinear truth;
  Rng rng(10);
  Eigen::MatrixXd X, Y;
  truth.sample(500, rng, X, Y);
  Rng t(1);
  const auto f = RegressionForest::train(X, Y, {}, t);
  auto bytes = f->serialize();
  bytes[bytes.size() / 2] ^= 0x40;
  try {
    RegressionForest::deserialize(bytes);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RegressionForest::deserialize({}), InvalidArgument);
  EXPECT_THROW(f->predict(Eigen::Vector3d(0, 0, 0)), InvalidArgument);
  EXPECT_THROW(f->predict(Eigen::Vector2d(std::nan(""), 0)), InvalidArgument);
  EXPECT_THROW(RegressionForest::train(X, Y.leftCols(10), {}, t), InvalidArgument);
  Eigen::MatrixXd Xn = X;
  Xn(0, 3) = std::nan("");
  EXPECT_THROW(RegressionForest::train(Xn, Y, {}, t), InvalidArgument);
  EXPECT_THROW(RegressionForest::train(X.leftCols(5), Y.leftCols(5), {}, t), InvalidArgument);
  // A blob whose checksum fits but whose first tree claims 4 billion nodes is refused before allocating.
  auto forged = f->serialize();
  const std::uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(forged.data() + 8 + 9 * 4 + 2 * 8 + 4, &huge, 4);  // magic, header, λ and floor, split_samples
  refreshChecksum(forged);
  try {
    RegressionForest::deserialize(forged);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("more nodes than bytes"), std::string::npos) << e.what();
  }
  RegressionForestOptions tiny_subsets;
  tiny_subsets.split_samples = 15;  // < 2 min_samples_leaf
  EXPECT_THROW(RegressionForest::train(X, Y, tiny_subsets, t), InvalidArgument);
}

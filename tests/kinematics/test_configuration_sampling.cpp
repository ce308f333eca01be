#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

TEST(FreeSampling, EverySampleIsWithinLimitsAndCollisionFree) {
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  Rng rng(10);
  const auto r = sampleFreeConfigurations(m, checker, 2000, rng);
  ASSERT_EQ(r.status, FreeSamplingResult::Status::Complete);
  ASSERT_EQ(r.samples.cols(), 2000);
  ASSERT_EQ(r.samples.rows(), 7);
  HandData d(m);
  for (Eigen::Index i = 0; i < r.samples.cols(); ++i) {
    const Eigen::VectorXd q = r.samples.col(i);
    EXPECT_NO_THROW(m.checkConfiguration(q, 0.0));
    forwardKinematics(m, q, d);
    EXPECT_FALSE(checker.inCollision(d));
  }
  // Some draws were rejected (SDH fingers can collide) but most are free.
  EXPECT_GT(r.attempts, 2000u);
  EXPECT_GT(r.rejectionRate(), 0.0);
  EXPECT_LT(r.rejectionRate(), 0.9);
}

TEST(FreeSampling, SamplesAreExactlyTheUniformDrawsThatAreFree) {
  // A second, plain implementation: draw uniformly within the limits, keep what passes isFree.
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  Rng a(11), b(11);
  const auto r = sampleFreeConfigurations(m, checker, 500, a);
  HandData d(m);
  std::vector<Eigen::VectorXd> reference;
  std::size_t draws = 0;
  while (reference.size() < 500) {
    ++draws;
    Eigen::VectorXd q = sampleUniformConfiguration(m, b);
    if (isFree(m, checker, q, d)) reference.push_back(q);
  }
  ASSERT_EQ(r.samples.cols(), 500);
  EXPECT_EQ(r.attempts, draws);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(Eigen::VectorXd(r.samples.col(i)), reference[i]);
}

TEST(FreeSampling, UniformDrawsFillTheLimitBox) {
  // Before the collision filter: each joint's marginal is uniform on its limits (chi-square, 10 bins, 20000
  // draws, 99.9% quantile of chi2(9) = 27.88).
  const auto& m = test::sdh();
  Rng rng(15);
  const int n = 20000, bins = 10;
  std::vector<std::vector<int>> count(7, std::vector<int>(bins, 0));
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd q = sampleUniformConfiguration(m, rng);
    for (int k = 0; k < 7; ++k) {
      const double u = (q[k] - m.lowerLimits()[k]) / (m.upperLimits()[k] - m.lowerLimits()[k]);
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      ++count[k][static_cast<int>(u * bins)];
    }
  }
  for (int k = 0; k < 7; ++k) {
    double chi2 = 0;
    for (int c : count[k]) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
    EXPECT_LT(chi2, 27.88) << "joint " << k;
  }
}

TEST(FreeSampling, SameSeedSameSamples) {
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  Rng a(12), b(12), c(13);
  const auto ra = sampleFreeConfigurations(m, checker, 300, a),
             rb = sampleFreeConfigurations(m, checker, 300, b);
  EXPECT_EQ(ra.samples, rb.samples);
  EXPECT_EQ(ra.attempts, rb.attempts);
  EXPECT_NE(ra.samples, sampleFreeConfigurations(m, checker, 300, c).samples);
}

TEST(FreeSampling, AttemptLimitIsAStatusNotAnException) {
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  Rng rng(14);
  const auto r = sampleFreeConfigurations(m, checker, 100, rng, FreeSamplingOptions{50});
  EXPECT_EQ(r.status, FreeSamplingResult::Status::AttemptLimitReached);
  EXPECT_EQ(r.attempts, 50u);
  EXPECT_LE(r.samples.cols(), 50);
}

TEST(FreeSampling, IsFreeRejectsOutOfLimitsAndColliding) {
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  HandData d(m);
  EXPECT_TRUE(isFree(m, checker, m.openConfiguration(), d));
  Eigen::VectorXd q = m.openConfiguration();
  q[0] = -0.5;
  EXPECT_FALSE(isFree(m, checker, q, d));
  q << M_PI / 2, 0.2, 1.2, 0.0, 0.0, 0.2, 1.2;
  EXPECT_FALSE(isFree(m, checker, q, d));
  EXPECT_FALSE(isFree(m, checker, Eigen::VectorXd::Zero(3), d));
}

}  // namespace

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"

namespace {

using tipgrasp::Rng;

TEST(Rng, SameSeedSameSequenceDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.uniform01(), y = b.uniform01(), z = c.uniform01();
    EXPECT_EQ(x, y);
    differ += x != z;
  }
  EXPECT_GT(differ, 990);
}

TEST(Rng, Mt19937_64IsTheStandardEngine) {
  // The standard fixes the 10000th output of a default-seeded mt19937_64 (seed 5489).
  Rng r(5489);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r.nextSeed();
  EXPECT_EQ(x, 9981545732273789042ULL);
}

TEST(Rng, UniformMomentsMatchTheory) {
  // Over n = 200000 draws, mean 1/2 (sd 1/sqrt(12 n) = 6.5e-4) and variance 1/12.
  Rng r(1);
  const int n = 200000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u;
    s2 += u * u;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * 6.5e-4);
  EXPECT_NEAR(var, 1.0 / 12.0, 2e-3);
}

TEST(Rng, NormalMomentsMatchTheory) {
  Rng r(2);
  const int n = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // kurtosis of a Gaussian
}

TEST(Rng, UniformIndexPassesChiSquare) {
  // 10 bins, 100000 draws: chi-square with 9 dof has its 99.9% quantile at 27.88.
  Rng r(3);
  const int n = 100000, bins = 10;
  std::vector<int> count(bins, 0);
  for (int i = 0; i < n; ++i) {
    const auto k = r.uniformIndex(bins);
    ASSERT_LT(k, static_cast<std::uint64_t>(bins));
    ++count[k];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
  EXPECT_LT(chi2, 27.88);
  EXPECT_EQ(r.uniformIndex(1), 0u);
}

TEST(Rng, GammaAndBetaMomentsMatchTheory) {
  // Gamma(k, 1): mean k, variance k; Beta(a, b): mean a/(a+b), variance ab/((a+b)^2 (a+b+1)). Both below and
  // above shape 1 (the two branches). n = 100000 draws: the mean's sd is sqrt(var/n).
  Rng r(4);
  const int n = 100000;
  for (const double k : {0.4, 1.0, 3.5}) {
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double x = r.gamma(k);
      ASSERT_GT(x, 0.0);
      s += x;
      s2 += x * x;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, k, 5 * std::sqrt(k / n)) << k;
    EXPECT_NEAR(var, k, 0.05 * k) << k;
  }
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{{1, 1}, {3, 1}, {2, 7}, {0.5, 0.5}}) {
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double x = r.beta(a, b);
      ASSERT_GE(x, 0.0);
      ASSERT_LE(x, 1.0);
      s += x;
      s2 += x * x;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    const double want_var = a * b / ((a + b) * (a + b) * (a + b + 1));
    EXPECT_NEAR(mean, a / (a + b), 5 * std::sqrt(want_var / n)) << a << "," << b;
    EXPECT_NEAR(var, want_var, 0.05 * want_var) << a << "," << b;
  }
}

TEST(RandomGeometry, VectorsAndRotationsDrawTheirComponentsInOrder) {
  // The oracle: a twin generator drawn one component at a time, x before y before z (w first for a rotation).
  Rng r(11), twin(11);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d n = tipgrasp::normalVector3(r);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(n[k], twin.normal()) << i << " component " << k;
    const Eigen::Vector3d u =
        tipgrasp::uniformVector3(r, Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 0.5, 3));
    ASSERT_EQ(u.x(), twin.uniform(-1, 1));
    ASSERT_EQ(u.y(), twin.uniform(0, 0.5));
    ASSERT_EQ(u.z(), twin.uniform(2, 3));
    const Eigen::Quaterniond q = tipgrasp::uniformRotation(r);
    const double w = twin.normal(), x = twin.normal(), y = twin.normal(), z = twin.normal();
    const double norm = std::sqrt(w * w + x * x + y * y + z * z);
    ASSERT_NEAR(q.w(), w / norm, 1e-15);
    ASSERT_NEAR(q.z(), z / norm, 1e-15);
  }
}

TEST(RandomGeometry, RotationsAreUniformOnSO3) {
  // For R uniform on SO(3), R e_x is uniform on the sphere (mean 0, E[x²] = 1/3) and the rotation angle θ has
  // density (1 - cos θ) / π on [0, π], so E[cos θ] = ∫ cos θ (1 - cos θ) / π dθ = -1/2 (sd of cos θ: 1/2).
  Rng r(12);
  const int n = 100000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double x2 = 0, cos_angle = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q = tipgrasp::uniformRotation(r);
    ASSERT_NEAR(q.norm(), 1.0, 1e-12);
    const Eigen::Vector3d v = q * Eigen::Vector3d::UnitX();
    mean += v / n;
    x2 += v.x() * v.x() / n;
    cos_angle += std::cos(Eigen::AngleAxisd(q).angle()) / n;
  }
  // Standard errors: 1/sqrt(3n) = 1.8e-3 for each mean component, sqrt(4/45 / n) = 9.4e-4 for E[x²],
  // 0.5/sqrt(n) = 1.6e-3 for E[cos θ]; the bounds are 5 of them.
  EXPECT_LT(mean.norm(), 5 * 1.8e-3 * std::sqrt(3.0));
  EXPECT_NEAR(x2, 1.0 / 3.0, 5 * 9.4e-4);
  EXPECT_NEAR(cos_angle, -0.5, 5 * 1.6e-3);
}

}  // namespace

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/grasp_code.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"

namespace {

using namespace tipgrasp;

std::vector<Contact> randomContacts(int f, Rng& rng) {
  std::vector<Contact> cs(f);
  for (auto& c : cs) {
    c.p = tipgrasp::uniformVector3(rng, -0.1, 0.1);
    c.n = tipgrasp::normalVector3(rng).normalized();
  }
  return cs;
}

Pose randomPose(Rng& rng) {
  Pose X = Pose::Identity();
  X.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
  X.translation() = tipgrasp::uniformVector3(rng, -1, 1);
  return X;
}

TEST(GraspCode, ClosedFormThreeContactsMatchesEq1) {
  // A 3-4-5 right triangle and three orthonormal normals: Eq. 1 gives (3, 5, 4)·cm and (√2, √2, √2), listed
  // there in the pair order (1,2), (2,3), (3,1); tipgrasp lists (1,2), (1,3), (2,3).
  std::vector<Contact> cs(3);
  cs[0] = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitX()};
  cs[1] = {Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d::UnitY()};
  cs[2] = {Eigen::Vector3d(0.03, 0.04, 0), -Eigen::Vector3d::UnitZ()};
  const GraspCode code = computeGraspCode(cs);
  ASSERT_EQ(code.size(), 6u);
  EXPECT_EQ(code.numFingertips(), 3u);
  EXPECT_NEAR(code.values[0], 0.03, 1e-15);  // |p1-p2|
  EXPECT_NEAR(code.values[1], 0.05, 1e-15);  // |p1-p3|
  EXPECT_NEAR(code.values[2], 0.04, 1e-15);  // |p2-p3|
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(code.values[k], std::sqrt(2.0), 1e-15);
}

TEST(GraspCode, SizeIsFTimesFMinusOneForAnyF) {
  Rng rng(1);
  for (int f = 2; f <= 6; ++f) {
    const auto code = computeGraspCode(randomContacts(f, rng));
    EXPECT_EQ(code.size(), static_cast<std::size_t>(f * (f - 1)));
    EXPECT_EQ(code.numFingertips(), static_cast<std::size_t>(f));
    EXPECT_EQ(graspCodePairs(f).size(), static_cast<std::size_t>(f * (f - 1) / 2));
  }
}

TEST(GraspCode, InvariantUnderRandomRigidTransforms) {
  Rng rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const int f = 2 + static_cast<int>(rng.uniformIndex(4));
    const auto cs = randomContacts(f, rng);
    const Pose X = randomPose(rng);
    std::vector<Contact> moved;
    for (const auto& c : cs) moved.push_back(transform(X, c));
    const auto a = computeGraspCode(cs), b = computeGraspCode(moved);
    EXPECT_LT((a.values - b.values).cwiseAbs().maxCoeff(), 1e-12) << "f = " << f;
  }
}

TEST(GraspCode, InvariantUnderFlippingEveryNormal) {
  Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    auto cs = randomContacts(4, rng);
    const auto a = computeGraspCode(cs);
    for (auto& c : cs) c.n = -c.n;
    const auto b = computeGraspCode(cs);
    EXPECT_LT((a.values - b.values).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(GraspCode, FlippingOneNormalChangesTheCode) {
  // Not invariant to a single flip: the invariance above is not vacuous.
  Rng rng(4);
  auto cs = randomContacts(3, rng);
  const auto a = computeGraspCode(cs);
  cs[0].n = -cs[0].n;
  EXPECT_GT((a.values - computeGraspCode(cs).values).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(GraspCode, RelabelingPermutesTheEntriesConsistently) {
  // Contacts relabeled by π (c'_k = c_π(k)): entry for pair (k,l) of C' equals entry for pair {π(k), π(l)} of
  // C.
  Rng rng(5);
  for (int f = 3; f <= 5; ++f) {
    const auto cs = randomContacts(f, rng);
    std::vector<int> perm(f);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      std::vector<Contact> relabeled(f);
      for (int k = 0; k < f; ++k) relabeled[k] = cs[perm[k]];
      const auto a = computeGraspCode(cs), b = computeGraspCode(relabeled);
      const auto pairs = graspCodePairs(f);
      const int np = static_cast<int>(pairs.size());
      for (int e = 0; e < np; ++e) {
        const int i = std::min(perm[pairs[e].first], perm[pairs[e].second]);
        const int j = std::max(perm[pairs[e].first], perm[pairs[e].second]);
        const int src =
            static_cast<int>(std::find(pairs.begin(), pairs.end(), std::make_pair(i, j)) - pairs.begin());
        EXPECT_DOUBLE_EQ(b.values[e], a.values[src]);
        EXPECT_DOUBLE_EQ(b.values[np + e], a.values[np + src]);
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
}

TEST(GraspCode, PositionWeightScalesOnlyPositionEntries) {
  Rng rng(6);
  const auto cs = randomContacts(3, rng);
  const auto a = computeGraspCode(cs), b = computeGraspCode(cs, GraspCodeOptions{10.0});
  EXPECT_TRUE(b.values.head(3).isApprox(10.0 * a.values.head(3), 1e-15));
  EXPECT_TRUE(b.values.tail(3).isApprox(a.values.tail(3), 1e-15));
}

TEST(GraspCode, BadInputIsRefusedWithAMessage) {
  Rng rng(7);
  auto cs = randomContacts(3, rng);
  EXPECT_THROW(computeGraspCode(std::span<const Contact>(cs.data(), 1)), InvalidArgument);
  cs[1].p.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    computeGraspCode(cs);
    FAIL() << "NaN accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("contact 1"), std::string::npos) << e.what();
  }
  cs = randomContacts(3, rng);
  EXPECT_THROW(computeGraspCode(cs, GraspCodeOptions{-1.0}), InvalidArgument);
}

}  // namespace

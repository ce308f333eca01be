#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <functional>
#include <numeric>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

Contact onSphere(const Eigen::Vector3d& dir, double r = 0.05) {
  const Eigen::Vector3d n = dir.normalized();
  return Contact{r * n, n};
}

std::vector<Contact> tetrahedron(double r = 0.05) {
  return {onSphere({1, 1, 1}, r), onSphere({1, -1, -1}, r), onSphere({-1, 1, -1}, r),
          onSphere({-1, -1, 1}, r)};
}

std::vector<Contact> equatorTriple(double r = 0.05) {
  std::vector<Contact> cs;
  for (int i = 0; i < 3; ++i)
    cs.push_back(onSphere({std::cos(2 * M_PI * i / 3), std::sin(2 * M_PI * i / 3), 0}, r));
  return cs;
}

// Independent upper bound: Q1 = min over unit u of h(u) = max_i u·w_i (the support function of the wrench
// hull). 100 000 random directions; from the best ones a shrinking random local search; and a polish step:
// the 6 wrenches most extreme along u span a candidate facet a·w = 1, and if no wrench lies beyond it, it is
// a facet of the hull, at distance 1/|a| from the origin.
double supportFunctionMin(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, Rng& rng) {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  auto h = [&](const Vec6& u) { return (u.transpose() * W).maxCoeff(); };
  auto random_unit = [&] {
    Vec6 u;
    for (int k = 0; k < 6; ++k) u[k] = rng.normal();
    return Vec6(u.normalized());
  };
  auto polish = [&](const Vec6& u) {
    std::vector<int> idx(static_cast<std::size_t>(W.cols()));
    std::iota(idx.begin(), idx.end(), 0);
    const Eigen::RowVectorXd proj = u.transpose() * W;
    std::partial_sort(idx.begin(), idx.begin() + 6, idx.end(),
                      [&](int a, int b) { return proj[a] > proj[b]; });
    Eigen::Matrix<double, 6, 6> A;
    for (int r = 0; r < 6; ++r) A.row(r) = W.col(idx[r]).transpose();
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
    if (!lu.isInvertible()) return std::numeric_limits<double>::infinity();
    const Vec6 a = lu.solve(Vec6::Ones());
    return (a.transpose() * W).maxCoeff() <= 1 + 1e-9 ? 1.0 / a.norm()
                                                      : std::numeric_limits<double>::infinity();
  };
  std::vector<std::pair<double, Vec6>> starts;
  for (int s = 0; s < 100000; ++s) {
    const auto u = random_unit();
    starts.emplace_back(h(u), u);
  }
  std::partial_sort(starts.begin(), starts.begin() + 30, starts.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  double best = starts[0].first;
  for (int s = 0; s < 30; ++s) {
    Vec6 u = starts[s].second;
    double hu = starts[s].first, step = 0.2;
    for (int it = 0; it < 3000; ++it) {
      const Vec6 v = (u + step * random_unit()).normalized();
      const double hv = h(v);
      if (hv < hu) {
        u = v;
        hu = hv;
      } else if (it % 30 == 29) {
        step *= 0.8;
      }
    }
    best = std::min({best, hu, polish(u)});
  }
  return best;
}

TEST(Q1, TwoAntipodalContactsCannotResistTorsionAboutTheirAxis) {
  // Any force at p1, p2 on the x-axis has zero torque about x: the wrenches span no x-torque, Q1 = 0.
  const std::vector<Contact> cs = {onSphere({1, 0, 0}), onSphere({-1, 0, 0})};
  const auto q = computeQ1(cs, Eigen::Vector3d::Zero(), GraspQualityOptions{2.0});
  EXPECT_FALSE(q.force_closure);
  EXPECT_EQ(q.q1, 0.0);
  const auto W = contactWrenches(cs, Eigen::Vector3d::Zero());
  EXPECT_LT(W.row(3).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Q1, FrictionlessContactsOnASphereAreNotForceClosure) {
  // With μ = 0 every force passes through the centre: no torque at all.
  GraspQualityOptions o;
  o.friction_coefficient = 0.0;
  EXPECT_FALSE(computeQ1(tetrahedron(), Eigen::Vector3d::Zero(), o).force_closure);
}

TEST(Q1, SymmetricContactsOnASphereAreForceClosureAndAgreeWithTheSupportFunction) {
  Rng rng(1);
  for (const auto& cs : {tetrahedron(), equatorTriple()}) {
    for (double mu : {0.5, 1.0}) {
      GraspQualityOptions o;
      o.friction_coefficient = mu;
      o.torque_scale = 1.0 / 0.05;
      const auto q = computeQ1(cs, Eigen::Vector3d::Zero(), o);
      ASSERT_TRUE(q.force_closure) << "f = " << cs.size() << ", mu = " << mu;
      const double bound = supportFunctionMin(contactWrenches(cs, Eigen::Vector3d::Zero(), o), rng);
      EXPECT_LE(q.q1, bound + 1e-12);
      EXPECT_GE(q.q1, 0.99 * bound) << "hull distance " << q.q1 << " vs support-function minimum " << bound;
    }
  }
}

TEST(Q1, RandomGraspsSitAtOrUnderTheSupportFunctionBound) {
  Rng rng(2), oracle_rng(20);
  int closed = 0, exact = 0;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Contact> cs;
    for (int i = 0; i < 3 + trial % 2; ++i) cs.push_back(onSphere(tipgrasp::normalVector3(rng)));
    const auto q = computeQ1(cs, Eigen::Vector3d(0.005, -0.003, 0.002), GraspQualityOptions{0.8, 8, 20.0});
    if (!q.force_closure) continue;
    ++closed;
    const double bound = supportFunctionMin(
        contactWrenches(cs, Eigen::Vector3d(0.005, -0.003, 0.002), GraspQualityOptions{0.8, 8, 20.0}),
        oracle_rng);
    EXPECT_LE(q.q1, bound + 1e-9);
    // The sampled minimum over a 5-sphere of directions can miss the nearest facet; it is rarely far off.
    EXPECT_GE(q.q1, 0.8 * bound);
    exact += std::abs(q.q1 - bound) < 1e-9 * bound;
  }
  EXPECT_GT(closed, 5);
  EXPECT_GE(3 * exact, 2 * closed)
      << "the polished support-function minimum should usually hit Q1's facet exactly";
}

TEST(Q1, InvariantUnderRigidTransformsAndContactPermutations) {
  Rng rng(3);
  const auto cs = tetrahedron();
  const Eigen::Vector3d c(0.004, 0.002, -0.001);
  const double q0 = computeQ1(cs, c).q1;
  ASSERT_GT(q0, 0);
  for (int trial = 0; trial < 20; ++trial) {
    Pose X = Pose::Identity();
    X.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
    X.translation() << rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1);
    std::vector<Contact> moved;
    for (const auto& k : cs) moved.push_back(transform(X, k));
    // Rotating the friction pyramid's edges about n changes the polytope slightly; with 8 edges the change is
    // far below this tolerance only if the edge basis moves with the contact — it need not, so compare
    // loosely for the rotation and exactly for the permutation below.
    EXPECT_NEAR(computeQ1(moved, X * c).q1, q0, 0.03 * q0);
  }
  std::vector<int> perm = {0, 1, 2, 3};
  while (std::next_permutation(perm.begin(), perm.end())) {
    std::vector<Contact> p;
    for (int i : perm) p.push_back(cs[i]);
    EXPECT_NEAR(computeQ1(p, c).q1, q0, 1e-12);
  }
}

TEST(Q1, MonotoneInFriction) {
  // A larger pyramid contains the smaller one (its edges are convex combinations of the larger's and the
  // normal), so the hull grows and Q1 cannot fall.
  for (const auto& cs : {tetrahedron(), equatorTriple()}) {
    double last = 0;
    for (double mu = 0.1; mu <= 2.0; mu += 0.1) {
      const double q = computeQ1(cs, Eigen::Vector3d::Zero(), GraspQualityOptions{mu, 8, 20.0}).q1;
      EXPECT_GE(q, last - 1e-12) << "mu = " << mu;
      last = q;
    }
    EXPECT_GT(last, 0);
  }
}

TEST(Q1, BadInputIsRefused) {
  auto cs = tetrahedron();
  EXPECT_THROW(computeQ1(std::span<const Contact>(), Eigen::Vector3d::Zero()), InvalidArgument);
  EXPECT_THROW(computeQ1(cs, Eigen::Vector3d::Zero(), GraspQualityOptions{-1.0}), InvalidArgument);
  EXPECT_THROW(computeQ1(cs, Eigen::Vector3d::Zero(), GraspQualityOptions{1.0, 2}), InvalidArgument);
  EXPECT_THROW(computeQ1(cs, Eigen::Vector3d::Zero(), GraspQualityOptions{1.0, 8, 0.0}), InvalidArgument);
  cs[2].n.setZero();
  EXPECT_THROW(computeQ1(cs, Eigen::Vector3d::Zero()), InvalidArgument);
  cs = tetrahedron();
  cs[1].p.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(computeQ1(cs, Eigen::Vector3d::Zero()), InvalidArgument);
  EXPECT_THROW(computeQ1(tetrahedron(), Eigen::Vector3d::Constant(std::nan(""))), InvalidArgument);
}

TEST(Q1, ParamsArePrintable) {
  const Json j = toJson(GraspQualityOptions{});
  EXPECT_EQ(j["friction_coefficient"], 1.0);
  EXPECT_EQ(j["cone_edges"], 8);
  EXPECT_EQ(j["torque_scale"], 1.0);
  EXPECT_EQ(j["normalize_edges"], false);
}

}  // namespace

namespace {

TEST(Q1, AxisUpperBoundHoldsOnRandomGrasps) {
  tipgrasp::Rng rng(5);
  int closed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<tipgrasp::Contact> cs;
    for (int i = 0; i < 3; ++i) cs.push_back(onSphere(tipgrasp::normalVector3(rng)));
    const auto W = tipgrasp::grasping::contactWrenches(cs, Eigen::Vector3d::Zero(), {1.0, 4, 20.0});
    const auto q = tipgrasp::grasping::computeQ1(W);
    closed += q.force_closure;
    EXPECT_LE(q.q1, tipgrasp::grasping::q1UpperBound(W) + 1e-12);
    EXPECT_GE(tipgrasp::grasping::q1UpperBound(W), 0.0);
  }
  EXPECT_GT(closed, 20);
}

}  // namespace

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Vec6 randomUnit6(tipgrasp::Rng& rng) {
  Vec6 u;
  for (int k = 0; k < 6; ++k) u[k] = rng.normal();
  return u.normalized();
}

// Every facet of the hull of W (12 points) by brute force: each 6-subset spans a hyperplane a·w = 1; it is a
// facet if no point lies beyond it. Returns the facets' a (normal/distance).
std::vector<Vec6> bruteForceFacets(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W) {
  std::vector<Vec6> facets;
  const int n = static_cast<int>(W.cols());
  std::vector<int> pick(6);
  std::function<void(int, int)> rec = [&](int start, int depth) {
    if (depth == 6) {
      Eigen::Matrix<double, 6, 6> A;
      for (int r = 0; r < 6; ++r) A.row(r) = W.col(pick[r]).transpose();
      const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
      if (!lu.isInvertible()) return;
      const Vec6 a = lu.solve(Vec6::Ones());
      if ((a.transpose() * W).maxCoeff() <= 1 + 1e-9) facets.push_back(a);
      return;
    }
    for (int i = start; i < n; ++i) {
      pick[depth] = i;
      rec(i + 1, depth + 1);
    }
  };
  rec(0, 0);
  return facets;
}

TEST(Q1RayBound, BoundsQ1FromAboveAndIsExactFromTheWeakestDirection) {
  tipgrasp::Rng rng(21);
  int closed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<tipgrasp::Contact> cs;
    const int contacts = 3 + trial % 2;
    for (int i = 0; i < contacts; ++i) cs.push_back(onSphere(tipgrasp::normalVector3(rng)));
    const auto W = contactWrenches(cs, Eigen::Vector3d(0.01, -0.005, 0.0), {1.0, trial % 3 ? 4 : 8, 20.0});
    const auto q = computeQ1(W);
    for (int k = 0; k < 5; ++k) {
      const auto ray = q1UpperBoundAlong(W, randomUnit6(rng));
      EXPECT_GE(ray.bound, q.q1 - 1e-12);
      if (ray.outside) {
        EXPECT_FALSE(q.force_closure) << "trial " << trial;
      }
      if (ray.bound > 0) {
        EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
      }
    }
    if (!q.force_closure) continue;
    ++closed;
    const auto from_weakest = q1UpperBoundAlong(W, q.weakest_directions.front());
    EXPECT_NEAR(from_weakest.bound, q.q1, 1e-9 * (1 + q.q1)) << "trial " << trial;
  }
  EXPECT_GT(closed, 40);
}

TEST(Q1RayBound, FindsTheFacetTheRayCrosses) {
  // Oracle: all facets by brute force; the ray s·u0 leaves the hull through the facet with the smallest
  // s = 1/(a·u0) over a·u0 > 0, and the bound must be that facet's distance 1/|a|.
  tipgrasp::Rng rng(22);
  int checked = 0;
  for (int trial = 0; trial < 60 && checked < 25; ++trial) {
    std::vector<tipgrasp::Contact> cs;
    for (int i = 0; i < 3; ++i) cs.push_back(onSphere(tipgrasp::normalVector3(rng)));
    const auto W = contactWrenches(cs, Eigen::Vector3d::Zero(), {1.0, 4, 20.0});
    if (!computeQ1(W).force_closure) continue;
    const auto facets = bruteForceFacets(W);
    ASSERT_FALSE(facets.empty());
    for (int k = 0; k < 4; ++k) {
      const Vec6 u0 = randomUnit6(rng);
      double s_min = std::numeric_limits<double>::infinity(), distance = 0;
      for (const auto& a : facets)
        if (const double rate = a.dot(u0); rate > 0 && 1 / rate < s_min) {
          s_min = 1 / rate;
          distance = 1 / a.norm();
        }
      const auto ray = q1UpperBoundAlong(W, u0, 100);
      ASSERT_LT(ray.pivots, 100);
      EXPECT_NEAR(ray.bound, distance, 1e-9 * (1 + distance)) << "trial " << trial;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 25);
}

TEST(Q1RayBound, DetectsAnOriginOutsideTheHull) {
  // Three contacts near the north pole of a sphere: every force has a negative z component, so no wrench
  // set of theirs contains the origin, and the polar is unbounded along +z (force part).
  std::vector<tipgrasp::Contact> cs = {onSphere({0.1, 0, 1}), onSphere({-0.05, 0.1, 1}),
                                       onSphere({0, -0.1, 1})};
  const auto W = contactWrenches(cs, Eigen::Vector3d::Zero(), {0.5, 4, 20.0});
  ASSERT_FALSE(computeQ1(W).force_closure);
  const auto ray = q1UpperBoundAlong(W, Vec6::Unit(2));
  EXPECT_TRUE(ray.outside);
  EXPECT_EQ(ray.bound, 0.0);
  EXPECT_LE((ray.direction.transpose() * W).maxCoeff(), 1e-12);
}

TEST(Q1RayBound, StaysAnUpperBoundWhenItsBasisIsSingular) {
  // The wrenches of a hand the validator met on the pen (3 contacts × 8 edges, printed with 17 digits): the
  // rays along +e_3 and −e_2 (among others) run into a basis of linearly dependent wrenches. The bound once
  // came back as 0 with no direction there (a NaN direction), which the validator and the planner took for
  // Q1 ≤ 0. Oracle: the hull's Q1, and max_i û·w_i recomputed for the direction returned.
  const double values[6][24] = {
      {-0.9807852804032304,
       -1.118734970044702,
       -1.1758756024193588,
       -1.118734970044702,
       -0.9807852804032304,
       -0.8428355907617588,
       -0.785694958387102,
       -0.8428355907617587,
       0.0,
       -0.7071067811865475,
       -1.0,
       -0.7071067811865476,
       -1.2246467991473532e-16,
       0.7071067811865475,
       1.0,
       0.7071067811865477,
       0.9978589232386036,
       0.9516119270491491,
       0.9324557940084601,
       0.9516119270491491,
       0.9978589232386036,
       1.0441059194280582,
       1.063262052468747,
       1.0441059194280582},
      {0.19509032201612844,
       -0.49842960064494524,
       -0.785694958387102,
       -0.49842960064494535,
       0.19509032201612833,
       0.8886102446772021,
       1.1758756024193588,
       0.8886102446772023,
       1.0,
       0.7071067811865476,
       6.123233995736766e-17,
       -0.7071067811865475,
       -1.0,
       -0.7071067811865477,
       -1.8369701987210297e-16,
       0.7071067811865474,
       -0.06540312923014341,
       -0.7709959405196665,
       -1.063262052468747,
       -0.7709959405196667,
       -0.06540312923014353,
       0.6401896820593798,
       0.9324557940084601,
       0.64018968205938},
      {1.0,
       0.7071067811865476,
       6.123233995736766e-17,
       -0.7071067811865475,
       -1.0,
       -0.7071067811865477,
       -1.8369701987210297e-16,
       0.7071067811865474,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -1.0,
       -0.7071067811865476,
       -6.123233995736766e-17,
       0.7071067811865475,
       1.0,
       0.7071067811865477,
       1.8369701987210297e-16,
       -0.7071067811865474},
      {-0.0665084216882056,  0.12638385266608576,  0.21410070578356216,  0.1452587947566946,
       -0.03981522259465984, -0.2327074969489512,  -0.3204243500664276,  -0.25158243903956007,
       -0.9887632593690092,  -0.6967699596355017,  0.008164224703204716, 0.7130984090419111,
       1.005091708775419,    0.7130984090419114,   0.00816422470320496,  -0.6967699596355015,
       0.02031219082050263,  0.25270163556355957,  0.34966114547397587,  0.25439315464727813,
       0.022704360049710312, -0.20968508469334668, -0.3066445946037629,  -0.21137660377706527},
      {-0.34430132034338756, -0.3593282653949033,  -0.3204243500664276,  -0.25037896032796686,
       -0.1902237355066022,  -0.17519679045508643, -0.21410070578356213, -0.28414609552202286,
       0.06782470650999146,  -0.6371094778287149,  -0.9291027775622226,  -0.637109477828715,
       0.06782470650999134,  0.7727588908486979,   1.0647521905822055,   0.7727588908486981,
       0.24990124896065663,  0.25761197072383313,  0.3066445946037629,   0.36827647453032203,
       0.4064044911170822,   0.3986937693539057,   0.34966114547397587,  0.2880292655474168},
      {0.0019393744417266388, -0.05332972218342587,  -0.0762229315856731,   -0.053329722183425875,
       0.0019393744417266325, 0.05720847106687914,   0.08010168046912637,   0.05720847106687916,
       0.06782470650999146,   0.042186331254435515,  -0.008164224703204773, -0.05373228855596916,
       -0.06782470650999146,  -0.04218633125443552,  0.008164224703204765,  0.053732288555969156,
       0.003924377180215736,  0.05919347380536825,   0.08208668320761549,   0.059193473805368255,
       0.003924377180215746,  -0.051344719444936786, -0.07423792884718401,  -0.0513447194449368}};
  Eigen::Matrix<double, 6, Eigen::Dynamic> W(6, 24);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 24; ++c) W(r, c) = values[r][c];
  const auto q = computeQ1(W);
  ASSERT_TRUE(q.force_closure);
  for (int k = 0; k < 12; ++k) {
    Vec6 u = Vec6::Zero();
    u[k % 6] = k < 6 ? 1.0 : -1.0;
    const auto ray = q1UpperBoundAlong(W, u);
    EXPECT_FALSE(ray.outside) << k;
    EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12) << k;
    EXPECT_NEAR(ray.bound, (ray.direction.transpose() * W).maxCoeff(), 1e-15) << k;
    EXPECT_GE(ray.bound, q.q1 * (1 - 1e-6)) << k;
  }
  EXPECT_EQ(q1UpperBoundAlong(W, Vec6::Zero()).bound, std::numeric_limits<double>::infinity());
}

}  // namespace

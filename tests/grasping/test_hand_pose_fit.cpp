#include <gtest/gtest.h>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

const kinematics::HandModel& sdh() {
  static const auto m =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  return m;
}

Pose randomPose(Rng& rng) {
  Pose X = Pose::Identity();
  X.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
  X.translation() << rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3);
  return X;
}

// Contacts a hand realizes exactly: fingertips at (q, X_OH), surface normals opposing the pads.
std::vector<Contact> contactsOf(const Eigen::VectorXd& q, const Pose& X_OH) {
  kinematics::HandData d(sdh());
  std::vector<Contact> out;
  for (const auto& t : kinematics::fingertipContacts(sdh(), q, d)) {
    Contact c = transform(X_OH, t);
    c.n = -c.n;
    out.push_back(c);
  }
  return out;
}

TEST(HandPoseFit, KabschRecoversAKnownPoseExactly) {
  Rng rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = kinematics::sampleUniformConfiguration(sdh(), rng);
    const Pose X = randomPose(rng);
    kinematics::HandData d(sdh());
    const auto tips = kinematics::fingertipContacts(sdh(), q, d);
    const Pose fit = fitHandPose(tips, contactsOf(q, X), 0.005);
    EXPECT_LT((fit.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(HandPoseFit, CodeMatchDrivesTheCodeResidualDown) {
  Rng rng(2);
  const GraspCodeOptions co{10.0};
  int improved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q_true = kinematics::sampleUniformConfiguration(sdh(), rng);
    const auto target = computeGraspCode(contactsOf(q_true, Pose::Identity()), co);
    Eigen::VectorXd q0 = q_true + 0.15 * Eigen::VectorXd::NullaryExpr(7, [&] { return rng.normal(); });
    const auto r = matchGraspCode(sdh(), q0, target, co);
    EXPECT_LE(r.final_residual, r.initial_residual + 1e-15);
    improved += r.final_residual < 1e-3 * (1 + r.initial_residual);
    for (int k = 0; k < 7; ++k) {
      EXPECT_GE(r.q[k], sdh().lowerLimits()[k]);
      EXPECT_LE(r.q[k], sdh().upperLimits()[k]);
    }
  }
  EXPECT_GE(improved, 20);  // the code has symmetries and limits; most starts reach a zero residual
}

TEST(HandPoseFit, JointRefinementReachesReachableContacts) {
  // From a perturbed start, joints and pose are refined until the fingertips sit on contacts that some
  // configuration reaches exactly: ε → 0 (to well under a millimetre).
  Rng rng(3);
  int solved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q_true = kinematics::sampleUniformConfiguration(sdh(), rng);
    const Pose X = randomPose(rng);
    const auto contacts = contactsOf(q_true, X);
    const Eigen::VectorXd q0 = (q_true + 0.1 * Eigen::VectorXd::NullaryExpr(7, [&] { return rng.normal(); }))
                                   .cwiseMax(sdh().lowerLimits())
                                   .cwiseMin(sdh().upperLimits());
    kinematics::HandData d(sdh());
    const Pose X0 = fitHandPose(kinematics::fingertipContacts(sdh(), q0, d), contacts, 0.005);
    const auto r = refineGrasp(sdh(), q0, X0, contacts);
    solved += r.epsilon < 1e-4;
    // ε is what it says: the stacked fingertip offsets.
    double e2 = 0;
    for (int i = 0; i < 3; ++i) e2 += (r.fingertips_O[i].p - contacts[i].p).squaredNorm();
    EXPECT_NEAR(r.epsilon, std::sqrt(e2), 1e-15);
  }
  EXPECT_GE(solved, 27);
}

TEST(HandPoseFit, MismatchedSizesAreRefused) {
  std::vector<Contact> two(2), three(3);
  EXPECT_THROW(fitHandPose(two, three, 0.0), InvalidArgument);
  EXPECT_THROW(refineGrasp(sdh(), sdh().openConfiguration(), Pose::Identity(), two), InvalidArgument);
  EXPECT_THROW(matchGraspCode(sdh(), sdh().openConfiguration(), GraspCode{Eigen::VectorXd::Zero(4)}, {}),
               InvalidArgument);
}

}  // namespace

#include "ceres_grasp_refinement.hpp"

namespace {

// Contacts no configuration reaches: each pushed 1–3 cm away from their centroid.
void pushApart(std::vector<Contact>& contacts, Rng& rng) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : contacts) centroid += c.p / static_cast<double>(contacts.size());
  for (auto& c : contacts) c.p += rng.uniform(0.01, 0.03) * (c.p - centroid).normalized();
}

// A start near q_true: 0.1 rad normal noise per joint, clamped to the limits.
Eigen::VectorXd perturbedStart(const Eigen::VectorXd& q_true, Rng& rng) {
  return (q_true + 0.1 * Eigen::VectorXd::NullaryExpr(q_true.size(), [&] { return rng.normal(); }))
      .cwiseMax(sdh().lowerLimits())
      .cwiseMin(sdh().upperLimits());
}

TEST(HandPoseFit, JointRefinementReachesTheMinimumCeresFinds) {
  // Second implementation: the same least-squares problem solved by Ceres (bounded joints, pose on a
  // left-SE(3) manifold). From the same start both must end at the same cost, on reachable contacts (ε → 0)
  // and on contacts no configuration reaches (a residual minimum: contacts pushed 1–3 cm apart).
  Rng rng(31);
  int compared = 0;
  double sum_ours = 0, sum_ceres = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const Eigen::VectorXd q_true = kinematics::sampleUniformConfiguration(sdh(), rng);
    const Pose X = randomPose(rng);
    auto contacts = contactsOf(q_true, X);
    if (trial % 2) pushApart(contacts, rng);
    const Eigen::VectorXd q0 = perturbedStart(q_true, rng);
    kinematics::HandData d(sdh());
    const Pose X0 = fitHandPose(kinematics::fingertipContacts(sdh(), q0, d), contacts, 0.005);
    LeastSquaresOptions o;
    o.max_iterations = 200;
    const auto ours = refineGrasp(sdh(), q0, X0, contacts, o);
    const auto ceres = test_support::refineGraspWithCeres(sdh(), q0, X0, contacts, o);
    auto cost = [&](const GraspFitResult& r) {
      double c = 0;
      for (int i = 0; i < 3; ++i)
        c += (r.fingertips_O[i].p - contacts[i].p).squaredNorm() +
             o.normal_weight * o.normal_weight * (r.fingertips_O[i].n + contacts[i].n).squaredNorm();
      return c;
    };
    ASSERT_TRUE(ceres.converged) << "trial " << trial;
    if (trial % 2 == 0) {  // reachable: both at ε ≈ 0
      EXPECT_LT(ours.epsilon, 1e-6) << "trial " << trial;
      EXPECT_LT(ceres.fit.epsilon, 1e-6) << "trial " << trial;
    } else {
      // Unreachable: 13 unknowns, 18 residuals, a flat valley of near-equal minima; the two solvers stop at
      // different points of it (joints up to 0.3 rad apart), so compare costs: measured ours/Ceres 0.43–1.22.
      EXPECT_LE(cost(ours), 1.3 * cost(ceres.fit)) << "trial " << trial;
      sum_ours += cost(ours);
      sum_ceres += cost(ceres.fit);
    }
    ++compared;
  }
  EXPECT_EQ(compared, 24);
  EXPECT_LE(sum_ours, 1.05 * sum_ceres);
}

}  // namespace

namespace {

// The refinement's cost Σ‖X p_i(q) − c_i‖² + s² Σ‖R n_i(q) + n_i‖² and its gradient by central differences
// (the oracle: no Jacobian of ours), over q and the six left-SE(3) pose directions. At a joint limit the
// difference is one-sided, inward.
struct RefinementCost {
  std::vector<Contact> contacts;
  double s = 0.005;
  double operator()(const Eigen::VectorXd& q, const Pose& X) const {
    kinematics::HandData d(sdh());
    const auto tips = kinematics::fingertipContacts(sdh(), q, d);
    double c = 0;
    for (std::size_t i = 0; i < tips.size(); ++i) {
      const Contact t = transform(X, tips[i]);
      c += (t.p - contacts[i].p).squaredNorm() + s * s * (t.n + contacts[i].n).squaredNorm();
    }
    return c;
  }
  // Projected gradient: at a bound, the component pointing out of the box is dropped.
  Eigen::VectorXd projectedGradient(const Eigen::VectorXd& q, const Pose& X) const {
    const Eigen::Index d = q.size();
    Eigen::VectorXd g(d + 6);
    const double h = 1e-6;
    const auto& lo = sdh().lowerLimits();
    const auto& hi = sdh().upperLimits();
    for (Eigen::Index k = 0; k < d; ++k) {
      Eigen::VectorXd a = q, b = q;
      a[k] = std::max(lo[k], q[k] - h);
      b[k] = std::min(hi[k], q[k] + h);
      g[k] = ((*this)(b, X) - (*this)(a, X)) / (b[k] - a[k]);
      if ((q[k] <= lo[k] && g[k] > 0) || (q[k] >= hi[k] && g[k] < 0)) g[k] = 0;
    }
    for (int k = 0; k < 6; ++k) {
      auto moved = [&](double t) {
        Pose D = Pose::Identity();
        if (k < 3)
          D.linear() = Eigen::AngleAxisd(t, Eigen::Vector3d::Unit(k)).toRotationMatrix();
        else
          D.translation() = t * Eigen::Vector3d::Unit(k - 3);
        return Pose(D * X);
      };
      g[d + k] = ((*this)(q, moved(h)) - (*this)(q, moved(-h))) / (2 * h);
    }
    return g;
  }
};

TEST(HandPoseFit, JointRefinementEndsAtAStationaryPointOfTheBoundedProblem) {
  // First-order optimality (KKT) of the bound-constrained least squares (200 iterations at most): on
  // contacts no configuration reaches (pushed 1–3 cm apart), and on contacts made by a hand with one joint
  // beyond its limit (the minimum then has that joint at its limit), the projected gradient at the result
  // is small against the start's. Measured: before the solver held joints at an active limit fixed, it used
  // all 200 iterations in 15 of 16 trials and stopped at 0.009–2.0 of the start's projected gradient (1 of
  // 16 below 1e-4); with it, 15 of 16 end below 1e-5 (the last at 0.017, still descending).
  Rng rng(77);
  const auto& lo = sdh().lowerLimits();
  const auto& hi = sdh().upperLimits();
  int at_limit = 0, stationary = 0;
  for (int trial = 0; trial < 16; ++trial) {
    Eigen::VectorXd q_true = kinematics::sampleUniformConfiguration(sdh(), rng);
    const Pose X = randomPose(rng);
    if (trial % 2) {  // one joint 0.1–0.3 rad beyond a limit
      const auto k = static_cast<Eigen::Index>(rng.uniformIndex(7));
      q_true[k] = rng.uniform01() < 0.5 ? lo[k] - rng.uniform(0.1, 0.3) : hi[k] + rng.uniform(0.1, 0.3);
    }
    RefinementCost cost{contactsOf(q_true, X)};
    if (trial % 2 == 0) pushApart(cost.contacts, rng);
    const Eigen::VectorXd q0 = perturbedStart(q_true, rng);
    kinematics::HandData d(sdh());
    const Pose X0 = fitHandPose(kinematics::fingertipContacts(sdh(), q0, d), cost.contacts, cost.s);
    LeastSquaresOptions o;
    o.max_iterations = 200;
    const auto fit = refineGrasp(sdh(), q0, X0, cost.contacts, o);
    const double g0 = cost.projectedGradient(q0, X0).norm();
    const double g1 = cost.projectedGradient(fit.q, fit.X_OH).norm();
    EXPECT_LT(g1, 0.05 * g0) << "trial " << trial << ": |grad| " << g0 << " -> " << g1;
    stationary += g1 < 1e-4 * g0;
    EXPECT_LE(cost(fit.q, fit.X_OH), cost(q0, X0)) << "trial " << trial;
    for (Eigen::Index k = 0; k < 7; ++k) at_limit += fit.q[k] <= lo[k] || fit.q[k] >= hi[k];
  }
  EXPECT_GE(stationary, 14);
  EXPECT_GE(at_limit, 8);  // the limits are really active in these problems
}

}  // namespace

// The hand approaches a grasp pre-shaped (approachPreshape), and the arm check sweeps the pre-shaped hand
// along the approach. On the Toblerone bar standing on its end, pinched across two of its faces, the closed
// hand cannot slide in along its approach axis (its distal links lie along the faces and would cut into
// them), the pre-shaped one can; an exact separating-axis depth of every hand box into the prism (no FCL,
// no surface samples) checks the pre-shaped approach independently. A grasp with a finger at its joint
// limit, which cannot back off along its contact normal, still gets a pre-shape with every fingertip clear
// of the object.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "arm_fixture.hpp"
#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/placement.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

// The catalog's Toblerone prism (primitive_shapes: triangle of side s in the xz-plane, centroid at the
// origin, extruded along y over the length L).
constexpr double kSide = 0.037, kLength = 0.21;
const double kHeight = kSide * std::sqrt(3.0) / 2;

// The centre of rectangular face k at y, outward normal: 0 the bottom (z = −h/3), 1 and 2 the slanted faces
// (x > 0 and x < 0).
Contact faceCentre(int k, double y) {
  Contact c;
  c.p = Eigen::Vector3d(0.0, y, -kHeight / 3);
  c.n = -Eigen::Vector3d::UnitZ();
  if (k > 0) {
    const double s = k == 1 ? 1.0 : -1.0;
    c.p = Eigen::Vector3d(s * kSide / 4, y, kHeight / 6);
    c.n = Eigen::Vector3d(s * std::sqrt(3.0) / 2, 0.0, 0.5);
  }
  return c;
}

// How far p (object frame) lies outside the prism: the largest of its five face planes' signed distances,
// a lower bound on the distance to the solid for a point outside it (each face's plane supports it).
double outsidePrism(const Eigen::Vector3d& p) {
  double d = std::abs(p.y()) - kLength / 2;
  for (int k = 0; k < 3; ++k) {
    const Contact c = faceCentre(k, 0.0);
    d = std::max(d, c.n.dot(p - c.p));
  }
  return d;
}

// The exact penetration depth of the prism into each of the hand's boxes at (q, X_OH); the deepest, and
// whether it is a fingertip link's.
std::pair<double, bool> deepestHandBoxIntoPrism(const Eigen::VectorXd& q, const Pose& X_OH,
                                                const std::vector<int>& fingertip_links) {
  std::vector<Eigen::Vector3d> vertices;
  for (double y : {-kLength / 2, kLength / 2})
    for (const Eigen::Vector2d& v :
         {Eigen::Vector2d(-kSide / 2, -kHeight / 3), Eigen::Vector2d(kSide / 2, -kHeight / 3),
          Eigen::Vector2d(0, 2 * kHeight / 3)})
      vertices.emplace_back(v.x(), y, v.y());
  std::vector<Eigen::Vector3d> normals = {Eigen::Vector3d::UnitY()}, edges = {Eigen::Vector3d::UnitY()};
  for (int k = 0; k < 3; ++k) {
    normals.push_back(faceCentre(k, 0.0).n);
    edges.push_back(Eigen::Vector3d::UnitY().cross(faceCentre(k, 0.0).n));
  }
  kinematics::HandData data(fx().hand);
  kinematics::forwardKinematics(fx().hand, q, data);
  double worst = 0.0;
  bool worst_is_pad = false;
  for (std::size_t l = 0; l < fx().hand.links().size(); ++l)
    for (const auto& s : fx().hand.links()[l].collision) {
      if (s.type != kinematics::CollisionShape::Type::Box) continue;
      const Pose X_SO = (X_OH * data.X_HL[l] * s.X_LS).inverse();  // the box's centre frame S
      std::vector<Eigen::Vector3d> v_S, n_S, e_S;
      for (const auto& v : vertices) v_S.push_back(X_SO * v);
      for (const auto& n : normals) n_S.push_back(X_SO.linear() * n);
      for (const auto& e : edges) e_S.push_back(X_SO.linear() * e);
      const double depth = convexPenetrationIntoBox(s.size / 2.0, v_S, n_S, e_S);
      if (depth > worst) {
        worst = depth;
        worst_is_pad = std::count(fingertip_links.begin(), fingertip_links.end(), static_cast<int>(l)) > 0;
      }
    }
  return {worst, worst_is_pad};
}

struct FittedGrasp {
  Eigen::VectorXd q;
  Pose X_OH;
};

// Hand-valid fits (table included) of the side pinch: fingers 0 and 2 on face `fingers` 33 mm either side
// of y0, the thumb on face `thumb` at y0; from seeded random starts.
std::vector<FittedGrasp> sidePinches(const ObjectModel& bar, const Pose& X_WO, const std::vector<Contact>& c,
                                     int wanted, Rng& rng) {
  const auto scene = tableOnlyScene(X_WO);
  const auto& hand = fx().hand;
  kinematics::HandData data(hand);
  std::vector<FittedGrasp> out;
  for (int attempt = 0; attempt < 400 && static_cast<int>(out.size()) < wanted; ++attempt) {
    Eigen::VectorXd q0(hand.numActuated());
    for (Eigen::Index j = 0; j < q0.size(); ++j)
      q0[j] = rng.uniform(hand.lowerLimits()[j], hand.upperLimits()[j]);
    const auto tips = kinematics::fingertipContacts(hand, q0, data);
    const auto fit = refineGrasp(hand, q0, fitHandPose(tips, c, 0.005), c);
    if (fx().planner.validator()
            .validate(bar, fit.q, fit.X_OH, c, testOptions().validation, scene.get())
            .valid())
      out.push_back({fit.q, fit.X_OH});
  }
  return out;
}

TEST(ApproachPreshape, TheStandingBarIsApproachedPreshapedAndClearOfItAllTheWay) {
  const ObjectModel bar = fx().catalog.loadObject("toblerone");
  ASSERT_FALSE(bar.restsFlat());
  const Pose X_WO = restingPoseOnTable(bar, 0.0, 0.0, 0.3);
  ASSERT_NEAR((X_WO.linear() * Eigen::Vector3d::UnitY()).z(), 1.0, 1e-12);  // standing on its end
  const std::vector<Contact> c = {faceCentre(1, 0.03 - 0.033), faceCentre(2, 0.03),
                                  faceCentre(1, 0.03 + 0.033)};
  Rng rng(5);
  const auto grasps = sidePinches(bar, X_WO, c, 12, rng);
  ASSERT_GE(grasps.size(), 6u);
  const ArmGraspChecker arm(defaultCell(), fx().hand, fx().planner.validator());
  const auto scene = tableOnlyScene(X_WO);
  const ValidationOptions& validation = testOptions().validation;
  const std::vector<int>& pads = fx().planner.validator().fingertipLinks();
  kinematics::HandData data(fx().hand);
  int closed_refused = 0, preshaped_executable = 0;
  for (const auto& g : grasps) {
    const auto pre = approachPreshape(fx().hand, bar, g.q, g.X_OH, c, MotionOptions{});
    ASSERT_TRUE(pre.has_value());
    // Every fingertip backed off at least a quarter of the 2 cm opening along its contact's normal.
    const auto tips = kinematics::fingertipContacts(fx().hand, *pre, data);
    for (std::size_t i = 0; i < tips.size(); ++i) EXPECT_GE(outsidePrism(g.X_OH * tips[i].p), 0.005 - 1e-6);
    const auto closed = arm.check(bar, X_WO, g.q, g.X_OH, scene.get(), validation);
    const auto preshaped = arm.check(bar, X_WO, g.q, g.X_OH, scene.get(), validation, pre);
    // The exact depths along the approach, 1 mm apart: the worst excess over the link's allowance, for the
    // closed and the pre-shaped hand.
    const Pose X_WH = X_WO * g.X_OH;
    const Eigen::Vector3d back_W = -(X_WH.linear() * Eigen::Vector3d::UnitZ());
    auto worstExcess = [&](const Eigen::VectorXd& q_hand) {
      double worst = -std::numeric_limits<double>::infinity();
      for (double s = 0.0; s <= arm.options().approach_distance + 1e-9; s += 0.001) {
        Pose X_WHs = X_WH;
        X_WHs.translation() += s * back_W;
        const auto [depth, is_pad] = deepestHandBoxIntoPrism(q_hand, X_WO.inverse() * X_WHs, pads);
        worst = std::max(worst, depth - (is_pad ? validation.fingertip_link_penetration
                                                : validation.other_link_penetration));
      }
      return worst;
    };
    if (closed.failure == ArmCheckFailure::CollisionOnApproach) {
      ++closed_refused;
      EXPECT_GT(worstExcess(g.q), 0.002);  // the exact depths agree: the closed hand cuts into the bar
    }
    if (!preshaped.executable()) continue;
    ++preshaped_executable;
    // The checker samples the approach every 1 cm; between its samples a link may go a fraction of a
    // millimetre deeper than its allowance.
    EXPECT_LE(worstExcess(*pre), 0.0005);
  }
  // The closed hand is refused on the approach where the pre-shaped one passes.
  EXPECT_GE(closed_refused, 3);
  EXPECT_GE(preshaped_executable, 3);
}

TEST(ApproachPreshape, AFingerAtItsLimitStillOpensClearOfTheObject) {
  // The planner's grasp of the standing bar with finger 0 pressing on its top end, its proximal joint at the
  // lower limit (−π/2): backing off along the top's normal needs that joint past its limit.
  const ObjectModel bar = fx().catalog.loadObject("toblerone");
  Eigen::VectorXd q(7);
  q << 0.673, -1.5707963, 1.049, 0.875, -1.448, -0.202, 0.001;
  std::vector<Contact> c(3);
  c[0] = {Eigen::Vector3d(0.0081, kLength / 2, 0.0066), Eigen::Vector3d::UnitY()};
  c[1] = {Eigen::Vector3d(-0.0079, -0.0131, 0.0077), faceCentre(2, 0.0).n};
  c[2] = {Eigen::Vector3d(0.0089, -0.0573, 0.0059), faceCentre(1, 0.0).n};
  kinematics::HandData data(fx().hand);
  const auto tips = kinematics::fingertipContacts(fx().hand, q, data);
  const Pose X_OH = fitHandPose(tips, c, 0.005);
  const auto pre = approachPreshape(fx().hand, bar, q, X_OH, c, MotionOptions{});
  ASSERT_TRUE(pre.has_value());
  fx().hand.checkConfiguration(*pre);
  const auto opened = kinematics::fingertipContacts(fx().hand, *pre, data);
  for (std::size_t i = 0; i < opened.size(); ++i)
    EXPECT_GE(outsidePrism(X_OH * opened[i].p), 0.005 - 1e-3) << "fingertip " << i;
  // A wrong number of contacts is refused, naming what was expected.
  try {
    approachPreshape(fx().hand, bar, q, X_OH, {c[0], c[1]}, MotionOptions{});
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("3 (one per fingertip)"), std::string::npos) << e.what();
  }
}

}  // namespace

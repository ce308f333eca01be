#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

// Independent oracles over the SDH's box geometry (no FCL):
// - overlap is certain if a vertex or the centre of one box lies inside the other box;
// - overlap is impossible if the boxes' bounding spheres are apart.
struct WorldBox {
  Pose X_HB;
  Eigen::Vector3d half;
};

std::vector<std::vector<WorldBox>> worldBoxes(const HandModel& m, const HandData& d) {
  std::vector<std::vector<WorldBox>> out(m.links().size());
  for (std::size_t l = 0; l < m.links().size(); ++l)
    for (const auto& s : m.links()[l].collision)
      if (s.type == CollisionShape::Type::Box) out[l].push_back({d.X_HL[l] * s.X_LS, 0.5 * s.size});
  return out;
}

bool inside(const WorldBox& b, const Eigen::Vector3d& p_H) {
  const Eigen::Vector3d p_B = b.X_HB.inverse() * p_H;
  return (p_B.cwiseAbs().array() < b.half.array()).all();
}

bool certainOverlap(const WorldBox& a, const WorldBox& b) {
  for (int c = 0; c < 9; ++c) {
    const Eigen::Vector3d v =
        c == 8 ? Eigen::Vector3d::Zero()
               : Eigen::Vector3d((c & 1 ? 1 : -1) * a.half.x(), (c & 2 ? 1 : -1) * a.half.y(),
                                 (c & 4 ? 1 : -1) * a.half.z());
    if (inside(b, a.X_HB * v)) return true;
  }
  return false;
}

bool spheresApart(const WorldBox& a, const WorldBox& b) {
  return (a.X_HB.translation() - b.X_HB.translation()).norm() > a.half.norm() + b.half.norm();
}

bool excluded(const HandModel& m, int a, int b) {
  const auto& ex = m.excludedCollisionPairs();
  return std::find(ex.begin(), ex.end(), std::make_pair(a, b)) != ex.end();
}

TEST(SelfCollision, SdhChecksAllNonAdjacentPairsOfItsTenBodies) {
  // 10 links with geometry (palm, 3 knuckles, 3 proximal, 3 distal): 45 pairs minus 9 adjacent ones minus the
  // sidecar's 3 palm–proximal pairs (box-approximation artifacts, see sdh.hand.json).
  const SelfCollisionChecker checker(test::sdh());
  EXPECT_EQ(checker.numCheckedPairs(), 33u);
}

TEST(SelfCollision, OpenSdhIsFree) {
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  HandData d(m);
  forwardKinematics(m, m.openConfiguration(), d);
  EXPECT_FALSE(checker.inCollision(d));
  EXPECT_TRUE(checker.collidingPairs(d).empty());
}

TEST(SelfCollision, SdhFingersCrossedCollide) {
  // Knuckle at 90°: fingers 1 and 2 face each other across y = 0. Bending both (proximal 0.2, distal 1.2 rad)
  // brings their distal links onto each other.
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  HandData d(m);
  Eigen::VectorXd q(7);
  q << M_PI / 2, 0.2, 1.2, 0.0, 0.0, 0.2, 1.2;
  forwardKinematics(m, q, d);
  const auto boxes = worldBoxes(m, d);
  const int f13 = m.linkIndex("sdh_finger_13_link"), f23 = m.linkIndex("sdh_finger_23_link");
  bool oracle = false;
  for (const auto& a : boxes[f13])
    for (const auto& b : boxes[f23]) oracle = oracle || certainOverlap(a, b) || certainOverlap(b, a);
  ASSERT_TRUE(oracle) << "the test configuration does not cross the fingers";
  EXPECT_TRUE(checker.inCollision(d));
  const auto pairs = checker.collidingPairs(d);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(std::min(f13, f23), std::max(f13, f23))),
            pairs.end());
}

TEST(SelfCollision, AgreesWithBoxOraclesOnRandomConfigurations) {
  // Per checked link pair: certain overlap => FCL reports the pair; bounding spheres apart => it does not.
  const auto& m = test::sdh();
  const SelfCollisionChecker checker(m);
  HandData d(m);
  Rng rng(9);
  int certain = 0, impossible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    forwardKinematics(m, sampleUniformConfiguration(m, rng), d);
    const auto boxes = worldBoxes(m, d);
    const auto reported = checker.collidingPairs(d);
    for (int a = 0; a < static_cast<int>(boxes.size()); ++a)
      for (int b = a + 1; b < static_cast<int>(boxes.size()); ++b) {
        if (boxes[a].empty() || boxes[b].empty() || excluded(m, a, b)) continue;
        bool any_certain = false, all_apart = true;
        for (const auto& ba : boxes[a])
          for (const auto& bb : boxes[b]) {
            any_certain = any_certain || certainOverlap(ba, bb) || certainOverlap(bb, ba);
            all_apart = all_apart && spheresApart(ba, bb);
          }
        // The palm's flange cylinder is not a box: it sits under the palm box, out of every checked link's
        // reach.
        const bool fcl = std::find(reported.begin(), reported.end(), std::make_pair(a, b)) != reported.end();
        if (any_certain) {
          ++certain;
          EXPECT_TRUE(fcl) << "trial " << trial << ": " << m.links()[a].name << " / " << m.links()[b].name;
        }
        if (all_apart) {
          ++impossible;
          EXPECT_FALSE(fcl) << "trial " << trial << ": " << m.links()[a].name << " / " << m.links()[b].name;
        }
      }
    EXPECT_EQ(checker.inCollision(d), !reported.empty());
  }
  EXPECT_GT(certain, 100);
  EXPECT_GT(impossible, 1000);
}

TEST(SelfCollision, SidecarExclusionsRemovePairs) {
  const std::string urdf = test::readFile(test::fourFingerUrdf());
  std::string side =
      test::readFile(std::filesystem::path(test::fourFingerUrdf()).replace_extension(".hand.json"));
  const auto base = HandModel::fromUrdfString(urdf, side, test::fourFingerUrdf().parent_path());
  const std::string pair = R"([["f2_prox", "f2_dist"]])";
  const std::size_t at = side.find(pair);
  ASSERT_NE(at, std::string::npos);
  side.replace(at, pair.size(), "[]");
  const auto without = HandModel::fromUrdfString(urdf, side, test::fourFingerUrdf().parent_path());
  EXPECT_EQ(SelfCollisionChecker(without).numCheckedPairs(),
            SelfCollisionChecker(base).numCheckedPairs() + 1);
}

TEST(SelfCollision, FourFingerHandOpenIsFreeAndFingersMeetingInTheMiddleCollide) {
  const auto& m = test::fourFinger();
  const SelfCollisionChecker checker(m);
  HandData d(m);
  forwardKinematics(m, m.openConfiguration(), d);
  EXPECT_FALSE(checker.inCollision(d));
  // Every pitch joint at 1.2 rad bends all four fingers (each yawed to face the palm centre) into the middle.
  Eigen::VectorXd q = m.openConfiguration();
  for (int k = 0; k < m.numActuated(); ++k)
    if (m.joints()[m.actuatedJoints()[k]].name.find("pitch1") != std::string::npos) q[k] = 1.2;
  forwardKinematics(m, q, d);
  EXPECT_TRUE(checker.inCollision(d));
}

}  // namespace

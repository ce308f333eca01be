// Collision primitives against closed forms and against each other: a mesh cube behaves as the box it is, and
// a sphere touches a box exactly when its centre is within its radius of the box.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

// base (a 2 cm box at the origin) -> slide x -> slide y -> turn z -> "probe" carrying GEOMETRY.
std::string probeHand(const std::string& geometry) {
  return R"(<?xml version="1.0"?><robot name="probe">
  <link name="base"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="sx"/><axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
  <link name="sx"/>
  <joint name="y" type="prismatic"><parent link="sx"/><child link="sy"/><axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
  <link name="sy"/>
  <joint name="t" type="revolute"><parent link="sy"/><child link="probe"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <link name="probe"><collision><geometry>)" +
         geometry + R"(</geometry></collision></link></robot>)";
}
constexpr const char* kSidecar = R"({"fingertips": [{"link": "probe", "normal": [1, 0, 0]}]})";

TEST(CollisionShapes, MeshCubeAgreesWithTheEqualBox) {
  const auto dir = test::fourFingerUrdf().parent_path();  // holds cube.stl, side 0.02 m
  const auto mesh = HandModel::fromUrdfString(probeHand(R"(<mesh filename="cube.stl"/>)"), kSidecar, dir);
  const auto box = HandModel::fromUrdfString(probeHand(R"(<box size="0.02 0.02 0.02"/>)"), kSidecar, dir);
  const SelfCollisionChecker cm(mesh), cb(box);
  ASSERT_EQ(cm.numCheckedPairs(), 1u);
  HandData dm(mesh), db(box);
  Rng rng(30);
  int hits = 0, disagree = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::VectorXd q = sampleUniformConfiguration(mesh, rng);
    forwardKinematics(mesh, q, dm);
    forwardKinematics(box, q, db);
    const bool a = cm.inCollision(dm), b = cb.inCollision(db);
    hits += b;
    disagree += a != b;
  }
  EXPECT_GT(hits, 300);
  EXPECT_LT(hits, 2700);
  EXPECT_EQ(disagree, 0);
}

TEST(CollisionShapes, SphereTouchesBoxWithinItsRadius) {
  const double r = 0.008;
  const auto hand = HandModel::fromUrdfString(probeHand(R"(<sphere radius="0.008"/>)"), kSidecar);
  const SelfCollisionChecker checker(hand);
  HandData d(hand);
  Rng rng(31);
  int hits = 0, checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::VectorXd q = sampleUniformConfiguration(hand, rng);
    forwardKinematics(hand, q, d);
    // Distance from the sphere centre (x, y, 0) to the box [-0.01, 0.01]^3.
    const Eigen::Vector3d c(q[0], q[1], 0.0);
    const double dist = (c.cwiseAbs() - Eigen::Vector3d::Constant(0.01)).cwiseMax(0.0).norm();
    if (std::abs(dist - r) < 1e-6) continue;  // too close to call
    ++checked;
    hits += dist < r;
    EXPECT_EQ(checker.inCollision(d), dist < r) << "centre " << c.transpose() << ", distance " << dist;
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(checked, 2900);
}

TEST(CollisionShapes, CylinderAlongZTouchesBoxLikeADiscInThePlane) {
  // A vertical cylinder (r = 5 mm, 2 cm long) centred in the box's mid-plane: it overlaps the box exactly
  // when a disc of the same radius does in the xy-plane.
  const double r = 0.005;
  const auto hand =
      HandModel::fromUrdfString(probeHand(R"(<cylinder radius="0.005" length="0.02"/>)"), kSidecar);
  const SelfCollisionChecker checker(hand);
  HandData d(hand);
  Rng rng(32);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::VectorXd q = sampleUniformConfiguration(hand, rng);
    forwardKinematics(hand, q, d);
    const Eigen::Vector2d c(q[0], q[1]);
    const double dist = (c.cwiseAbs() - Eigen::Vector2d::Constant(0.01)).cwiseMax(0.0).norm();
    if (std::abs(dist - r) < 1e-6) continue;
    hits += dist < r;
    EXPECT_EQ(checker.inCollision(d), dist < r) << "centre " << c.transpose();
  }
  EXPECT_GT(hits, 100);
}

TEST(CollisionShapes, MissingMeshFileIsAClearError) {
  test::expectThrowWith<FileError>(
      [] { HandModel::fromUrdfString(probeHand(R"(<mesh filename="nope.stl"/>)"), kSidecar, "/tmp"); },
      {"nope.stl", "no such file"});
}

TEST(CollisionShapes, DegenerateBoxIsRefused) {
  test::expectThrowWith<ModelError>(
      [] { HandModel::fromUrdfString(probeHand(R"(<box size="0.02 0 0.02"/>)"), kSidecar); }, {"positive"});
}

}  // namespace

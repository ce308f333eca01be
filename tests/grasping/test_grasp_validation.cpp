// The validator on hands placed by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>

#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

TEST(Validator, HandInsideTheObjectPenetrates) {
  // The open hand with its palm at the centre of a 10 cm box: links are inside the box.
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  const auto depth =
      fx().planner.validator().linkPenetrations(box, fx().hand.openConfiguration(), Pose::Identity());
  EXPECT_GT(depth[fx().hand.linkIndex("sdh_palm_link")], 0.01);
  Pose far = Pose::Identity();
  far.translation() << 1.0, 0, 0;
  for (double d : fx().planner.validator().linkPenetrations(box, fx().hand.openConfiguration(), far))
    EXPECT_EQ(d, 0.0);
}

// validate() stops at the first link over its allowance (pad links last): the verdict must be the one of
// the depths of every link that may penetrate (linkPenetrations of the links linkMayPenetrate keeps, and
// validate with all_checks), and what it reports a depth of a link over the allowance. Seeded hands around a
// box, each with its own fingertips as the contacts (ε = 0, normals aligned), so that the penetration check
// decides.
TEST(Validator, StoppingAtTheFirstPenetratingLinkKeepsTheVerdict) {
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.06, 0.04)));
  const auto& v = fx().planner.validator();
  const ValidationOptions o;
  Rng rng(17);
  int penetrating = 0, clear = 0, stopped_early = 0, by_bound = 0;
  for (int n = 0; n < 600; ++n) {
    const auto [q, X_OH] = randomHand(rng, Eigen::Vector3d::Zero(), 0.12);
    kinematics::HandData data(fx().hand);
    std::vector<Contact> contacts;
    for (const auto& t : kinematics::fingertipContacts(fx().hand, q, data))
      contacts.push_back(Contact{X_OH * t.p, -(X_OH.linear() * t.n)});
    const auto fast = v.validate(box, q, X_OH, contacts, o);
    if (fast.failure == ValidationFailure::SelfCollision) continue;
    const auto all = v.validate(box, q, X_OH, contacts, o, nullptr, true);
    const auto depth = v.linkPenetrations(box, q, X_OH);
    const auto may = v.linkMayPenetrate(box, q, X_OH, o);
    bool over = false;
    double deepest_may = 0.0;
    for (std::size_t l = 0; l < depth.size(); ++l) {
      if (!may[l]) continue;  // cleared: within its allowance (the test below checks that independently)
      const bool tip = std::find(v.fingertipLinks().begin(), v.fingertipLinks().end(), static_cast<int>(l)) !=
                       v.fingertipLinks().end();
      over = over || depth[l] > (tip ? o.fingertip_link_penetration : o.other_link_penetration);
      deepest_may = std::max(deepest_may, depth[l]);
    }
    EXPECT_EQ(fast.failure == ValidationFailure::ObjectPenetration, over) << n;
    EXPECT_EQ(all.failure, fast.failure) << n;
    EXPECT_LE(all.max_penetration, deepest_may + 1e-12) << n;
    if (over) {
      ++penetrating;
      // FCL's depth of the link it stopped at, or the samples' lower bound on it.
      EXPECT_LE(fast.max_penetration, depth[fx().hand.linkIndex(fast.deepest_link)] + 1e-9) << n;
      EXPECT_GT(fast.max_penetration, o.other_link_penetration) << n;
      EXPECT_LE(fast.max_penetration, all.max_penetration + 1e-9) << n;
      stopped_early += fast.max_penetration < all.max_penetration;
      by_bound += fast.max_penetration < depth[fx().hand.linkIndex(fast.deepest_link)];
    } else {
      ++clear;  // links whose eroded shapes clear the box count 0 (linkMayPenetrate)
      EXPECT_LE(fast.max_penetration, all.max_penetration) << n;
    }
  }
  std::printf("penetrating %d (stopped before the deepest link %d, by the samples' bound %d), clear %d\n",
              penetrating, stopped_early, by_bound, clear);
  EXPECT_GT(penetrating, 20);
  EXPECT_GT(stopped_early, 0);           // the early stop happened
  EXPECT_GT(by_bound, penetrating / 2);  // mostly without FCL's contacts
  EXPECT_GT(clear, 20);
}

// The surface samples' bound (linkSampleDepths) against FCL's penetration depth (linkPenetrations), an
// independent computation: never deeper (a sample inside a link at depth d means a translation shorter than
// d cannot separate them), and close to it for a link deep in the object. Seeded hands around a box and
// rivella (a scanned mesh), with the links' primitive shapes.
TEST(Validator, SampleDepthBoundNeverExceedsFclDepth) {
  const auto& v = fx().planner.validator();
  const std::vector<ObjectModel> objects{
      ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.06, 0.04))),
      fx().catalog.loadObject("rivella")};
  Rng rng(23);
  for (const auto& object : objects) {
    int links_inside = 0, bounded = 0, tight = 0;
    for (int n = 0; n < 300; ++n) {
      const auto [q, X_OH] = randomHand(rng, object.centerOfMass(), 0.1);
      const auto bound = v.linkSampleDepths(object, q, X_OH);
      const auto depth = v.linkPenetrations(object, q, X_OH);
      ASSERT_EQ(bound.size(), depth.size());
      for (std::size_t l = 0; l < depth.size(); ++l) {
        EXPECT_GE(bound[l], 0.0);
        EXPECT_LE(bound[l], depth[l] + 1e-9) << object.name() << " hand " << n << " link " << l;
        if (depth[l] > 0.005) {
          ++links_inside;
          bounded += bound[l] > 0.0;
          tight += bound[l] > 0.5 * depth[l];
        }
      }
    }
    std::printf("%s: links over 5 mm deep %d, with a bound > 0 %d, within half of FCL's depth %d\n",
                object.name().c_str(), links_inside, bounded, tight);
    EXPECT_GT(links_inside, 50) << object.name();
    EXPECT_GT(bounded, links_inside * 3 / 4) << object.name();
  }
  // No mesh (a cloud's points): the bound is the penetration validate() uses, each link's deepest point
  // inside one of its boxes; against a brute-force walk over the points (no kd-tree).
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  const auto cloud = ObjectModel::fromCloud("cloud", box.surfacePoints(), box.surfaceNormals());
  kinematics::HandData data(fx().hand);
  int inside = 0;
  for (int n = 0; n < 40; ++n) {
    const auto [q, X_OH] = randomHand(rng, cloud.centerOfMass(), 0.08);
    const auto bound = v.linkSampleDepths(cloud, q, X_OH);
    kinematics::forwardKinematics(fx().hand, q, data);
    for (std::size_t l = 0; l < fx().hand.links().size(); ++l) {
      double deepest = 0.0;
      for (const auto& shape : fx().hand.links()[l].collision) {
        if (shape.type != kinematics::CollisionShape::Type::Box) continue;
        const Pose X_SO = (X_OH * data.X_HL[l] * shape.X_LS).inverse();
        for (Eigen::Index i = 0; i < cloud.surfacePoints().cols(); ++i)
          deepest = std::max(
              deepest, (0.5 * shape.size - (X_SO * cloud.surfacePoints().col(i)).cwiseAbs()).minCoeff());
      }
      EXPECT_NEAR(bound[l], deepest, 1e-12) << "hand " << n << " link " << l;
      inside += deepest > 0.0;
    }
  }
  EXPECT_GT(inside, 20);
}

// The exact penetration depth of a triangle (object frame) into a box (half extents h, pose X_OS)
// (convexPenetrationIntoBox: 13 axes); 0 if they are apart.
double trianglePenetrationIntoBox(const Eigen::Vector3d& h, const Pose& X_OS, const Eigen::Vector3d& a_O,
                                  const Eigen::Vector3d& b_O, const Eigen::Vector3d& c_O) {
  const Pose X_SO = X_OS.inverse();
  const std::vector<Eigen::Vector3d> v{X_SO * a_O, X_SO * b_O, X_SO * c_O};
  return std::max(0.0, convexPenetrationIntoBox(h, v, {(v[1] - v[0]).cross(v[2] - v[0])},
                                                {v[1] - v[0], v[2] - v[1], v[0] - v[2]}));
}

// linkMayPenetrate (FCL's intersection test of the eroded shapes) against two independent depths: a link it
// clears has no surface sample deeper than the erosion inside it (linkSampleDepths, the kd-tree walk: a
// sample that deep lies inside the eroded shape, so its triangle meets it), and no triangle of the object's
// mesh deeper than its allowance in any of its boxes (the exact depth above). FCL's own contacts
// (linkPenetrations) may report more, as its depth along the centres' direction is not the shortest
// separation (counted). Seeded hands around a box and rivella (a scanned mesh), many of them touching; and
// the verdict of validate() is the one of FCL's depths of every link.
TEST(Validator, LinksWhoseErodedShapesClearTheObjectAreWithinTheirAllowance) {
  const auto& v = fx().planner.validator();
  const ValidationOptions o;
  const std::vector<ObjectModel> objects{
      ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.06, 0.04))),
      fx().catalog.loadObject("rivella")};
  Rng rng(29);
  for (const auto& object : objects) {
    int cleared_touching = 0, suspects = 0, deep = 0, fcl_over = 0, exact_positive = 0;
    for (int n = 0; n < 300; ++n) {
      const auto [q, X_OH] = randomHand(rng, object.centerOfMass(), 0.1);
      const auto may = v.linkMayPenetrate(object, q, X_OH, o);
      const auto samples = v.linkSampleDepths(object, q, X_OH);
      const auto depth = v.linkPenetrations(object, q, X_OH);
      bool over = false;
      for (std::size_t l = 0; l < depth.size(); ++l) {
        const bool tip = std::find(v.fingertipLinks().begin(), v.fingertipLinks().end(),
                                   static_cast<int>(l)) != v.fingertipLinks().end();
        const double allowance = tip ? o.fingertip_link_penetration : o.other_link_penetration;
        over = over || depth[l] > allowance;
        if (fx().hand.links()[l].collision.empty()) {
          EXPECT_FALSE(may[l]);
          continue;
        }
        if (may[l]) {
          ++suspects;
          deep += depth[l] > allowance;
          continue;
        }
        // The SDH's shapes are boxes (erosion allowance/√3) and the palm's cylinder (allowance/√2).
        EXPECT_LE(samples[l], allowance / std::sqrt(2.0) + 1e-12) << object.name() << " " << n << " " << l;
        if (depth[l] == 0.0) continue;
        ++cleared_touching;
        fcl_over += depth[l] > allowance;
        kinematics::HandData fk(fx().hand);
        kinematics::forwardKinematics(fx().hand, q, fk);
        const auto& mesh = object.mesh();
        for (const auto& shape : fx().hand.links()[l].collision) {
          if (shape.type != kinematics::CollisionShape::Type::Box) continue;
          const Pose X_OS = X_OH * fk.X_HL[l] * shape.X_LS;
          double exact = 0.0;
          for (std::size_t t = 0; t < mesh.numTriangles(); ++t) {
            const auto i = mesh.triangles.col(static_cast<Eigen::Index>(t));
            exact =
                std::max(exact, trianglePenetrationIntoBox(0.5 * shape.size, X_OS, mesh.vertices.col(i[0]),
                                                           mesh.vertices.col(i[1]), mesh.vertices.col(i[2])));
          }
          EXPECT_LE(exact, allowance + 1e-12) << object.name() << " hand " << n << " link " << l;
          exact_positive += exact > 0.0;
        }
      }
      kinematics::HandData data(fx().hand);
      std::vector<Contact> contacts;
      for (const auto& t : kinematics::fingertipContacts(fx().hand, q, data))
        contacts.push_back(Contact{X_OH * t.p, -(X_OH.linear() * t.n)});
      const auto r = v.validate(object, q, X_OH, contacts, o);
      if (r.failure != ValidationFailure::SelfCollision) {
        EXPECT_EQ(r.failure == ValidationFailure::ObjectPenetration, over) << object.name() << " " << n;
      }
    }
    std::printf(
        "%s: links cleared while touching %d (FCL's depth over the allowance %d, exact depth > 0 in %d "
        "boxes); "
        "not cleared %d, of them over the allowance %d\n",
        object.name().c_str(), cleared_touching, fcl_over, exact_positive, suspects, deep);
    EXPECT_GT(cleared_touching, 20) << object.name();
    EXPECT_GT(exact_positive, 20) << object.name();
    EXPECT_GT(deep, 50) << object.name();
  }
}

TEST(Validator, FarContactsFailOnPositionError) {
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.05, 0.05)));
  Pose far = Pose::Identity();
  far.translation() << 0.5, 0, 0;
  const std::vector<Contact> contacts = {
      {{0.025, 0, 0}, {1, 0, 0}}, {{-0.025, 0, 0}, {-1, 0, 0}}, {{0, 0.025, 0}, {0, 1, 0}}};
  const auto v =
      fx().planner.validator().validate(box, fx().hand.openConfiguration(), far, contacts, {}, nullptr, true);
  EXPECT_EQ(v.failure, ValidationFailure::PositionError);
  EXPECT_GT(v.epsilon, 0.4);
}

}  // namespace

namespace {}  // namespace

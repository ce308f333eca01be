// The validator on hands placed by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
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
// every link's depth (linkPenetrations, and validate with all_checks), and what it reports a depth of a link
// over the allowance. Seeded hands around a box, each with its own fingertips as the contacts (ε = 0, normals
// aligned), so that the penetration check decides.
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
    const auto all = v.validate(box, q, X_OH, contacts, o, true);
    const auto depth = v.linkPenetrations(box, q, X_OH);
    bool over = false;
    for (std::size_t l = 0; l < depth.size(); ++l) {
      const bool tip = std::find(v.fingertipLinks().begin(), v.fingertipLinks().end(), static_cast<int>(l)) !=
                       v.fingertipLinks().end();
      over = over || depth[l] > (tip ? o.fingertip_link_penetration : o.other_link_penetration);
    }
    EXPECT_EQ(fast.failure == ValidationFailure::ObjectPenetration, over) << n;
    EXPECT_EQ(all.failure, fast.failure) << n;
    EXPECT_EQ(all.max_penetration, *std::max_element(depth.begin(), depth.end())) << n;
    if (over) {
      ++penetrating;
      // FCL's depth of the link it stopped at, or the samples' lower bound on it.
      EXPECT_LE(fast.max_penetration, depth[fx().hand.linkIndex(fast.deepest_link)] + 1e-9) << n;
      EXPECT_GT(fast.max_penetration, o.other_link_penetration) << n;
      EXPECT_LE(fast.max_penetration, all.max_penetration + 1e-9) << n;
      stopped_early += fast.max_penetration < all.max_penetration;
      by_bound += fast.max_penetration < depth[fx().hand.linkIndex(fast.deepest_link)];
    } else {
      ++clear;
      EXPECT_EQ(fast.max_penetration, all.max_penetration) << n;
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
  // No mesh (a cloud's points): no bound.
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  const auto cloud = ObjectModel::fromCloud("cloud", box.surfacePoints(), box.surfaceNormals());
  for (const double b : v.linkSampleDepths(cloud, fx().hand.openConfiguration(), Pose::Identity()))
    EXPECT_EQ(b, 0.0);
}

TEST(Validator, FarContactsFailOnPositionError) {
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.05, 0.05)));
  Pose far = Pose::Identity();
  far.translation() << 0.5, 0, 0;
  const std::vector<Contact> contacts = {
      {{0.025, 0, 0}, {1, 0, 0}}, {{-0.025, 0, 0}, {-1, 0, 0}}, {{0, 0.025, 0}, {0, 1, 0}}};
  const auto v =
      fx().planner.validator().validate(box, fx().hand.openConfiguration(), far, contacts, {}, true);
  EXPECT_EQ(v.failure, ValidationFailure::PositionError);
  EXPECT_GT(v.epsilon, 0.4);
}

}  // namespace

namespace {}  // namespace

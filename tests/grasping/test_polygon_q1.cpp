#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/detail/polygon_q1.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"

// The exact enumeration of the facets of three friction polygons (detail::threePolygonQ1) against qhull's
// general 6-D hull of the same wrenches (computeQ1(W)), the oracle: force closure, Q1 and the nearest facet's
// normal must agree on random and on deliberately degenerate grasps (parallel and coplanar normals, aligned
// pyramids), and it must decline what is not three polygons.

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Tally {
  int cases = 0, closed = 0;
};

// Compares the two on one grasp; returns whether the enumeration applied.
void expectAgreesWithQhull(const std::vector<Contact>& cs, const Eigen::Vector3d& centre,
                           const GraspQualityOptions& o, Tally& tally, const std::string& what) {
  const auto W = contactWrenches(cs, centre, o);
  const auto fast = detail::threePolygonQ1(W, o.cone_edges);
  ASSERT_TRUE(fast.has_value()) << what << ": three contacts with friction should take the enumeration";
  const auto hull = computeQ1(W);
  ++tally.cases;
  const double tol = 1e-9 * std::max(1.0, hull.q1);
  if (hull.force_closure && hull.q1 > 1e-9) {
    ++tally.closed;
    ASSERT_TRUE(fast->force_closure) << what << ": qhull Q1 " << hull.q1;
    EXPECT_NEAR(fast->q1, hull.q1, tol) << what;
    ASSERT_FALSE(fast->weakest_directions.empty());
    // Every reported normal is a supporting direction at or beyond Q1, the first exactly at Q1.
    for (const auto& n : fast->weakest_directions) {
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      EXPECT_GE((n.transpose() * W).maxCoeff(), fast->q1 - tol) << what;
    }
    EXPECT_NEAR((fast->weakest_directions[0].transpose() * W).maxCoeff(), fast->q1, tol) << what;
    // The nearest facet's normal when qhull's nearest is clearly nearer than its next.
    if (hull.weakest_directions.size() > 1) {
      const double next = (hull.weakest_directions[1].transpose() * W).maxCoeff();
      if (next > hull.q1 * (1 + 1e-6)) {
        EXPECT_GT(fast->weakest_directions[0].dot(hull.weakest_directions[0]), 1 - 1e-8) << what;
      }
    }
  } else if (!hull.force_closure) {
    EXPECT_FALSE(fast->force_closure) << what << ": enumeration Q1 " << fast->q1;
    EXPECT_EQ(fast->q1, 0.0) << what;
  }
}

Eigen::Vector3d randomUnit(Rng& rng) {
  return tipgrasp::normalVector3(rng).normalized();
}

TEST(PolygonQ1, AgreesWithQhullOnRandomThreeContactGrasps) {
  Rng rng(11);
  Tally tally;
  for (int trial = 0; trial < 1500; ++trial) {
    GraspQualityOptions o;
    o.friction_coefficient = std::vector<double>{0.2, 0.5, 1.0, 2.0}[trial % 4];
    o.cone_edges = std::vector<int>{3, 4, 5, 8, 12}[trial % 5];
    o.torque_scale = trial % 3 == 0 ? 1.0 : 20.0;
    o.normalize_edges = trial % 7 == 0;
    // Contacts on a sphere of radius 5 cm, normals radial or tilted up to ~30°, a centre off the middle.
    std::vector<Contact> cs;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = randomUnit(rng);
      const double tilt = 0.5 * rng.uniform01();
      cs.push_back({0.05 * d, (d + tilt * randomUnit(rng)).normalized()});
    }
    const Eigen::Vector3d centre = tipgrasp::uniformVector3(rng, -0.01, 0.01);
    expectAgreesWithQhull(cs, centre, o, tally, "trial " + std::to_string(trial));
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(tally.cases, 1500);
  EXPECT_GT(tally.closed, 300) << "too few force-closure grasps to compare Q1 on";
  EXPECT_LT(tally.closed, 1400) << "too few grasps that are not force closure";
}

TEST(PolygonQ1, AgreesWithQhullOnDegenerateGrasps) {
  // Axis-aligned normals give identical or mirrored tangent bases: pyramids whose edges are parallel across
  // contacts, so many facets hold more than six wrenches (the hull's degenerate cases).
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  std::vector<std::pair<std::string, std::vector<Contact>>> grasps = {
      // A box pinched across x, the third finger on +y: two parallel normals.
      {"box pinch", {{{0.03, 0, 0}, X}, {{-0.03, 0, 0}, -X}, {{0, 0.02, 0}, Y}}},
      {"box pinch offset", {{{0.03, 0.01, 0.005}, X}, {{-0.03, -0.01, 0}, -X}, {{0.004, 0.02, -0.01}, Y}}},
      // Three normals in one plane through the centre (the equator of a sphere).
      {"equator",
       {{{0.05, 0, 0}, X},
        {{-0.025, 0.0433, 0}, Eigen::Vector3d(-0.5, 0.866, 0)},
        {{-0.025, -0.0433, 0}, Eigen::Vector3d(-0.5, -0.866, 0)}}},
      // A pen: contacts on a thin cylinder about z, normals perpendicular to its axis.
      {"pen", {{{0.005, 0, 0.02}, X}, {{-0.005, 0, 0.0}, -X}, {{0, 0.005, -0.02}, Y}}},
      // Two fingers on the same face of a box, the thumb opposite.
      {"same face", {{{0.01, 0.03, 0}, Y}, {{-0.01, 0.03, 0}, Y}, {{0, -0.03, 0.001}, -Y}}},
      // A top grasp: normals ±z and x.
      {"top", {{{0, 0, 0.04}, Z}, {{0.001, 0, -0.04}, -Z}, {{0.02, 0, 0}, X}}},
  };
  Tally tally;
  for (const auto& [name, cs] : grasps)
    for (double mu : {0.3, 1.0, 2.0})
      for (int k : {4, 8})
        for (double lambda : {1.0, 25.0}) {
          const GraspQualityOptions o{mu, k, lambda};
          expectAgreesWithQhull(cs, Eigen::Vector3d(0.001, -0.002, 0.0005), o, tally,
                                name + " mu " + std::to_string(mu) + " k " + std::to_string(k));
          if (HasFatalFailure()) return;
        }
  EXPECT_GT(tally.closed, 20);
}

TEST(PolygonQ1, AgreesWithQhullOnThreeContactsAnywhereInSpace) {
  // The same grasps moved far from the origin with the centre: Q1 depends only on p − c, both methods must
  // still agree (conditioning of the range conditions).
  Rng rng(12);
  Tally tally;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d offset = 10.0 * randomUnit(rng);
    std::vector<Contact> cs;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = randomUnit(rng);
      cs.push_back({offset + 0.04 * d, d});
    }
    expectAgreesWithQhull(cs, offset, GraspQualityOptions{1.0, 8, 25.0}, tally,
                          "trial " + std::to_string(trial));
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(tally.closed, 40);
}

TEST(PolygonQ1, AgreesWithQhullOnSurfaceTriplesOfThePaperObjects) {
  // Random triples of surface samples (with their normals) of the six scanned meshes, with the search's and
  // the validation's friction: flat faces (box, key) give many triples with one normal, or on one line.
  const auto catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
  for (const char* name : {"rivella", "box", "pen", "jug", "ball", "key"}) {
    const auto object = catalog.loadObject(name);
    Rng rng(5);
    Tally tally;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<Contact> cs;
      for (int k = 0; k < 3; ++k) {
        const auto j = static_cast<Eigen::Index>(rng.uniformIndex(object.surfacePoints().cols()));
        cs.push_back({object.surfacePoints().col(j), object.surfaceNormals().col(j)});
      }
      for (const auto& o : {GraspQualityOptions{1.0, 4, 1.0 / object.maxRadius()},
                            GraspQualityOptions{2.0, 8, 1.0 / object.maxRadius()}}) {
        expectAgreesWithQhull(cs, object.centerOfMass(), o, tally,
                              std::string(name) + " trial " + std::to_string(trial));
        if (HasFatalFailure()) return;
      }
    }
    EXPECT_GT(tally.closed, 20) << name;
  }
}

TEST(PolygonQ1, DecidesFlatWrenchSetsAndDeclinesWhatIsNotThreePolygons) {
  const std::vector<Contact> cs = {{{0.03, 0, 0}, Eigen::Vector3d::UnitX()},
                                   {{-0.03, 0, 0}, -Eigen::Vector3d::UnitX()},
                                   {{0, 0.02, 0}, Eigen::Vector3d::UnitY()}};
  const Eigen::Vector3d c = Eigen::Vector3d::Zero();
  // Without friction every force of a contact is one vector: no polygon.
  const auto W0 = contactWrenches(cs, c, GraspQualityOptions{0.0, 8, 1.0});
  EXPECT_FALSE(detail::threePolygonQ1(W0, 8).has_value());
  EXPECT_FALSE(computeQ1(W0, 8).force_closure);
  // Wrenches in one hyperplane are decided without qhull, as not force closure, as qhull decides them.
  // Collinear contacts: no torque about their line, the wrenches span five dimensions. Three contacts with
  // one normal (one face of a box): every wrench has unit normal force, u·w = 1 with u = −n.
  const Eigen::Vector3d Z = Eigen::Vector3d::UnitZ();
  const std::vector<std::vector<Contact>> flat = {
      {{{0.03, 0, 0}, Eigen::Vector3d::UnitX()},
       {{-0.03, 0, 0}, -Eigen::Vector3d::UnitX()},
       {{0.01, 0, 0}, Eigen::Vector3d::UnitY()}},
      {{{0.01, 0.02, 0.03}, Z}, {{-0.02, 0.01, 0.03}, Z}, {{0.0, -0.02, 0.03}, Z}}};
  for (const auto& f : flat)
    for (const auto& o : {GraspQualityOptions{1.0, 8, 1.0}, GraspQualityOptions{2.0, 4, 20.0, true}}) {
      const auto Wf = contactWrenches(f, c, o);
      const auto q = detail::threePolygonQ1(Wf, o.cone_edges);
      ASSERT_TRUE(q.has_value());
      EXPECT_FALSE(q->force_closure);
      EXPECT_EQ(q->q1, 0.0);
      EXPECT_FALSE(computeQ1(Wf).force_closure);  // qhull agrees
    }
  // Edges out of order around the pyramid (not a convex polygon in order).
  auto W = contactWrenches(cs, c, GraspQualityOptions{1.0, 8, 1.0});
  const auto good = computeQ1(W);
  ASSERT_TRUE(good.force_closure);
  W.col(1).swap(W.col(4));
  EXPECT_FALSE(detail::threePolygonQ1(W, 8).has_value());
  EXPECT_NEAR(computeQ1(W, 8).q1, good.q1, 1e-12);  // the same point set: qhull gives the same Q1
  // A layout other than three contacts of k edges.
  const std::vector<Contact> four = {cs[0], cs[1], cs[2], {{0, -0.02, 0}, -Eigen::Vector3d::UnitY()}};
  const auto W4 = contactWrenches(four, c, GraspQualityOptions{1.0, 8, 1.0});
  EXPECT_FALSE(detail::threePolygonQ1(W4, 8).has_value());
  EXPECT_NEAR(computeQ1(W4, 8).q1, computeQ1(W4).q1, 0.0);
  EXPECT_FALSE(detail::threePolygonQ1(W, 6).has_value());
}

}  // namespace

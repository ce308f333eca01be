// Objects given as point clouds with normals (a depth camera's view): loading, bad input, collision,
// planning.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

ObjectModel ballCloud(int n = 3000) {
  ObjectModelOptions o;
  o.num_surface_samples = static_cast<std::size_t>(n);
  const auto mesh = ObjectModel::fromMesh("ball", makeSphere(0.0335), o);
  return ObjectModel::fromCloud("ball_cloud", mesh.surfacePoints(), mesh.surfaceNormals());
}

TEST(ObjectCloud, SamplesAreThePointsAndComIsTheirCentroid) {
  const auto c = ballCloud();
  EXPECT_FALSE(c.hasMesh());
  EXPECT_EQ(c.surfacePoints().cols(), 3000);
  EXPECT_LT((c.centerOfMass() - c.surfacePoints().rowwise().mean()).norm(), 1e-15);
  EXPECT_NEAR(c.size().maxCoeff(), 0.067, 0.002);
}

// A cloud's collision margin is twice its points' RMS distance to their local planes: a mesh has none, the
// exact samples of a box next to none (only points near its edges are off their neighbours' plane), and the
// same samples with seeded Gaussian noise of σ = 2 mm along the normals between 1.1σ and 2σ (a point's
// residual against the plane fitted to it and its nine nearest neighbours is below σ: the fit follows the
// noise).
TEST(ObjectCloud, TheCollisionMarginMeasuresTheCloudsNoise) {
  ObjectModelOptions o;
  o.num_surface_samples = 4000;
  const auto mesh = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.12, 0.08, 0.06)), o);
  EXPECT_EQ(mesh.collisionMargin(), 0.0);
  const auto exact = ObjectModel::fromCloud("exact", mesh.surfacePoints(), mesh.surfaceNormals());
  EXPECT_LT(exact.collisionMargin(), 0.001);
  Rng rng(3);
  Eigen::Matrix3Xd noisy = mesh.surfacePoints();
  for (Eigen::Index i = 0; i < noisy.cols(); ++i)
    noisy.col(i) += 0.002 * rng.normal() * mesh.surfaceNormals().col(i);
  const auto sensed = ObjectModel::fromCloud("noisy", noisy, mesh.surfaceNormals());
  EXPECT_GT(sensed.collisionMargin(), 1.1 * 0.002);
  EXPECT_LT(sensed.collisionMargin(), 2.0 * 0.002);
  EXPECT_GT(sensed.collisionMargin() - exact.collisionMargin(), 0.75 * 0.002);
}

TEST(ObjectCloud, NanPointsAreDroppedAndCountedNanNormalsRefused) {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 100) * 0.05, n = Eigen::Matrix3Xd::Random(3, 100);
  p(0, 3) = std::numeric_limits<double>::quiet_NaN();  // no return, as a Kinect writes it
  p(2, 50) = std::numeric_limits<double>::quiet_NaN();
  const auto c = ObjectModel::fromCloud("c", p, n);
  EXPECT_EQ(c.repairReport().invalid_points_removed, 2u);
  EXPECT_EQ(c.surfacePoints().cols(), 98);
  n(1, 7) = std::numeric_limits<double>::quiet_NaN();
  try {
    ObjectModel::fromCloud("c", p, n);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("point 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ObjectModel::fromCloud("c", Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0)), ModelError);
  EXPECT_THROW(ObjectModel::fromCloud("c", p, Eigen::Matrix3Xd::Ones(3, 5)), InvalidArgument);
  Eigen::Matrix3Xd all_nan = Eigen::Matrix3Xd::Constant(3, 10, std::numeric_limits<double>::quiet_NaN());
  EXPECT_THROW(ObjectModel::fromCloud("c", all_nan, Eigen::Matrix3Xd::Ones(3, 10)), ModelError);
  ObjectModelOptions mm;
  mm.unit_scale = 1.0;
  // A cloud in millimetres read as metres is implausibly large.
  EXPECT_THROW(ObjectModel::fromCloud("c", p * 1000, Eigen::Matrix3Xd::Ones(3, 100), mm), ModelError);
}

TEST(ObjectCloud, PlyPointCloudFileLoadsWithNormalsAndWithoutIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() / ("tipgrasp_cloud_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto c = ballCloud(500);
  auto write = [&](const std::filesystem::path& f, bool normals) {
    std::ofstream out(f);
    out << "ply\nformat ascii 1.0\nelement vertex " << c.surfacePoints().cols()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
    out << "end_header\n";
    for (Eigen::Index i = 0; i < c.surfacePoints().cols(); ++i) {
      out << c.surfacePoints().col(i).transpose();
      if (normals) out << ' ' << c.surfaceNormals().col(i).transpose();
      out << '\n';
    }
  };
  write(dir / "with.ply", true);
  write(dir / "without.ply", false);
  const auto loaded = ObjectModel::fromFile("with", dir / "with.ply");
  EXPECT_FALSE(loaded.hasMesh());
  EXPECT_EQ(loaded.surfacePoints().cols(), 500);
  EXPECT_LT((loaded.surfaceNormals().colwise().norm().array() - 1).abs().maxCoeff(), 1e-6);
  EXPECT_THROW(ObjectModel::fromFile("without", dir / "without.ply"), FileError);
  std::filesystem::remove_all(dir);
}

TEST(ObjectCloud, PlannerFindsValidatedGraspsOnACloud) {
  const auto& hand = test::fx().hand;  // the SDH and the planner of the shared fixture (planner_fixture.hpp)
  const GraspPlanner& planner = test::fx().planner;
  const auto cloud = ballCloud();
  PlannerOptions o;
  o.termination.time_limit = 30;
  o.termination.max_restarts = 200;
  Rng rng(4);
  const auto r = planner.plan(cloud, Hfts::build(cloud), o, rng);
  ASSERT_TRUE(r.found());
  EXPECT_LE(r.epsilon, o.validation.max_position_error);
  // The OctoMap stands in for the surface: the open hand with its palm in the ball's centre collides.
  const auto depth = planner.validator().linkPenetrations(
      cloud, hand.openConfiguration(),
      Pose(Eigen::Translation3d(cloud.centerOfMass() - Eigen::Vector3d(0, 0, 0.09))));
  double deepest = 0;
  for (double d : depth) deepest = std::max(deepest, d);
  EXPECT_GT(deepest, 0.0);
}

// A box cloud whose +x half is flagged as inferred (as shape completion marks the unseen back): the flags
// follow the samples through the subsampling and a list of the wrong length is refused; with no penalty the
// flags change no plan (the same contacts, seed by seed); with one, the planner puts more of its contacts on
// seen points (over twelve seeded plans), every grasp still validated.
TEST(ObjectCloud, ThePlannerPrefersContactsOnObservedPoints) {
  ObjectModelOptions mo;
  mo.num_surface_samples = 6000;
  const auto mesh = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.08, 0.06, 0.1)), mo);
  const Eigen::Matrix3Xd& P = mesh.surfacePoints();
  ObjectModelOptions flagged;
  flagged.num_surface_samples = 4000;  // a seeded subset of the 6 000 points
  for (Eigen::Index i = 0; i < P.cols(); ++i) flagged.observed.push_back(P(0, i) <= 0.0);
  const auto cloud = ObjectModel::fromCloud("half_seen", P, mesh.surfaceNormals(), flagged);
  ObjectModelOptions unflagged_options;
  unflagged_options.num_surface_samples = 4000;
  const auto unflagged = ObjectModel::fromCloud("half_seen", P, mesh.surfaceNormals(), unflagged_options);
  Eigen::Index inferred = 0;
  for (Eigen::Index i = 0; i < cloud.surfacePoints().cols(); ++i) {
    EXPECT_EQ(cloud.surfaceSampleObserved(i), cloud.surfacePoints()(0, i) <= 0.0);
    inferred += !cloud.surfaceSampleObserved(i);
  }
  EXPECT_EQ(cloud.numInferredSamples(), inferred);
  EXPECT_GT(inferred, 1000);
  EXPECT_EQ(unflagged.numInferredSamples(), 0);
  ObjectModelOptions short_list = flagged;
  short_list.observed.pop_back();
  EXPECT_THROW(ObjectModel::fromCloud("short", P, mesh.surfaceNormals(), short_list), InvalidArgument);

  const GraspPlanner& planner = test::fx().planner;  // the shared fixture (planner_fixture.hpp)
  const auto hfts = Hfts::build(cloud);
  auto observedContacts = [&](const PlanResult& r) {
    int seen = 0;
    for (const auto& c : r.contacts) seen += cloud.surfaceSampleObserved(cloud.nearestSurfaceSample(c.p));
    return seen;
  };
  PlannerOptions o;
  o.termination.time_limit = 30;
  o.termination.max_restarts = 200;
  int seen_without = 0, seen_with = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    o.search.inferred_contact_penalty = 0.0;
    Rng a(seed), b(seed);
    const auto without = planner.plan(cloud, hfts, o, a);
    const auto same = planner.plan(unflagged, Hfts::build(unflagged), o, b);
    ASSERT_TRUE(without.found()) << seed;
    ASSERT_EQ(without.contacts.size(), same.contacts.size()) << seed;
    for (std::size_t i = 0; i < without.contacts.size(); ++i)
      EXPECT_EQ(without.contacts[i].p, same.contacts[i].p) << seed;
    seen_without += observedContacts(without);
    o.search.inferred_contact_penalty = 0.3;
    Rng c(seed);
    const auto with = planner.plan(cloud, hfts, o, c);
    ASSERT_TRUE(with.found()) << seed;
    EXPECT_LE(with.epsilon, o.validation.max_position_error);
    seen_with += observedContacts(with);
  }
  std::printf("observed contacts of 36: without the penalty %d, with it %d\n", seen_without, seen_with);
  EXPECT_GE(seen_with, seen_without + 6);
}

}  // namespace

// Shape completion by mirroring on simulated single-view frames, scored against the simulator's true
// surfaces: the inferred points lie near the true surface, the completed cloud covers much more of it than
// the observed one, the plane stands on the table, a mirror image of an observed cloud is its reflection (an
// invariant), the sensor's free space is respected, and bad input is refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/perception/segmentation.hpp"
#include "tipgrasp/perception/shape_completion.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

struct Scored {
  double inferred_error = 0.0;  // mean distance of the inferred points to the true surface, m
  double observed_coverage =
      0.0;  // share of the true surface (above 1.5 cm) within 1 cm of an observed point
  double completed_coverage = 0.0;  // ... of a completed point
};

// The completion of the one object of a rendered scene against its true surface (5 000 samples of its mesh).
Scored score(const test::RenderedScene& s, const CompletedShape& c) {
  const auto& so = s.scene.objects.at(0);
  grasping::ObjectModelOptions mo;
  mo.num_surface_samples = 5000;
  const auto truth = grasping::ObjectModel::fromMesh("truth", *so.mesh, mo);
  const Pose X_OC = so.X_WO.inverse() * s.X_WC;
  Scored r;
  for (Eigen::Index i = c.num_observed; i < c.points_C.cols(); ++i) {
    const Eigen::Vector3d p_O = X_OC * c.points_C.col(i);
    r.inferred_error += (truth.surfacePoints().col(truth.nearestSurfaceSample(p_O)) - p_O).norm();
  }
  r.inferred_error /= static_cast<double>(std::max<Eigen::Index>(1, c.numInferred()));
  const Eigen::Matrix3Xd completed_O = X_OC * c.points_C;
  int counted = 0, near_observed = 0, near_completed = 0;
  for (Eigen::Index j = 0; j < truth.surfacePoints().cols(); ++j) {
    const Eigen::Vector3d t = truth.surfacePoints().col(j);
    if ((so.X_WO * t).z() < 0.015) continue;  // the bottom, on the table, is never seen
    ++counted;
    double d_obs = 1e9, d_all = 1e9;
    for (Eigen::Index i = 0; i < completed_O.cols(); ++i) {
      const double d = (completed_O.col(i) - t).squaredNorm();
      d_all = std::min(d_all, d);
      if (i < c.num_observed) d_obs = std::min(d_obs, d);
    }
    near_observed += d_obs < 1e-4;
    near_completed += d_all < 1e-4;
  }
  r.observed_coverage = static_cast<double>(near_observed) / counted;
  r.completed_coverage = static_cast<double>(near_completed) / counted;
  return r;
}

const Cluster& largest(const SegmentationResult& r) {
  return *std::max_element(r.clusters.begin(), r.clusters.end(), [](const Cluster& a, const Cluster& b) {
    return a.points_C.cols() < b.points_C.cols();
  });
}

// Fifteen seeded single-object scenes (the catalog's objects standing, three camera azimuths): scene i shows
// kSingleObjectScenes[i], seed 300 + i, azimuth −1.57 + 0.5 (i mod 3 − 1).
const std::vector<std::string> kSingleObjectScenes = {"box",  "cheezit", "crayola",   "rivella", "jug",
                                                      "glue", "box",     "cheezit",   "crayola", "rivella",
                                                      "jug",  "glue",    "toblerone", "pen",     "ball"};

TEST(ShapeCompletion, MirroredShapesLieOnTheTrueSurfaceAndCoverItsUnseenSide) {
  int i = 0;
  double coverage_sum = 0.0;
  for (const std::string& name : kSingleObjectScenes) {
    const auto s = test::renderScene({name}, 300 + i, -1.57 + 0.5 * (i % 3 - 1));
    ++i;
    const auto seg = segmentTabletop(s.frame);
    ASSERT_EQ(seg.status, SegmentationStatus::Ok) << name << ": " << seg.reason;
    ASSERT_FALSE(seg.clusters.empty()) << name;
    ShapeCompletionOptions mirror_only;
    mirror_only.revolution_rms = 0.0;
    mirror_only.box_rms = 0.0;
    const auto c = completeByMirroring(largest(seg), *seg.table, s.frame, mirror_only);
    ASSERT_EQ(c.method, CompletionMethod::Mirrored) << name;
    EXPECT_EQ(c.numInferred(), c.num_observed) << name;
    // The plane stands on the table (its normal in the table's plane) and passes near the object's axis.
    EXPECT_NEAR(c.plane_normal_C.dot(seg.table->normal), 0.0, 1e-9) << name;
    const auto& so = s.scene.objects[0];
    const Eigen::Vector3d centre_C =
        s.X_WC.inverse() * so.X_WO *
        (0.5 * (so.mesh->vertices.rowwise().minCoeff() + so.mesh->vertices.rowwise().maxCoeff()));
    EXPECT_LT(std::abs(c.plane_normal_C.dot(centre_C) + c.plane_d), 0.01) << name;
    const Scored r = score(s, c);
    EXPECT_LT(r.inferred_error, 0.01) << name;
    if (r.observed_coverage < 0.9) {
      EXPECT_GT(r.completed_coverage, r.observed_coverage + 0.1) << name;
    }
    coverage_sum += r.completed_coverage;
  }
  EXPECT_GT(coverage_sum / i, 0.8);
}

// The same fifteen scenes with the primitive alternatives: the round objects (bottle, jug, ball) are bodies
// of revolution about an axis through their true centre, the boxes are boxes (the cereal box may be
// mirrored), the prism is mirrored; either way the inferred points lie on the true surface. A revolved point
// is an observed one turned about the axis: its height and its distance to the axis are the observed
// point's.
TEST(ShapeCompletion, RoundObjectsAreRevolvedBoxesFittedAndThePrismMirrored) {
  int i = 0;
  for (const std::string& name : kSingleObjectScenes) {
    const auto s = test::renderScene({name}, 300 + i, -1.57 + 0.5 * (i % 3 - 1));
    ++i;
    const auto seg = segmentTabletop(s.frame);
    ASSERT_EQ(seg.status, SegmentationStatus::Ok) << name;
    const auto& cluster = largest(seg);
    const auto c = completeByMirroring(cluster, *seg.table, s.frame);
    const bool round = name == "rivella" || name == "jug" || name == "ball";
    const bool flat_sided = name == "box" || name == "cheezit" || name == "crayola" || name == "toblerone";
    if (round) {
      ASSERT_EQ(c.method, CompletionMethod::Revolved) << name << " rms " << c.radial_rms << " arc " << c.arc;
    }
    if (name == "box" || name == "crayola") {
      EXPECT_EQ(c.method, CompletionMethod::Box)
          << name << " rms " << c.box.rms << " top " << c.box.top_coverage;
    }
    if (name == "toblerone") {
      EXPECT_EQ(c.method, CompletionMethod::Mirrored) << name;  // a prism is no box
    }
    if (flat_sided) {
      EXPECT_NE(c.method, CompletionMethod::Revolved) << name << " rms " << c.radial_rms;
    }
    EXPECT_LT(score(s, c).inferred_error, 0.01) << name;
    if (c.method != CompletionMethod::Revolved) continue;
    EXPECT_EQ(c.numInferred(), 2 * c.num_observed) << name;
    const Eigen::Vector3d u = c.axis_direction_C;
    EXPECT_NEAR(u.dot(seg.table->normal.normalized()), 1.0, 1e-9);
    const auto& so = s.scene.objects[0];
    const Eigen::Vector3d centre_C =
        s.X_WC.inverse() * so.X_WO *
        (0.5 * (so.mesh->vertices.rowwise().minCoeff() + so.mesh->vertices.rowwise().maxCoeff()));
    const Eigen::Vector3d off = (centre_C - c.axis_point_C) - (centre_C - c.axis_point_C).dot(u) * u;
    EXPECT_LT(off.norm(), 0.005) << name;
    auto radial = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d d = p - c.axis_point_C;
      return (d - d.dot(u) * u).norm();
    };
    for (Eigen::Index k = 0; k < c.num_observed; k += 7)
      for (int turn = 1; turn <= 2; ++turn) {
        const Eigen::Vector3d p = c.points_C.col(k), q = c.points_C.col(turn * c.num_observed + k);
        EXPECT_NEAR(u.dot(q - p), 0.0, 1e-9);
        EXPECT_NEAR(radial(q), radial(p), 1e-9);
        EXPECT_NEAR(c.normals_C.col(turn * c.num_observed + k).norm(), 1.0, 1e-9);
      }
  }
}

// A box completion against the simulator's truth: the fitted box's edge lengths are the true object's
// extents along the fitted axes (within 1.5 cm: the scanned cereal box bulges, 7.2 cm deep at its widest and
// 6.6 cm at its top, and a face is placed at its points' median), its bottom
// on the table; every inferred point lies on the box's surface with its face's outward normal, and farther
// than the clearance from every observed point (the box fills only what the sensor did not show).
TEST(ShapeCompletion, ABoxCompletionHasTheTrueExtentsAndFillsOnlyTheUnseenFaces) {
  int boxes = 0;
  for (int i = 0; i < static_cast<int>(kSingleObjectScenes.size()); ++i) {
    const std::string& name = kSingleObjectScenes[static_cast<std::size_t>(i)];
    if (name != "box" && name != "crayola" && name != "cheezit") continue;
    const auto s = test::renderScene({name}, 300 + i, -1.57 + 0.5 * (i % 3 - 1));
    const auto seg = segmentTabletop(s.frame);
    ASSERT_EQ(seg.status, SegmentationStatus::Ok) << name;
    const auto& cluster = largest(seg);
    const ShapeCompletionOptions o;
    const auto c = completeByMirroring(cluster, *seg.table, s.frame, o);
    if (c.method != CompletionMethod::Box) continue;
    ++boxes;
    const auto& box = c.box;
    EXPECT_NEAR(seg.table->distance(box.bottom_center_C), 0.0, 1e-9) << name;
    EXPECT_NEAR(box.axes_C.col(2).dot(seg.table->normal.normalized()), 1.0, 1e-9) << name;
    EXPECT_LT((box.axes_C.transpose() * box.axes_C - Eigen::Matrix3d::Identity()).norm(), 1e-9) << name;
    // The true mesh's extent along each fitted axis (camera frame).
    const auto& so = s.scene.objects[0];
    const Eigen::Matrix3Xd true_C = (s.X_WC.inverse() * so.X_WO) * so.mesh->vertices;
    const Eigen::Matrix3Xd along = box.axes_C.transpose() * true_C;
    const Eigen::Vector3d extent = along.rowwise().maxCoeff() - along.rowwise().minCoeff();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(box.size(k), extent(k), 0.015) << name << " axis " << k;
    const Eigen::Vector3d half = 0.5 * box.size;
    for (Eigen::Index j = c.num_observed; j < c.points_C.cols(); ++j) {
      const Eigen::Vector3d p_B = box.axes_C.transpose() * (c.points_C.col(j) - box.bottom_center_C) -
                                  Eigen::Vector3d(0, 0, half.z());
      const Eigen::Vector3d n_B = box.axes_C.transpose() * c.normals_C.col(j);
      int k = 0;
      n_B.cwiseAbs().maxCoeff(&k);
      ASSERT_NEAR(std::abs(n_B(k)), 1.0, 1e-9) << name;             // a face's normal
      ASSERT_NEAR(p_B(k) * n_B(k), half(k), 1e-9) << name;          // on that face
      ASSERT_LE((p_B.cwiseAbs() - half).maxCoeff(), 1e-9) << name;  // within its edges
      ASSERT_GT(n_B(2), -0.5) << name;                              // never the bottom
      ASSERT_GE((cluster.points_C.colwise() - c.points_C.col(j)).colwise().norm().minCoeff(), o.box_clearance)
          << name;
    }
    EXPECT_LT(score(s, c).inferred_error, 0.005) << name;
  }
  EXPECT_GE(boxes, 5);  // of the six box scenes
}

// Mirroring is a reflection: every inferred point is its observed point reflected about the plane, its
// normal reflected with it (unit, still outward: the two sides' normals meet at the plane), and the observed
// points are kept as they were.
TEST(ShapeCompletion, TheInferredSideIsTheObservedOneReflected) {
  const auto s = test::renderScene({"box"}, 7, -1.2);
  const auto seg = segmentTabletop(s.frame);
  ASSERT_EQ(seg.status, SegmentationStatus::Ok);
  const auto& cluster = largest(seg);
  ShapeCompletionOptions mirror_only;
  mirror_only.box_rms = 0.0;
  const auto c = completeByMirroring(cluster, *seg.table, s.frame, mirror_only);
  ASSERT_EQ(c.method, CompletionMethod::Mirrored);
  ASSERT_EQ(c.num_observed, cluster.points_C.cols());
  EXPECT_EQ(c.points_C.leftCols(c.num_observed), cluster.points_C);
  const Eigen::Vector3d n = c.plane_normal_C;
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  for (Eigen::Index i = 0; i < c.num_observed; ++i) {
    const Eigen::Vector3d p = cluster.points_C.col(i), q = c.points_C.col(c.num_observed + i);
    EXPECT_NEAR(n.dot(p) + c.plane_d, -(n.dot(q) + c.plane_d), 1e-12);  // equal and opposite distances
    EXPECT_LT(((p - q) - (p - q).dot(n) * n).norm(), 1e-12);            // moved along n only
    const Eigen::Vector3d m = c.normals_C.col(c.num_observed + i);
    EXPECT_NEAR(m.norm(), 1.0, 1e-9);
    EXPECT_NEAR(m.dot(n), -cluster.normals_C.col(i).dot(n), 1e-12);
  }
}

// Without a pixel grid (an unorganized cloud of unknown intrinsics) there is no free space to test: the
// cluster stays as observed. An empty cluster and bad options are refused, naming what was expected.
TEST(ShapeCompletion, WithoutAPixelGridTheClusterStaysAsSeenAndBadInputIsRefused) {
  const auto s = test::renderScene({"jug"}, 11);
  const auto seg = segmentTabletop(s.frame);
  ASSERT_EQ(seg.status, SegmentationStatus::Ok);
  Frame flat = s.frame;
  flat.width = static_cast<int>(flat.points_C.cols());
  flat.height = 1;
  flat.intrinsics.reset();
  const auto c = completeByMirroring(largest(seg), *seg.table, flat);
  EXPECT_EQ(c.method, CompletionMethod::Observed);
  EXPECT_EQ(c.numInferred(), 0);
  try {
    completeByMirroring(Cluster{}, *seg.table, s.frame);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("points with one normal each"), std::string::npos) << e.what();
  }
  ShapeCompletionOptions bad;
  bad.offset_step = 0.0;
  try {
    completeByMirroring(largest(seg), *seg.table, s.frame, bad);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ShapeCompletionOptions.offset_step"), std::string::npos)
        << e.what();
  }
}

}  // namespace

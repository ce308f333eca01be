// The convex hull in 3-D and the hull's fidelity to an object, against closed forms: a cube's volume and
// depths; a box (convex) whose hull is itself; an L-shaped prism whose hull adds the triangle cut off its
// inner corner (area 3.5 s² over 3 s²) and whose inner edge lies s/√2 below the hull.
#include <gtest/gtest.h>

#include <cmath>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/convex_hull.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

// An L-shaped prism: the 2s × 2s square without its [s, 2s]² corner, extruded to height h.
TriangleMesh lPrism(double s, double h) {
  const double xy[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  TriangleMesh m;
  m.vertices.resize(3, 12);
  for (int i = 0; i < 6; ++i) {
    m.vertices.col(i) << s * xy[i][0], s * xy[i][1], 0.0;
    m.vertices.col(i + 6) << s * xy[i][0], s * xy[i][1], h;
  }
  std::vector<Eigen::Vector3i> t;
  for (int i = 1; i + 1 < 6; ++i) {  // the caps, fanned from (0, 0) (the L is star-shaped from it)
    t.emplace_back(0, i + 1, i);
    t.emplace_back(6, 6 + i, 6 + i + 1);
  }
  for (int i = 0; i < 6; ++i) {  // the sides
    const int j = (i + 1) % 6;
    t.emplace_back(i, j, 6 + j);
    t.emplace_back(i, 6 + j, 6 + i);
  }
  m.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t k = 0; k < t.size(); ++k) m.triangles.col(static_cast<Eigen::Index>(k)) = t[k];
  return m;
}

TEST(ConvexHull, CubeVolumeAndDepths) {
  Eigen::Matrix3Xd p(3, 8 + 50);
  for (int i = 0; i < 8; ++i) p.col(i) << (i & 1) * 0.1, ((i >> 1) & 1) * 0.1, ((i >> 2) & 1) * 0.1;
  Rng rng(3);
  for (int i = 8; i < p.cols(); ++i)
    p.col(i) << rng.uniform(0, 0.1), rng.uniform(0, 0.1), rng.uniform(0, 0.1);
  const auto hull = convexHull(p);
  EXPECT_NEAR(hull.volume, 1e-3, 1e-12);
  EXPECT_NEAR(hull.depthInside({0.05, 0.05, 0.05}), 0.05, 1e-12);
  EXPECT_NEAR(hull.depthInside({0.05, 0.05, 0.09}), 0.01, 1e-12);
  EXPECT_NEAR(hull.depthInside({0.05, 0.05, 0.13}), -0.03, 1e-12);
  EXPECT_THROW(convexHull(Eigen::Matrix3Xd::Zero(3, 3)), InvalidArgument);
  EXPECT_THROW(convexHull(Eigen::Matrix3Xd::Zero(3, 10)), InvalidArgument);  // all one point
}

TEST(ConvexHull, AConvexObjectIsItsOwnHullAndAnLShapeIsNot) {
  const auto box = ObjectModel::fromMesh("box", makeBox({0.06, 0.04, 0.1}));
  const auto b = hullFidelity(box);
  EXPECT_NEAR(b["volume_ratio"].get<double>(), 1.0, 1e-9);
  EXPECT_LT(b["max_depth_m"].get<double>(), 1e-9);
  EXPECT_EQ(b["samples_deeper_than_1mm"], 0);

  const double s = 0.04, h = 0.1;  // h / 2 > s / √2: the inner edge is nearest the cut face
  const auto l = ObjectModel::fromMesh("l", lPrism(s, h));
  const auto f = hullFidelity(l);
  EXPECT_NEAR(f["mesh_volume_m3"].get<double>(), 3 * s * s * h, 1e-12);
  EXPECT_NEAR(f["hull_volume_m3"].get<double>(), 3.5 * s * s * h, 1e-12);
  EXPECT_NEAR(f["volume_ratio"].get<double>(), 3.5 / 3.0, 1e-9);
  // The deepest samples lie near the inner edge (s, s, z), s/√2 below the hull's cut face.
  EXPECT_LE(f["max_depth_m"].get<double>(), s / std::sqrt(2.0) + 1e-9);
  EXPECT_GT(f["max_depth_m"].get<double>(), 0.8 * s / std::sqrt(2.0));  // samples ~5 mm apart
  EXPECT_GT(f["samples_deeper_than_1mm"].get<long>(), 0);
  // Contacts: one on the inner edge, s/√2 deep; on the outer faces, 0.
  const auto hull = convexHull(l.mesh().vertices);
  EXPECT_NEAR(contactsBelowHull(hull, {{Eigen::Vector3d(s, s, h / 2), Eigen::Vector3d::UnitX()}}),
              s / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(contactsBelowHull(hull, {{Eigen::Vector3d(0, s, h / 2), -Eigen::Vector3d::UnitX()},
                                       {Eigen::Vector3d(2 * s, s / 2, h / 2), Eigen::Vector3d::UnitX()}}),
              0.0, 1e-12);
}

}  // namespace

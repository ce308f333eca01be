#pragma once
// The planner tests' shared fixture: the SDH, a small kd-tree heuristic (for test speed), its planner and
// the object catalog, built once per test executable (the kd-tree read from the content-keyed cache when it
// is there: ctest runs each test in a process of its own).
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace tipgrasp::grasping::test {

struct Fixture {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  std::shared_ptr<const learning::KdTreeHeuristic> heuristic = learning::KdTreeHeuristic::loadOrBuild(
      hand, checker, learning::KdTreeHeuristicOptions{20000, 1, 10.0}, defaultCacheDirectory());
  GraspPlanner planner{hand, checker, *heuristic};
  ObjectCatalog catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
};

inline const Fixture& fx() {
  static const Fixture f;
  return f;
}

// The exact penetration depth of a convex polytope into a box of half extents h centred at the origin of
// its frame S, both solid: the shortest separating translation, by the separating-axis theorem the least
// overlap of their projections over the candidate axes, which are the box's 3 face normals, the polytope's
// face normals and the cross products of the box's edges with the polytope's edge directions (vertices,
// normals and edges in S). ≤ 0 if some axis separates them.
inline double convexPenetrationIntoBox(const Eigen::Vector3d& h, const std::vector<Eigen::Vector3d>& vertices,
                                       const std::vector<Eigen::Vector3d>& normals,
                                       const std::vector<Eigen::Vector3d>& edges) {
  std::vector<Eigen::Vector3d> axes = normals;
  for (int k = 0; k < 3; ++k) {
    axes.push_back(Eigen::Vector3d::Unit(k));
    for (const auto& e : edges) axes.push_back(Eigen::Vector3d::Unit(k).cross(e));
  }
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& axis : axes) {
    if (axis.norm() < 1e-9) continue;
    const Eigen::Vector3d n = axis.normalized();
    const double r = h.dot(n.cwiseAbs());  // the box's projection: [-r, r]
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& v : vertices) {
      lo = std::min(lo, n.dot(v));
      hi = std::max(hi, n.dot(v));
    }
    depth = std::min(depth, std::min(r - lo, hi + r));  // push the polytope out along +n or -n
  }
  return depth;
}

// A seeded random hand: q uniform within the joint limits, X_OH a uniform rotation and a position uniform in
// the cube of half-side `half` (m) around `center` (object frame).
inline std::pair<Eigen::VectorXd, Pose> randomHand(Rng& rng, const Eigen::Vector3d& center, double half) {
  Eigen::VectorXd q(fx().hand.numActuated());
  for (Eigen::Index j = 0; j < q.size(); ++j)
    q[j] = rng.uniform(fx().hand.lowerLimits()[j], fx().hand.upperLimits()[j]);
  Pose X_OH = Pose::Identity();
  X_OH.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
  for (int k = 0; k < 3; ++k) X_OH.translation()[k] = center[k] + rng.uniform(-half, half);
  return {q, X_OH};
}

inline PlannerOptions testOptions() {
  PlannerOptions o;
  o.termination.time_limit =
      30.0;  // generous: sanitizer builds are slow; the restart limit ends hopeless searches
  o.termination.max_restarts = 200;
  return o;
}

}  // namespace tipgrasp::grasping::test

#pragma once
// The planner tests' shared fixture: the SDH, a small kd-tree heuristic (for test speed), its planner and
// the object catalog, built once per test executable.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <utility>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace tipgrasp::grasping::test {

struct Fixture {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  std::shared_ptr<const learning::KdTreeHeuristic> heuristic =
      learning::KdTreeHeuristic::build(hand, checker, learning::KdTreeHeuristicOptions{20000, 1, 10.0});
  GraspPlanner planner{hand, checker, *heuristic};
  ObjectCatalog catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
};

inline const Fixture& fx() {
  static const Fixture f;
  return f;
}

// A seeded random hand: q uniform within the joint limits, X_OH a uniform rotation and a position uniform in
// the cube of half-side `half` (m) around `center` (object frame).
inline std::pair<Eigen::VectorXd, Pose> randomHand(Rng& rng, const Eigen::Vector3d& center, double half) {
  Eigen::VectorXd q(fx().hand.numActuated());
  for (Eigen::Index j = 0; j < q.size(); ++j)
    q[j] = rng.uniform(fx().hand.lowerLimits()[j], fx().hand.upperLimits()[j]);
  Pose X_OH = Pose::Identity();
  X_OH.linear() = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal())
                      .normalized()
                      .toRotationMatrix();
  for (int k = 0; k < 3; ++k) X_OH.translation()[k] = center[k] + rng.uniform(-half, half);
  return {q, X_OH};
}

inline PlannerOptions testOptions() {
  PlannerOptions o;
  o.time_limit = 30.0;  // generous: sanitizer builds are slow; the restart limit ends hopeless searches
  o.max_restarts = 200;
  return o;
}

}  // namespace tipgrasp::grasping::test

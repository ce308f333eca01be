#pragma once
/// The planner's view of a reachability heuristic R (paper Eq. 5): grasp code -> (Θ_γ, R(γ)), and of the
/// quality-aware R* (Eq. 11), which also takes r, the distance from the object's centre of mass to the
/// contacts' centroid.
/// The planner never knows how a heuristic was built; learning/ implements it, apps/ wires it in.

#include <Eigen/Core>
#include <string>

#include "tipgrasp/core/grasp_code.hpp"

namespace tipgrasp::grasping {

struct ReachabilityEstimate {
  /// Θ_γ: a hand configuration (actuated joints, rad) whose fingertips approximately realize the code.
  Eigen::VectorXd q;
  /// R(γ): larger is more reachable. Scaled so that it adds to Q1 meaningfully with the planner's α.
  double score = 0.0;
};

class ReachabilityHeuristic {
 public:
  virtual ~ReachabilityHeuristic() = default;
  /// Thread-safe. `code` was computed with codeOptions(); `centroid_distance` is r in metres (heuristics
  /// that do not use it ignore it).
  virtual ReachabilityEstimate evaluate(const GraspCode& code, double centroid_distance = 0.0) const = 0;
  /// The grasp-code options (position weight) the heuristic was built with; the planner uses the same.
  virtual GraspCodeOptions codeOptions() const = 0;
  /// A short name for results ("kdtree", "forest", ...).
  virtual std::string name() const = 0;
};

}  // namespace tipgrasp::grasping

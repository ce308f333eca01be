#pragma once
/// `tipgrasp plan` and `tipgrasp demo` as functions: the planning session (hand, collision checker, kd-tree
/// heuristic, planner) is built once and reused for every object and grasp.

#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace tipgrasp::apps {

class PlanningSession {
 public:
  /// Loads the hand, and the kd-tree heuristic from `cache_dir` (building and caching it on first use, ~1 s).
  PlanningSession(const std::string& hand, const std::filesystem::path& cache_dir,
                  const learning::KdTreeHeuristicOptions& heuristic = {});
  PlanningSession(const PlanningSession&) = delete;
  PlanningSession& operator=(const PlanningSession&) = delete;

  const kinematics::HandModel& hand() const { return hand_; }
  const grasping::GraspPlanner& planner() const { return *planner_; }
  const learning::KdTreeHeuristic& heuristic() const { return *heuristic_; }
  const std::filesystem::path& cacheDirectory() const { return cache_dir_; }
  /// The object's HFTS, from the cache or built and cached.
  grasping::Hfts hfts(const grasping::ObjectModel& object) const;

 private:
  kinematics::HandModel hand_;
  kinematics::SelfCollisionChecker checker_;
  std::filesystem::path cache_dir_;
  std::shared_ptr<const learning::KdTreeHeuristic> heuristic_;
  std::unique_ptr<grasping::GraspPlanner> planner_;
};

/// The bundled catalog (datasets/objects/catalog.json).
std::filesystem::path catalogPath();

/// --object: a catalog name, or a mesh file read in `unit` (m if not given). A unit that contradicts the
/// catalog's is refused.
grasping::ObjectModel loadObjectArgument(const std::string& object, const std::optional<std::string>& unit);

/// The JSON of one plan (DESIGN/issue format): status, contacts, q, X_OH, fingertips_achieved, com, q1,
/// epsilon_cm, time_s, params, and statistics.
Json planReport(const PlanningSession& session, const grasping::ObjectModel& object,
                const grasping::PlanResult& r, const grasping::PlannerOptions& options, std::uint64_t seed);

struct DemoOptions {
  /// The paper's six evaluation objects.
  std::vector<std::string> objects = {"rivella", "box", "pen", "jug", "ball", "key"};
  int grasps_per_object = 10;
  std::uint64_t seed = 1;
  /// Scene files and demo.json are written here.
  std::filesystem::path out_dir = "tipgrasp-demo";
  grasping::PlannerOptions planner;
};

/// Plans the grasps, prints the paper's Fig. 9 table (Err cm, Q, Time s as mean +- std, plus success rate) to
/// `table`, writes one scene PLY per object (its first grasp) and returns the figures as JSON.
Json runDemo(const PlanningSession& session, const DemoOptions& options, std::ostream& table);

}  // namespace tipgrasp::apps

#pragma once
/// `tipgrasp plan` and `tipgrasp demo` as functions over a learning::PlanningSession (built once, reused for
/// every object and grasp).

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
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"
#include "tipgrasp/learning/many_grasps.hpp"
#include "tipgrasp/learning/memory.hpp"
#include "tipgrasp/learning/planning_session.hpp"
#include "tipgrasp/learning/rstar_planner.hpp"

namespace tipgrasp::apps {

/// The bundled catalog (datasets/objects/catalog.json).
std::filesystem::path catalogPath();

/// --object: a catalog name, or a mesh file read in `unit` (m if not given). A unit that contradicts the
/// catalog's is refused. `cache_dir`: where the mesh's collision tree is recorded and read again
/// (ObjectModelOptions::obb_tree_cache_dir); empty (default): built on every load.
grasping::ObjectModel loadObjectArgument(const std::string& object, const std::optional<std::string>& unit,
                                         const std::filesystem::path& cache_dir = {});

/// The JSON of one plan (docs/cli.md "plan"): status, contacts, q, X_OH, fingertips_achieved, com, q1,
/// epsilon_cm, time_s, params, and statistics.
Json planReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                const learning::SessionPlan& plan, const grasping::PlannerOptions& options,
                std::uint64_t seed);

/// The JSON of many grasps (docs/cli.md "plan --grasps"): status, requested, grasps (each as planReport
/// prints one, with its "seed" and "objective"), plans, not_found, duplicates, time_limit_reached, time_s,
/// threads, seed.
Json manyGraspsReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                      const learning::ManyGrasps& grasps, const learning::ManyGraspsOptions& many,
                      const grasping::PlannerOptions& options, std::uint64_t seed);

/// A found grasp as an experience of `object` (paper Sec. III-B: Θ_E the planned configuration, r the
/// distance from the centre of mass to the contacts' centroid, metres), made by `generation`'s heuristic.
/// Throws InvalidArgument for a plan that found no grasp.
learning::Experience experienceOf(const grasping::ObjectModel& object, const grasping::PlanResult& plan,
                                  int generation);

/// `tipgrasp plan --record`: stores a found grasp in the memory at `memory` (created if absent) as an
/// experience in M_E (the next `tipgrasp evolve` generation dreams on it, whatever the object) and M*_E (R*
/// learns from it when next trained); committed before returning. `outcome`: how its execution went
/// (Experience::outcome; empty when planned only). Returns its id. Throws FileError for a memory of another
/// hand or a corrupt one, InvalidArgument for a plan that found no grasp.
std::int64_t recordExperience(const std::filesystem::path& memory, const kinematics::HandModel& hand,
                              const grasping::ObjectModel& object, const grasping::PlanResult& plan,
                              const std::string& outcome = "");

/// `plan --grasps N --record` (and the service's `"record": true` with `"grasps"`): recordExperience for each
/// of `grasps` (planManyGrasps' distinct grasps), the memory opened once. Returns their ids in the grasps'
/// order, as a JSON array (empty for none). Throws as recordExperience.
Json recordGrasps(const std::filesystem::path& memory, const kinematics::HandModel& hand,
                  const grasping::ObjectModel& object, const learning::ManyGrasps& grasps);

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
Json runDemo(const learning::PlanningSession& session, const DemoOptions& options, std::ostream& table);

}  // namespace tipgrasp::apps

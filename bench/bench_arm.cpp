// The arm in the planning loop (issue 28): per object, at seeded random placements on the default cell's
// table, plans with the arm (PlannerOptions::scene.arm) and without it (the hand and the table only) on the
// same seeds; prints plan time (median, mean), the success of each, and the paper's #Trials for the
// arm-unaware planner retried as the paper did (plans until one the arm can execute, ArmGraspChecker::check;
// at most MAX_TRIALS, default 30) beside the arm-aware planner's (1 when it finds a grasp); then the
// pick-and-place motion of each arm-aware grasp (planPickAndPlace): how many were planned, the median
// planning time and the median motion duration. Run: build/release/bench/bench_arm [objects...]   (env
// PLACEMENTS, default 6; SEED, default 1)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <string>
#include <vector>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/placement.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> objects;
  for (int i = 1; i < argc; ++i) objects.emplace_back(argv[i]);
  if (objects.empty())
    objects = {"rivella", "glue", "crayola", "toblerone", "cheezit", "box", "ball", "pen", "jug"};
  const int placements = envInt("PLACEMENTS", 6);
  const int max_trials = envInt("MAX_TRIALS", 30);
  const auto cell = std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(kinematics::defaultCellPath(TIPGRASP_DATA_DIR)));
  const kinematics::HandModel hand = apps::loadHand("sdh");
  const kinematics::SelfCollisionChecker checker(hand);
  const auto kdtree = learning::KdTreeHeuristic::loadOrBuild(hand, checker, {}, defaultCacheDirectory());
  const GraspPlanner planner(hand, checker, *kdtree);
  const auto arm = std::make_shared<const ArmGraspChecker>(cell, hand, planner.validator());
  const robot_io::MujocoExecutor executor(cell, hand);
  const ObjectCatalog catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");

  std::printf("%-10s %6s %9s %9s %9s %9s %7s %7s %12s %14s %9s %9s %10s %10s %7s %9s %8s %8s\n", "object",
              "placed", "free_med", "arm_med", "free_mean", "arm_mean", "ratio", "arm_ok", "free_ok",
              "trials_free", "arm_share", "motion_ok", "motion_med", "duration", "sim_ok", "lift_slip",
              "sim_rate", "sim_wall");
  for (const auto& name : objects) {
    const ObjectModel object = catalog.loadObject(name);
    const Hfts hfts = Hfts::build(object);
    Rng place_rng(fnv1a(name, static_cast<std::uint64_t>(envInt("SEED", 1))));
    std::vector<double> t_free, t_arm, trials, arm_share, t_motion, durations, lift_slip, sim_rate, sim_wall;
    int arm_ok = 0, free_ok = 0, motion_ok = 0, sim_ok = 0;
    std::string outcomes;
    for (int p = 0; p < placements; ++p) {
      const double x = place_rng.uniform(cell->placement.x[0], cell->placement.x[1]);
      const double y = place_rng.uniform(cell->placement.y[0], cell->placement.y[1]);
      const double yaw = place_rng.uniform(cell->placement.yaw[0], cell->placement.yaw[1]);
      const Pose X_WO = restingPoseOnTable(object, x, y, yaw);
      PlannerOptions o;
      o.scene.obstacles = tableOnlyScene(X_WO);
      const std::uint64_t seed = 100 + static_cast<std::uint64_t>(p);
      // Arm-free, retried until the arm can execute the grasp (the paper's #Trials).
      Rng rng_free(seed);
      int n = 0;
      bool executable = false;
      while (n < max_trials && !executable) {
        const auto r = planner.plan(object, hfts, o, rng_free);
        if (n == 0) t_free.push_back(r.time_s);
        ++n;
        executable =
            r.found() &&
            arm->check(object, X_WO, r.q, r.X_OH, o.scene.obstacles.get(), o.validation).executable();
      }
      if (executable) {
        ++free_ok;
        trials.push_back(n);
      }
      // Arm-aware, same seed.
      PlannerOptions oa = o;
      oa.scene.arm = arm;
      oa.scene.X_WO = X_WO;
      Rng rng_arm(seed);
      const auto r = planner.plan(object, hfts, oa, rng_arm);
      t_arm.push_back(r.time_s);
      arm_share.push_back(r.time_s > 0 ? r.stats.arm_time_s / r.time_s : 0.0);
      if (r.found()) {
        ++arm_ok;
        Rng rng_motion(seed);
        const auto m = planPickAndPlace(*arm, object, X_WO, r.q, r.X_OH, r.contacts, oa.scene.obstacles.get(),
                                        oa.validation, {}, rng_motion);
        t_motion.push_back(m.time_s);
        if (m.planned()) {
          ++motion_ok;
          durations.push_back(m.duration());
          const auto e = executor.execute({{&object, X_WO}, {}, &m});
          if (e.succeeded()) ++sim_ok;
          outcomes += std::string(" ") + robot_io::toString(e.outcome);
          lift_slip.push_back(e.lift_slip);
          sim_rate.push_back(e.executed_s / e.wall_s);
          sim_wall.push_back(e.wall_s);
          if (envInt("VERBOSE", 0))
            std::printf("  %s p%d: sim %s %s (lift slip %.4f m, carry slip %.4f m)\n", name.c_str(), p,
                        robot_io::toString(e.outcome), e.reason.c_str(), e.lift_slip, e.carry_slip);
        } else if (envInt("VERBOSE", 0)) {
          std::printf("  %s p%d: motion %s: %s\n", name.c_str(), p, toString(m.status), m.reason.c_str());
        }
      }
      if (envInt("VERBOSE", 0)) {
        std::printf(
            "  %s p%d: %s %.1f ms, restarts %d, screened %ld, screen rejections %ld (arm %ld), refined %ld, "
            "arm:",
            name.c_str(), p, toString(r.status), 1e3 * r.time_s, r.stats.restarts, r.stats.screened,
            r.stats.screen_rejections, r.stats.screen_arm_rejections, r.stats.refinements);
        for (int k = 1; k < kNumArmCheckFailures; ++k)
          std::printf(" %s %d", toString(static_cast<ArmCheckFailure>(k)), r.stats.arm_failures[k]);
        std::printf(", validation:");
        for (std::size_t k = 1; k < r.stats.validation_failures.size(); ++k)
          std::printf(" %s %d", toString(static_cast<ValidationFailure>(k)), r.stats.validation_failures[k]);
        std::printf("\n");
      }
    }
    char trials_text[32];
    std::snprintf(trials_text, sizeof trials_text, "%.1f±%.1f", mean(trials), stddev(trials));
    std::printf(
        "%-10s %6d %8.1fms %8.1fms %8.1fms %8.1fms %7.2f %4d/%-2d %9d/%-2d %14s %9.3f %6d/%-2d %8.1fms "
        "%9.2fs %4d/%-2d %7.1fmm %7.1fx %7.2fs\n",
        name.c_str(), placements, 1e3 * median(t_free), 1e3 * median(t_arm), 1e3 * mean(t_free),
        1e3 * mean(t_arm), median(t_arm) / std::max(1e-9, median(t_free)), arm_ok, placements, free_ok,
        placements, trials_text, mean(arm_share), motion_ok, arm_ok, 1e3 * median(t_motion),
        median(durations), sim_ok, motion_ok, 1e3 * median(lift_slip), median(sim_rate), median(sim_wall));
    std::printf("           outcomes:%s\n", outcomes.c_str());
    std::fflush(stdout);
  }
  return 0;
}

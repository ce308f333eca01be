// The experiment of Fig. 11 (paper Sec. IV-C), in simulation: each object at seeded random placements on the
// default cell's table, picked and dropped into the bin by the KR5 and the SDH in MuJoCo. Two planners with
// the same heuristic (HEURISTIC, default rstar, from MEMORY):
// - arm-aware: tipgrasp's planner with the arm in the loop (apps::pickAndPlace, the same as `tipgrasp
//   execute`): #Trials = plans until one has a motion;
// - arm-unaware, retried as the paper did: plans without the arm until the arm can execute one
//   (ArmGraspChecker::check), then its motion and execution: #Trials = plans until that grasp.
// Writes OUT/fig11.csv (one row per placement and planner), OUT/fig11_summary.csv (per object, beside the
// paper's row), OUT/fig11_trials.png and OUT/fig11_successes.png, and prints the summary.
// Run: build/release/bench/bench_fig11 MEMORY OUT [objects...]   (default objects: the paper's Fig. 11 five;
// env PLACEMENTS, default 6; SEED, default 1; MAX_TRIALS, default 30; HEURISTIC, default rstar;
// SPEED_SCALE, MotionOptions::speed_scale, default its default; MOTION_IN_PLANNER, PickOptions::
// motion_in_planner for the arm-aware planner, default 1; TIME_LIMIT, the plan's budget, s, default 1;
// TABLE_CLEARANCE, PlannerOptions::scene.table_contact_clearance, m, default its default)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/apps/plots.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/grasping/convex_hull.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace {

using namespace tipgrasp;

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

// The paper's Fig. 11 (real KR5 + SDH, arm-unaware planner retried): mean #Trials and successes of 6.
const std::map<std::string, std::pair<double, int>> kPaper = {{"rivella", {7.3, 5}},
                                                              {"glue", {9.5, 6}},
                                                              {"crayola", {3.0, 6}},
                                                              {"toblerone", {12.2, 4}},
                                                              {"cheezit", {11.0, 6}}};

struct Row {
  std::string object, planner, status, outcome, reason;
  int placement = 0, trials = 0;
  Pose X_WO = Pose::Identity();
  double plan_s = 0, lift_slip = 0, carry_slip = 0;
  /// The deepest planned contact below the object's convex hull (MuJoCo collides the hull), m; NaN if none.
  double contact_hull_gap = std::nan("");
  bool level_carry = false;
  bool succeeded() const { return status == "succeeded"; }
};

// The arm-unaware planner retried until the arm can execute its grasp, then that grasp's motion and run.
Row armUnaware(const learning::PlanningSession& session, std::shared_ptr<const grasping::ArmGraspChecker> arm,
               const robot_io::Executor& executor, const grasping::ObjectModel& object,
               const grasping::Hfts& hfts, const grasping::ConvexHull3d& hull, const Pose& X_WO,
               const apps::PickOptions& pick, Rng& rng) {
  Row row;
  grasping::PlannerOptions o = pick.planner;
  const int max_trials = pick.max_trials;
  const auto& motion_options = pick.motion;
  const auto scene = grasping::tableOnlyScene(X_WO);
  o.scene.obstacles = scene;
  learning::SessionPlan plan;
  bool executable = false;
  while (row.trials < max_trials && !executable) {
    ++row.trials;
    plan = session.plan(object, hfts, o, rng);
    row.plan_s += plan.result.time_s;
    executable =
        plan.result.found() &&
        arm->check(object, X_WO, plan.result.q, plan.result.X_OH, scene.get(), o.validation).executable();
  }
  row.status = "no_grasp";
  if (!executable) return row;
  const auto& g = plan.result;
  const auto motion = grasping::planPickAndPlace(*arm, object, X_WO, g.q, g.X_OH, g.contacts, scene.get(),
                                                 o.validation, motion_options, rng);
  if (!motion.planned()) {
    row.status = "unreachable";
    row.reason = std::string(grasping::toString(motion.status)) + ": " + motion.reason;
    return row;
  }
  const auto e = executor.execute({{&object, X_WO}, {}, &motion});
  row.status = e.succeeded() ? "succeeded" : "failed";
  row.outcome = robot_io::toString(e.outcome);
  row.reason = e.reason;
  row.lift_slip = e.lift_slip;
  row.carry_slip = e.carry_slip;
  row.contact_hull_gap = grasping::contactsBelowHull(hull, g.contacts);
  row.level_carry = motion.level_carry;
  return row;
}

std::string csvField(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_fig11 MEMORY OUT [objects...]\n");
    return 2;
  }
  const std::filesystem::path memory = argv[1], out = argv[2];
  std::vector<std::string> objects;
  for (int i = 3; i < argc; ++i) objects.emplace_back(argv[i]);
  if (objects.empty()) objects = {"rivella", "glue", "crayola", "toblerone", "cheezit"};
  const int placements = envInt("PLACEMENTS", 6), max_trials = envInt("MAX_TRIALS", 30);
  const std::string heuristic = std::getenv("HEURISTIC") ? std::getenv("HEURISTIC") : "rstar";
  std::filesystem::create_directories(out);

  const auto cell = std::make_shared<const kinematics::Cell>(kinematics::loadCell(apps::defaultCellFile()));
  learning::HeuristicChoice choice;
  choice.kind = heuristic;
  if (heuristic != "kdtree") choice.memory = memory;
  const learning::PlanningSession session(kinematics::HandModel::fromUrdfFile(cell->hand_urdf),
                                          grasping::defaultCacheDirectory(), choice);
  const auto arm =
      std::make_shared<const grasping::ArmGraspChecker>(cell, session.hand(), session.planner().validator());
  const robot_io::MujocoExecutor executor(cell, session.hand());
  apps::PickOptions pick;
  pick.planner.search.alpha = learning::defaultAlpha(heuristic);
  pick.max_trials = max_trials;
  pick.motion_in_planner = envInt("MOTION_IN_PLANNER", 1) != 0;
  if (std::getenv("LEVEL_CARRY_ONLY")) pick.motion.level_carry_only = envInt("LEVEL_CARRY_ONLY", 0) != 0;
  if (std::getenv("TIME_LIMIT")) pick.planner.termination.time_limit = std::atof(std::getenv("TIME_LIMIT"));
  if (std::getenv("TABLE_CLEARANCE"))
    pick.planner.scene.table_contact_clearance = std::atof(std::getenv("TABLE_CLEARANCE"));
  if (std::getenv("SPEED_SCALE")) pick.motion.speed_scale = std::atof(std::getenv("SPEED_SCALE"));

  std::vector<Row> rows;
  for (const auto& name : objects) {
    const auto object = apps::loadObjectArgument(name, std::nullopt);
    const auto hfts = session.hfts(object);
    const auto hull = grasping::convexHull(object.mesh().vertices);
    std::printf("%s: convex hull fidelity %s\n", name.c_str(), grasping::hullFidelity(object).dump().c_str());
    for (int p = 0; p < placements; ++p) {
      const std::uint64_t seed = fnv1a(name, static_cast<std::uint64_t>(envInt("SEED", 1) * 1000 + p));
      const Pose X_WO = apps::seededPlacement(object, *cell, seed);
      Rng rng_aware(seed), rng_unaware(seed);
      const auto r = apps::pickAndPlace(session, arm, executor, object, hfts, X_WO,
                                        grasping::tableOnlyScene(X_WO), {}, pick, rng_aware);
      std::string reason = r.reason;
      if (r.status == apps::PickStatus::NoGrasp)
        reason += " (" + grasping::refusalCounts(r.plan.result.stats) + ")";
      for (const auto& why : r.retried)
        reason += (reason.empty() ? "retried after " : "; retried after ") + why;
      Row aware{
          name,
          "arm_aware",
          apps::toString(r.status),
          r.motion.planned() ? robot_io::toString(r.execution.outcome) : "",
          reason,
          p,
          r.trials,
          X_WO,
          r.plan_s,
          r.execution.lift_slip,
          r.execution.carry_slip,
          r.plan.result.found() ? grasping::contactsBelowHull(hull, r.plan.result.contacts) : std::nan(""),
          r.motion.level_carry};
      Row unaware = armUnaware(session, arm, executor, object, hfts, hull, X_WO, pick, rng_unaware);
      unaware.object = name;
      unaware.planner = "arm_unaware";
      unaware.placement = p;
      unaware.X_WO = X_WO;
      for (const auto& row : {aware, unaware}) {
        std::printf("  %-9s p%d %-11s trials %2d %-11s %s\n", name.c_str(), p, row.planner.c_str(),
                    row.trials, row.status.c_str(), row.reason.c_str());
        rows.push_back(row);
      }
      std::fflush(stdout);
    }
  }

  std::ofstream csv(out / "fig11.csv");
  csv << "object,placement,x_m,y_m,yaw_rad,planner,trials,status,outcome,lift_slip_m,carry_slip_m,"
         "contact_hull_gap_m,level_carry,plan_s,reason\n";
  for (const auto& r : rows) {
    const Eigen::Vector3d t = r.X_WO.translation();
    csv << r.object << ',' << r.placement << ',' << t.x() << ',' << t.y() << ','
        << std::atan2(r.X_WO.linear()(1, 0), r.X_WO.linear()(0, 0)) << ',' << r.planner << ',' << r.trials
        << ',' << r.status << ',' << r.outcome << ',' << r.lift_slip << ',' << r.carry_slip << ','
        << r.contact_hull_gap << ',' << r.level_carry << ',' << r.plan_s << ',' << csvField(r.reason) << '\n';
  }
  std::ofstream summary(out / "fig11_summary.csv");
  summary
      << "object,paper_trials,paper_successes,aware_trials,aware_successes,unaware_trials,unaware_successes,"
         "placements,aware_failures\n";
  std::printf("\n%-10s %13s %15s %13s %15s %15s %17s  %s\n", "object", "paper_trials", "paper_successes",
              "aware_trials", "aware_successes", "unaware_trials", "unaware_successes", "arm-aware failures");
  apps::PlotSeries s_paper{"paper (robot)", {}, {}}, s_aware{"arm-aware (sim)", {}, {}},
      s_unaware{"arm-unaware (sim)", {}, {}, true};
  apps::PlotSeries k_paper = s_paper, k_aware = s_aware, k_unaware = s_unaware;
  int total_aware = 0, total = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    std::vector<double> ta, tu;
    int sa = 0, su = 0;
    std::string failures;
    for (const auto& r : rows) {
      if (r.object != objects[i]) continue;
      auto& t = r.planner == "arm_aware" ? ta : tu;
      t.push_back(r.trials);
      if (r.planner == "arm_aware") {
        sa += r.succeeded();
        if (!r.succeeded())
          failures += (failures.empty() ? "" : " ") + (r.outcome.empty() ? r.status : r.outcome);
      } else {
        su += r.succeeded();
      }
    }
    total_aware += sa;
    total += static_cast<int>(ta.size());
    auto mean = [](const std::vector<double>& v) {
      return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    };
    const auto paper = kPaper.count(objects[i]) ? kPaper.at(objects[i]) : std::pair<double, int>{NAN, -1};
    summary << objects[i] << ',' << paper.first << ',' << paper.second << ',' << mean(ta) << ',' << sa << ','
            << mean(tu) << ',' << su << ',' << ta.size() << ',' << failures << '\n';
    std::printf("%-10s %13.1f %15d %13.2f %12d/%zu %15.2f %14d/%zu  %s\n", objects[i].c_str(), paper.first,
                paper.second, mean(ta), sa, ta.size(), mean(tu), su, tu.size(), failures.c_str());
    const double x = static_cast<double>(i + 1);
    if (paper.second >= 0) {
      s_paper.x.push_back(x), s_paper.y.push_back(paper.first);
      k_paper.x.push_back(x), k_paper.y.push_back(paper.second);
    }
    s_aware.x.push_back(x), s_aware.y.push_back(mean(ta));
    s_unaware.x.push_back(x), s_unaware.y.push_back(mean(tu));
    k_aware.x.push_back(x), k_aware.y.push_back(sa);
    k_unaware.x.push_back(x), k_unaware.y.push_back(su);
  }
  std::printf("arm-aware successes: %d/%d\n", total_aware, total);
  std::string order;
  for (std::size_t i = 0; i < objects.size(); ++i)
    order += (i ? ", " : "") + std::to_string(i + 1) + " " + objects[i];
  apps::writeLinePlot(out / "fig11_trials.png",
                      {"Fig. 11: #Trials per object (mean over placements)", order, "#Trials"},
                      {s_paper, s_aware, s_unaware});
  apps::writeLinePlot(
      out / "fig11_successes.png",
      {"Fig. 11: successful pick-and-place of " + std::to_string(placements), order, "successes"},
      {k_paper, k_aware, k_unaware});
  return 0;
}

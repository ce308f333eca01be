// Objects nobody modelled, picked in physics (issue 29): the scenes of bench/unknown_objects.cpp written as
// recordings and run in the bundled KR5 cell (apps::runInCell) with a recognition library that holds none of
// their objects, so each cluster is planned on its cloud completed from the one view, with the arm and the
// motion in the loop, and the pick runs in MuJoCo on the true object. For comparison, each true object is
// also picked on two ideal inputs at its true pose: its catalog model, and its full surface as a cloud (the
// same planner path as a cluster's cloud, without the view's gaps).
//
// Prints per object and mode: status, the physics outcome, why; in total per mode: grasps with a planned
// motion, lifted (the object left the table in the hand: in the bin, or lost only in the carry), in the bin.
//
// usage: unknown_picks [SCENES=8] [--no-ideal]   (env TIME_LIMIT, default 1 s; MAX_TRIALS, default 3;
// INFERRED_PENALTY, the planner's default; SEED: scene k planned with SEED + k, default 1)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/apps/run_in_cell.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/learning/planning_session.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"
#include "unknown_scenes.hpp"

using namespace tipgrasp;

namespace {

struct Tally {
  int objects = 0, motion = 0, lifted = 0, in_bin = 0;
};

// Lifted: executed, and the object was in the hand above the table (in the bin, released elsewhere, or
// lost in the carry, not in the lift).
bool lifted(const std::string& outcome, const std::string& reason) {
  return outcome == "succeeded" || outcome == "not_in_bin" ||
         (outcome == "slipped" && reason.find("carry") != std::string::npos);
}

void count(Tally& t, const std::string& status, const std::string& outcome, const std::string& reason) {
  ++t.objects;
  t.motion += status == "succeeded" || status == "failed";
  t.lifted += lifted(outcome, reason);
  t.in_bin += status == "succeeded";
}

}  // namespace

int main(int argc, char** argv) {
  bool no_ideal = false;
  const int scenes = bench::parseSceneArguments(argc, argv, "--no-ideal", no_ideal);
  const bool ideal = !no_ideal;
  const auto catalog = grasping::ObjectCatalog::load(apps::catalogPath());
  const auto cell = std::make_shared<const kinematics::Cell>(kinematics::loadCell(apps::defaultCellFile()));
  const learning::PlanningSession session(kinematics::HandModel::fromUrdfFile(cell->hand_urdf),
                                          grasping::defaultCacheDirectory());
  const auto arm =
      std::make_shared<const grasping::ArmGraspChecker>(cell, session.hand(), session.planner().validator());
  const robot_io::MujocoExecutor executor(cell, session.hand());
  const auto library = apps::loadObjectLibrary({"key"}, {});  // holds none of the scenes' objects
  apps::RunInCellOptions o;
  if (const char* t = std::getenv("TIME_LIMIT")) o.run.planner.termination.time_limit = std::atof(t);
  if (const char* t = std::getenv("MAX_TRIALS")) o.pick.max_trials = std::atoi(t);
  if (const char* t = std::getenv("SQUEEZE")) o.unknown_squeeze = std::atof(t);
  if (const char* t = std::getenv("INFERRED_PENALTY"))
    o.run.planner.search.inferred_contact_penalty = std::atof(t);
  std::uint64_t base_seed = 1;  // scene k is planned with seed base_seed + k
  if (const char* t = std::getenv("SEED")) base_seed = std::strtoull(t, nullptr, 10);
  apps::PickOptions pick = o.pick;
  pick.planner = o.run.planner;
  const auto dir = std::filesystem::temp_directory_path() / "tipgrasp_unknown_picks";
  std::map<std::string, Tally> tally;
  for (int k = 0; k < scenes; ++k) {
    const auto scene = bench::writeUnknownScene(catalog, k, dir).scene;
    o.run.seed = base_seed + static_cast<std::uint64_t>(k);
    const Json report = apps::runInCell(dir.string(), session, library, cell, o);
    for (const auto& p : report["picks"]) {
      const std::string status = p["status"], outcome = p.contains("physics") && p["physics"].is_object()
                                                            ? p["physics"]["outcome"].get<std::string>()
                                                            : "";
      count(tally["cloud from one view"], status, outcome, p.value("reason", ""));
      std::printf("scene %d cluster %d (%s): %-13s %-22s %s\n", k, p["object"].get<int>(),
                  p.value("world_id", std::string("?")).c_str(), status.c_str(), outcome.c_str(),
                  p.value("reason", "").c_str());
    }
    if (!ideal) continue;
    // The true objects picked one at a time, each with the others standing (not moved by earlier picks).
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& so = scene.objects[i];
      const auto model = catalog.loadObject(so.id);
      const auto cloud =
          grasping::ObjectModel::fromCloud(so.id + "_cloud", model.surfacePoints(), model.surfaceNormals());
      std::vector<robot_io::SceneObject> others;
      std::vector<grasping::ObjectModel> other_models;
      other_models.reserve(scene.objects.size());
      for (std::size_t j = 0; j < scene.objects.size(); ++j)
        if (j != i) {
          other_models.push_back(catalog.loadObject(scene.objects[j].id));
          others.push_back({&other_models.back(), scene.objects[j].X_WO});
        }
      if (std::getenv("REACH")) {
        for (const auto* planned : {&model, &cloud}) {
          const auto hfts = planned == &model ? session.hfts(model) : grasping::Hfts::build(cloud);
          grasping::PlannerOptions po = o.run.planner;
          po.scene.X_WO = so.X_WO;
          po.scene.obstacles = grasping::tableOnlyScene(so.X_WO);
          std::map<std::string, int> why;
          int found = 0;
          for (int t = 0; t < 10; ++t) {
            Rng prng(100 + static_cast<std::uint64_t>(t));
            const auto plan = session.plan(*planned, hfts, po, prng);
            if (!plan.result.found()) continue;
            ++found;
            const auto& g = plan.result;
            const auto pre = grasping::approachPreshape(session.hand(), *planned, g.q, g.X_OH, g.contacts,
                                                        grasping::MotionOptions{});
            const auto chk =
                arm->check(*planned, so.X_WO, g.q, g.X_OH, po.scene.obstacles.get(), po.validation, pre);
            std::string motion_status;
            if (chk.executable()) {
              Rng mrng(7);
              const auto m = grasping::planPickAndPlace(*arm, *planned, so.X_WO, g.q, g.X_OH, g.contacts, chk,
                                                        po.scene.obstacles.get(), po.validation,
                                                        grasping::MotionOptions{}, mrng);
              motion_status = std::string(" motion ") + grasping::toString(m.status) + " " + m.reason;
              ++why[std::string("motion ") + grasping::toString(m.status)];
            }
            ++why[grasping::toString(chk.failure)];
            const Pose X_WH = so.X_WO * g.X_OH;
            std::printf("   %s %s approach z %.2f %.2f %.2f at %.2f %.2f %.2f: %s\n", so.id.c_str(),
                        planned == &model ? "model" : "cloud", X_WH.linear()(0, 2), X_WH.linear()(1, 2),
                        X_WH.linear()(2, 2), X_WH.translation().x(), X_WH.translation().y(),
                        X_WH.translation().z(), (grasping::toString(chk.failure) + motion_status).c_str());
          }
          std::printf("  %s %s: found %d;", so.id.c_str(), planned == &model ? "model" : "cloud", found);
          for (const auto& [w, n] : why) std::printf(" %s %d", w.c_str(), n);
          std::printf("\n");
        }
        continue;
      }
      for (const auto* planned : {&model, &cloud}) {
        Rng prng(1 + static_cast<std::uint64_t>(k));
        const auto hfts = planned == &model ? session.hfts(model) : grasping::Hfts::build(cloud);
        const auto r = apps::pickAndPlace(session, arm, executor, *planned, hfts, so.X_WO,
                                          grasping::tableOnlyScene(so.X_WO), others, pick, prng,
                                          robot_io::SceneObject{&model, so.X_WO});
        const std::string mode = planned == &model ? "true model" : "true surface as a cloud";
        const std::string status = apps::toString(r.status);
        const std::string outcome = r.motion.planned() ? robot_io::toString(r.execution.outcome) : "";
        count(tally[mode], status, outcome, r.reason);
        if (std::getenv("STATS")) {
          const auto& st = r.plan.result.stats;
          std::printf(
              "  stats: restarts %d refinements %ld screened %ld rejected %ld (arm %ld) q1 %ld time q1 %.3f "
              "validation %.3f arm %.3f motion %.3f post %.3f\n",
              st.restarts, st.refinements, st.screened, st.screen_rejections, st.screen_arm_rejections,
              st.q1_evaluations, st.q1_time_s, st.validation_time_s, st.arm_time_s, st.motion_time_s,
              st.post_optimization_time_s);
        }
        std::printf("scene %d %-9s %-24s: %-13s %-22s %s\n", k, so.id.c_str(), mode.c_str(), status.c_str(),
                    outcome.c_str(), r.reason.c_str());
      }
    }
  }
  for (const auto& [mode, t] : tally)
    std::printf("%-24s objects %2d, motion planned %2d, lifted %2d (%.0f%%), in the bin %2d (%.0f%%)\n",
                mode.c_str(), t.objects, t.motion, t.lifted, 100.0 * t.lifted / std::max(t.objects, 1),
                t.in_bin, 100.0 * t.in_bin / std::max(t.objects, 1));
  std::filesystem::remove_all(dir);
  return 0;
}

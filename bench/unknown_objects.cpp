// Objects nobody modelled (issue 29): seeded simulated tabletop scenes of catalog objects, perceived with a
// recognition library that holds none of them, so every cluster is "unknown" and planned on its cloud
// completed by mirroring (or, with --no-completion, as seen). Each grasp's contacts are scored against the
// simulator's ground truth: its distance to the nearest true object surface (the scene's meshes at their true
// poses, 5 000 samples each). Prints per cluster and in total: found within the plan budget, every contact
// within 1 cm of the true surface, plan time, completion time.
//
// usage: unknown_objects [SCENES=8] [--no-completion]   (env TIME_LIMIT, default 1 s; INFERRED_PENALTY, the
// planner's default 0.05; SEED, default 1)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/learning/planning_session.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"
#include "unknown_scenes.hpp"

using namespace tipgrasp;

int main(int argc, char** argv) {
  bool as_seen = false;
  const int scenes = bench::parseSceneArguments(argc, argv, "--no-completion", as_seen);
  const bool complete = !as_seen;
  const auto catalog = grasping::ObjectCatalog::load(apps::catalogPath());
  const learning::PlanningSession session(apps::loadHand("sdh"), grasping::defaultCacheDirectory());
  // A library of one object that none of the scenes holds: every cluster is unknown.
  const auto library = apps::loadObjectLibrary({"key"}, {});
  apps::RunOptions run;
  run.complete_shapes = complete;
  if (const char* t = std::getenv("TIME_LIMIT")) run.planner.termination.time_limit = std::atof(t);
  if (const char* p = std::getenv("INFERRED_PENALTY"))
    run.planner.search.inferred_contact_penalty = std::atof(p);
  if (const char* s = std::getenv("SEED")) run.seed = std::strtoull(s, nullptr, 10);
  const auto dir = std::filesystem::temp_directory_path() / "tipgrasp_unknown_objects";
  int clusters = 0, found = 0, on_surface = 0, contacts = 0, observed_contacts = 0;
  double plan_s = 0.0, completion_s = 0.0;
  for (int k = 0; k < scenes; ++k) {
    const auto [scene, rec] = bench::writeUnknownScene(catalog, k, dir);
    const auto& names =
        bench::kUnknownSceneSets[static_cast<std::size_t>(k) % bench::kUnknownSceneSets.size()];
    const Json report = apps::runSource(dir.string(), session, library, run);
    // The true surfaces in the camera frame.
    std::vector<Eigen::Matrix3Xd> truth_C;
    for (const auto& so : scene.objects) {
      grasping::ObjectModelOptions mo;
      mo.num_surface_samples = 5000;
      const auto m = grasping::ObjectModel::fromMesh(so.id, *so.mesh, mo);
      truth_C.push_back((rec.frames[0].X_WC.inverse() * so.X_WO) * m.surfacePoints());
    }
    for (const auto& g : report["grasps"]) {
      ++clusters;
      const std::string status = g.value("status", "");
      double worst = 0.0;
      std::string per_contact;
      if (status == "found") {
        ++found;
        if (g.contains("contacts_observed"))
          for (const auto& seen : g["contacts_observed"]) {
            ++contacts;
            observed_contacts += seen.get<bool>();
          }
        plan_s += g["plan"]["time_s"].get<double>();
        for (const auto& c : g["contacts_C"]) {
          const Eigen::Vector3d p(c["p"][0].get<double>(), c["p"][1].get<double>(), c["p"][2].get<double>());
          double nearest = 1e9;
          for (const auto& t : truth_C)
            nearest = std::min(nearest, (t.colwise() - p).colwise().norm().minCoeff());
          worst = std::max(worst, nearest);
          per_contact += " " + std::to_string(static_cast<int>(std::lround(1000 * nearest)));
        }
        on_surface += worst <= 0.01;
      }
      std::string plane_note;
      if (g.contains("completion")) {
        completion_s += g["completion"]["time_s"].get<double>();
        // The true object nearest the plane's cluster (by its first contact), and its centre's distance to
        // the plane.
        const auto& pl = g["completion"]["plane"];
        const Eigen::Vector3d n(pl["normal"][0].get<double>(), pl["normal"][1].get<double>(),
                                pl["normal"][2].get<double>());
        if (status == "found") {
          const auto& c0 = g["contacts_C"][0]["p"];
          const Eigen::Vector3d p(c0[0].get<double>(), c0[1].get<double>(), c0[2].get<double>());
          std::size_t best = 0;
          double bd = 1e9;
          for (std::size_t t = 0; t < truth_C.size(); ++t) {
            const double d = (truth_C[t].colwise() - p).colwise().norm().minCoeff();
            if (d < bd) {
              bd = d;
              best = t;
            }
          }
          const Eigen::Vector3d centre = truth_C[best].rowwise().mean();
          const auto& axis = g["completion"]["axis"];
          const auto& box = g["completion"]["box_fit"];
          if (g["completion"]["method"] == "box") {  // the true centre's horizontal distance to the box's
            const Eigen::Vector3d b(box["bottom_center"][0].get<double>(),
                                    box["bottom_center"][1].get<double>(),
                                    box["bottom_center"][2].get<double>());
            const Eigen::Vector3d up(box["axes"][2][0].get<double>(), box["axes"][2][1].get<double>(),
                                     box["axes"][2][2].get<double>());
            const Eigen::Vector3d off = (centre - b) - (centre - b).dot(up) * up;
            char note[160];
            std::snprintf(note, sizeof note, " %s box %.0f x %.0f x %.0f mm, centre off %.0f mm",
                          scene.objects[best].id.c_str(), 1000 * box["size_m"][0].get<double>(),
                          1000 * box["size_m"][1].get<double>(), 1000 * box["size_m"][2].get<double>(),
                          1000 * off.norm());
            plane_note = note;
          } else if (axis.is_null()) {
            plane_note = " " + scene.objects[best].id + " mirrored, centre off plane " +
                         std::to_string(
                             static_cast<int>(std::lround(1000 * (n.dot(centre) + pl["d"].get<double>())))) +
                         " mm";
          } else {  // the true centre's distance to the fitted axis
            const Eigen::Vector3d a(axis["point"][0].get<double>(), axis["point"][1].get<double>(),
                                    axis["point"][2].get<double>());
            const Eigen::Vector3d u(axis["direction"][0].get<double>(), axis["direction"][1].get<double>(),
                                    axis["direction"][2].get<double>());
            const Eigen::Vector3d off = (centre - a) - (centre - a).dot(u) * u;
            plane_note = " " + scene.objects[best].id + " revolved, centre off axis " +
                         std::to_string(static_cast<int>(std::lround(1000 * off.norm()))) + " mm";
          }
        }
      }
      std::printf(
          "scene %d cluster %d: %-20s farthest contact from the true surface %5.1f mm (mm:%s)%s%s\n", k,
          g["object"].get<int>(), status.c_str(), 1000 * worst, per_contact.c_str(), plane_note.c_str(),
          g.contains("contacts_observed") ? (" observed " + g["contacts_observed"].dump()).c_str() : "");
    }
    std::printf("scene %d (%s...): perception %.0f ms\n", k, names[0].c_str(),
                1000 * report["time_s"]["total"].get<double>());
  }
  std::printf(
      "%s: %d clusters, grasp found %d (%.0f%%), every contact within 1 cm of the true surface %d "
      "(%.0f%%); contacts on observed points %d of %d; mean plan %.0f ms, mean completion %.1f ms\n",
      complete ? "completed" : "as seen", clusters, found, 100.0 * found / clusters, on_surface,
      100.0 * on_surface / clusters, observed_contacts, contacts, found ? 1000 * plan_s / found : 0.0,
      clusters ? 1000 * completion_s / clusters : 0.0);
  std::filesystem::remove_all(dir);
  return 0;
}

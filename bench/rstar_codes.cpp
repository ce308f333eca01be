// R* trained on the codes of its experiences' grasps C(γ) against R* on C(F(Θ_E)) (issue #4, P.4). Gathers
// EXPERIENCES grasps per training object with the memory's R (α = 0.5, 1 s budget, seed 7), as
// `tipgrasp plan --record` would store them, trains R* on them both ways (same seed), then plans PLANS grasps
// per object (seed 1) with R, with R* alone (the paper's planner: Γ = R*, no Q1) and with R* and its fallback
// to R (the session's planner), and prints per object and planner: mean validated Q1, mean plan time (ms),
// mean ε_heuristic (cm), the mean score each R* gives the planner's grasps (0 = a median experience; below
// the coverage threshold = not covered), and the plans that fell back (by reason).
// Run: build/release/bench/rstar_codes MEMORY   (env EXPERIENCES, default 600; PLANS, default 30;
// TRAIN_OBJECTS, default rivella,box, each name optionally with :COUNT experiences; OBJECTS, default
// rivella,box,pen,jug,ball,key)
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/learning/memory.hpp"

using namespace tipgrasp;
using namespace tipgrasp::grasping;

namespace {

int envInt(const char* name, int fallback) {
  const char* e = std::getenv(name);
  return e ? std::max(1, std::atoi(e)) : fallback;
}

std::vector<std::string> envList(const char* name, const char* fallback) {
  std::stringstream in(std::getenv(name) ? std::getenv(name) : fallback);
  std::vector<std::string> out;
  for (std::string s; std::getline(in, s, ',');) out.push_back(s);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: rstar_codes MEMORY\n");
    return 2;
  }
  const int experiences_per_object = envInt("EXPERIENCES", 600), plans = envInt("PLANS", 30);
  const learning::PlanningSession with_r(apps::loadHand("sdh"), defaultCacheDirectory(),
                                         {"forest", argv[1], {}});
  const auto& hand = with_r.hand();
  const auto R = learning::ForestHeuristic::deserialize(
      hand, learning::Memory::open(argv[1], hand)->model("forest")->second);
  const auto catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
  PlannerOptions o;
  o.search.alpha = 0.5;
  o.termination.time_limit = 1.0;
  std::vector<learning::Experience> experiences;
  for (const auto& entry : envList("TRAIN_OBJECTS", "rivella,box")) {
    // "name" or "name:count" (count experiences of that object instead of EXPERIENCES).
    const auto colon = entry.find(':');
    const std::string name = entry.substr(0, colon);
    const int count =
        colon == std::string::npos ? experiences_per_object : std::atoi(entry.c_str() + colon + 1);
    const auto object = catalog.loadObject(name);
    const auto hfts = with_r.hfts(object);
    Rng rng(7);
    for (int i = 0; i < count; ++i)
      if (const auto p = with_r.planner().plan(object, hfts, o, rng); p.found())
        experiences.push_back(apps::experienceOf(object, p, 0));
  }
  auto without_contacts = experiences;
  for (auto& e : without_contacts) e.contacts.clear();
  std::shared_ptr<const learning::ForestHeuristic> rstar[2];
  for (int k = 0; k < 2; ++k) {
    Rng rng(11);
    rstar[k] = learning::ForestHeuristic::trainRStar(hand, k == 0 ? without_contacts : experiences, {}, rng);
  }
  const double min_q1 = learning::experienceQualityFloor(experiences);
  std::printf("%zu experiences; R* coverage thresholds: C(F(theta)) %.2f, C(gamma) %.2f; Q1 floor %.3f\n",
              experiences.size(), rstar[0]->coverageThreshold(), rstar[1]->coverageThreshold(), min_q1);
  std::printf("%-8s %-22s %7s %8s %8s %16s %9s\n", "object", "planner", "Q1", "ms", "eps_h", "score F/gamma",
              "fell_back");
  for (const auto& name : envList("OBJECTS", "rivella,box,pen,jug,ball,key")) {
    const auto object = catalog.loadObject(name);
    const auto hfts = with_r.hfts(object);
    for (int planner = 0; planner < 5; ++planner) {  // R, then R* alone and with fallback for each R*
      const int k = (planner - 1) / 2;
      const auto session = planner == 0 ? nullptr
                                        : std::make_unique<learning::PlanningSession>(
                                              hand, defaultCacheDirectory(), R, rstar[k], min_q1);
      const bool alone = planner % 2 == 1;
      Rng rng(1);
      double q1 = 0, time = 0, eps = 0, score[2] = {0, 0};
      int found = 0, fell_back = 0;
      std::map<std::string, int> reasons;
      for (int i = 0; i < plans; ++i) {
        PlanResult r;
        if (planner == 0) {
          r = with_r.planner().plan(object, hfts, o, rng);
        } else if (alone) {
          auto ro = o;
          ro.search.objective = PlannerObjective::ReachabilityOnly;
          r = session->planner().plan(object, hfts, ro, rng);
        } else {
          auto p = session->plan(object, hfts, o, rng);
          fell_back += p.fellBack();
          if (p.fellBack()) ++reasons[learning::toString(p.fallback)];
          r = std::move(p.result);
        }
        time += r.time_s;
        if (!r.found()) continue;
        ++found;
        q1 += r.q1;
        eps += r.epsilon_heuristic;
        const auto e = apps::experienceOf(object, r, 0);
        for (int j = 0; j < 2; ++j)
          score[j] +=
              rstar[j]
                  ->evaluate(computeGraspCode(e.contacts, rstar[j]->codeOptions()), e.centroid_distance)
                  .score;
      }
      const char* labels[] = {"R", "R* alone, C(F(theta))", "R*+fallback, C(F(theta))", "R* alone, C(gamma)",
                              "R*+fallback, C(gamma)"};
      const double n = std::max(found, 1);
      std::string why;
      for (const auto& [reason, count] : reasons) why += " " + reason + " " + std::to_string(count);
      std::printf("%-8s %-22s %7.3f %8.2f %8.3f %7.1f/%-8.1f %4d/%d%s%s\n", name.c_str(), labels[planner],
                  q1 / n, 1000 * time / plans, 100 * eps / n, score[0] / n, score[1] / n, fell_back, plans,
                  found < plans ? " (not all found)" : "", why.c_str());
    }
  }
}

// Plan one fingertip grasp with the library: the bundled Schunk SDH, the catalog's box, the kd-tree
// heuristic.
#include <iostream>

#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/learning/planning_session.hpp"

int main(int argc, char** argv) {
  using namespace tipgrasp;
  const std::string data = argc > 1 ? argv[1] : "datasets";  // the bundled data folder
  const auto hand = kinematics::HandModel::fromUrdfFile(data + "/hands/sdh/sdh.urdf");
  const auto object = grasping::ObjectCatalog::load(data + "/objects/catalog.json").loadObject("box");
  const learning::PlanningSession session(hand, grasping::defaultCacheDirectory());  // kd-tree, cached
  grasping::PlannerOptions options;      // defaults: Γ = Q1 + 3 R, 1 s budget
  options.termination.time_limit = 2.0;  // seconds
  Rng rng(1);                            // seeded: the same seed gives the same grasp
  const auto plan = session.plan(object, session.hfts(object), options, rng);
  if (!plan.result.found()) {
    std::cerr << "no grasp: " << grasping::toString(plan.result.status) << "\n";
    return 1;
  }
  std::cout << "Q1 " << plan.result.q1 << ", epsilon " << 100 * plan.result.epsilon << " cm, "
            << plan.result.time_s * 1e3 << " ms\nq (rad) " << plan.result.q.transpose() << "\nX_OH\n"
            << plan.result.X_OH.matrix() << "\n";
  for (const auto& c : plan.result.contacts) std::cout << "contact " << c.p.transpose() << "\n";
}

// How accurately two learned R place grasps (issue #4: P.3, and R's turned-normal training codes). For each
// object, each model's ε_heuristic (Θ_γ as predicted, hand pose by the closed-form fit, cm) on
//   (a) the fingertips of memory B's experiences of the object: codes the hand reaches, with the pads'
//   normals; (b) the contacts of PLANS grasps planned with each model (α = 0.5, 1 s budget, seed 23): codes
//   of surface
//       contacts, with the surface's normals; also given the pads' normals at the found grasp, and the mean
//       angle between pad and surface normal;
// with the plans' Q1 and time. Models: A = memory A's R and B = memory B's R, or with --retrain, R trained on
// memory B's manifold on the exact codes only (A) and with the default options, turned-normal copies (B).
// Run: build/release/bench/heuristic_error MEMORY_A MEMORY_B OBJECTS [--retrain]   (OBJECTS: a,b,c; env
// PLANS, default 40)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <sstream>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/memory.hpp"

using namespace tipgrasp;

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5 || (argc == 5 && std::string(argv[4]) != "--retrain")) {
    std::cerr << "usage: heuristic_error MEMORY_A MEMORY_B OBJECTS [--retrain]\n";
    return 2;
  }
  const bool retrain = argc == 5;
  const int plans = std::getenv("PLANS") ? std::max(1, std::atoi(std::getenv("PLANS"))) : 40;
  const auto hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  const kinematics::SelfCollisionChecker checker{hand};
  const auto catalog =
      grasping::ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
  const auto memory_b = learning::Memory::open(argv[2], hand);
  std::shared_ptr<const learning::ForestHeuristic> R[2];
  if (retrain) {
    const Eigen::MatrixXd manifold = memory_b->manifold();
    for (int k = 0; k < 2; ++k) {
      learning::ForestHeuristicOptions o;
      if (k == 0) o.code_normal_turn_copies = 0;
      Rng rng(5);
      const auto t = std::chrono::steady_clock::now();
      R[k] = learning::ForestHeuristic::trainR(hand, manifold, o, rng);
      std::cout << (k == 0 ? "A" : "B") << ": R trained on B's manifold ("
                << (k == 0 ? "exact codes" : "with turned-normal copies") << ") in "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count() << " s\n";
    }
  } else {
    R[0] = learning::ForestHeuristic::deserialize(
        hand, learning::Memory::open(argv[1], hand)->model("forest")->second);
    R[1] = learning::ForestHeuristic::deserialize(hand, memory_b->model("forest")->second);
  }
  auto eps = [&](const learning::ForestHeuristic& h, const std::vector<Contact>& cs) {
    const auto est = h.evaluate(computeGraspCode(cs, h.codeOptions()), 0.0);
    kinematics::HandData d(hand);
    const auto tips = kinematics::fingertipContacts(hand, est.q, d);
    const Pose X = grasping::fitHandPose(tips, cs, grasping::LeastSquaresOptions{}.normal_weight);
    double e2 = 0;
    for (std::size_t i = 0; i < cs.size(); ++i) e2 += (X * tips[i].p - cs[i].p).squaredNorm();
    return 100 * std::sqrt(e2);
  };
  const auto experiences = memory_b->allExperiences();
  std::stringstream objects(argv[3]);
  for (std::string name; std::getline(objects, name, ',');) {
    const auto object = catalog.loadObject(name);
    const auto hfts = grasping::Hfts::loadOrBuild(object, {}, grasping::defaultCacheDirectory());
    std::cout << "== " << name << "\n";
    {
      double e[2] = {0, 0};
      int n = 0;
      kinematics::HandData d(hand);
      for (const auto& x : experiences) {
        if (x.object != name) continue;
        const auto tips = kinematics::fingertipContacts(hand, x.q, d);
        const std::vector<Contact> cs(tips.begin(), tips.end());
        for (int k = 0; k < 2; ++k) e[k] += eps(*R[k], cs);
        ++n;
      }
      if (n > 0)
        std::cout << "  (a) B's " << n << " experiences, pads' normals: eps_heuristic_cm A " << e[0] / n
                  << " B " << e[1] / n << "\n";
    }
    for (int m = 0; m < 2; ++m) {
      const grasping::GraspPlanner planner(hand, checker, *R[m]);
      grasping::PlannerOptions po;
      po.search.alpha = 0.5;
      po.termination.time_limit = 1.0;
      Rng rng(23);
      double e[2] = {0, 0}, e_pad[2] = {0, 0}, q1 = 0, time = 0, angle = 0;
      int n = 0;
      for (int i = 0; i < plans; ++i) {
        const auto res = planner.plan(object, hfts, po, rng);
        time += res.time_s;
        if (!res.found()) continue;
        ++n;
        q1 += res.q1;
        auto pads = res.contacts;  // the planned positions with the pads' normals at the found grasp
        for (std::size_t c = 0; c < pads.size(); ++c) {
          pads[c].n = res.fingertips_achieved[c].n;
          angle += std::acos(std::clamp(-pads[c].n.dot(res.contacts[c].n), -1.0, 1.0)) / double(pads.size());
        }
        for (int k = 0; k < 2; ++k) {
          e[k] += eps(*R[k], res.contacts);
          e_pad[k] += eps(*R[k], pads);
        }
      }
      if (n == 0) continue;
      std::cout << "  (b) planned with " << (m == 0 ? "A" : "B") << ": " << n << "/" << plans << " found, Q1 "
                << q1 / n << ", " << 1000 * time / plans << " ms/plan; eps_heuristic_cm A " << e[0] / n
                << " B " << e[1] / n << "; with the pads' normals A " << e_pad[0] / n << " B " << e_pad[1] / n
                << " (pad vs surface normal " << angle / n * 180 / std::numbers::pi << " deg)\n";
    }
  }
}

// Planner figures (issues #3, #4): per object of the paper's six, success within the 1 s budget, median and
// mean plan time, mean ε, mean Q1, Q1 evaluations per grasp and Q1's share of the time, for α = 0 (quality
// only), the kd-tree heuristic (α = 3), and, with env MEMORY=<a memory trained by tipgrasp evolve
// --train-rstar>, the learned R (α = 0.5), R* (with its fallback to R) and R* alone (rstar_only: the paper's
// planner, no fallback), side by side in one run, with each stage's share of the plan time (screen_share: the
// pad-normal screen; for rstar the stages are the fallback's when it fell back), the failed validations per
// plan by reason (fail_*) and the object-penetration failures per plan by deepest link (pen_<link>); the time
// of one Q1 evaluation, and of one at the validation's settings on force-closure contacts (BM_Q1ForceClosure:
// what every found grasp pays), and of validate() on found grasps (BM_ValidateFound).
// Run: build/release/bench/bench_planner [--benchmark_filter=...]   (env PLANS_PER_CASE, default 50;
// MEMORY; Q1_BOUND_POOL, Q1_BOUND_RAY=0|1 override PlannerOptions::q1_bounds.pool and .ray;
// LEAF_CANDIDATES, ITERATIONS_PER_LEVEL and CANDIDATE_ASSIGNMENTS=0|1 override leaf_candidates,
// iterations_per_level and candidate_assignments, SCREEN_PAD_NORMALS=0|1 screen_pad_normals,
// SKIP_CODE_MATCH_BELOW=m skip_code_match_below; RESTART_MEMORY=p gives each case's plans one RestartMemory,
// with restart_memory_probability p)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>

#include "ceres_grasp_refinement.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

struct Setup {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  std::shared_ptr<const learning::KdTreeHeuristic> kdtree =
      learning::KdTreeHeuristic::loadOrBuild(hand, checker, {}, defaultCacheDirectory());
  GraspPlanner planner{hand, checker, *kdtree};
  ObjectCatalog catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
};
Setup& setup() {
  static Setup s;
  return s;
}

// Sessions over a trained memory (env MEMORY), or null.
const learning::PlanningSession* learnedSession(const std::string& kind) {
  static const char* memory = std::getenv("MEMORY");
  if (!memory) return nullptr;
  static const learning::PlanningSession forest(apps::loadHand("sdh"), defaultCacheDirectory(),
                                                {"forest", memory, {}});
  static const learning::PlanningSession rstar(apps::loadHand("sdh"), defaultCacheDirectory(),
                                               {"rstar", memory, {}});
  return kind == "forest" ? &forest : &rstar;
}

int plansPerCase() {
  const char* e = std::getenv("PLANS_PER_CASE");
  return e ? std::max(1, std::atoi(e)) : 50;
}

void BM_Plan(benchmark::State& state, const std::string& object_name, const std::string& mode, double alpha) {
  const auto object = setup().catalog.loadObject(object_name);
  const Hfts hfts = Hfts::loadOrBuild(object, {}, defaultCacheDirectory());
  PlannerOptions o;
  o.search.alpha = alpha;
  o.termination.time_limit = 1.0;
  if (const char* e = std::getenv("Q1_BOUND_POOL")) o.q1_bounds.pool = std::max(0, std::atoi(e));
  if (const char* e = std::getenv("Q1_BOUND_RAY")) o.q1_bounds.ray = std::atoi(e) != 0;
  if (const char* e = std::getenv("LEAF_CANDIDATES")) o.search.leaf_candidates = std::max(1, std::atoi(e));
  if (const char* e = std::getenv("ITERATIONS_PER_LEVEL"))
    o.search.iterations_per_level = std::max(1, std::atoi(e));
  if (const char* e = std::getenv("CANDIDATE_ASSIGNMENTS"))
    o.search.candidate_assignments = std::atoi(e) != 0;
  if (const char* e = std::getenv("SCREEN_PAD_NORMALS")) o.search.screen_pad_normals = std::atoi(e) != 0;
  if (const char* e = std::getenv("SKIP_CODE_MATCH_BELOW"))
    o.post_optimization.skip_code_match_below = std::atof(e);
  const char* restart_memory = std::getenv("RESTART_MEMORY");
  if (restart_memory) o.search.restart_memory_probability = std::atof(restart_memory);
  const int n = plansPerCase();
  for (auto _ : state) {
    Rng rng(1);
    RestartMemory memory;  // one per case: its plans learn from each other
    RestartMemory* const memory_used = restart_memory ? &memory : nullptr;
    std::vector<double> times;
    double eps = 0, eps_h = 0, q1 = 0, q1_time = 0, modeled = 0, total = 0, heuristic = 0, post = 0,
           validation = 0, screen = 0;
    long q1_evals = 0, fell_back = 0, restarts = 0, heuristic_evals = 0, screened = 0, screen_rejections = 0;
    long below_min_gamma = 0,
         abandoned = 0;  // restarts whose best leaves all scored below SearchOptions::min_candidate_gamma
    std::vector<long> by_reason(PlanStatistics{}.validation_failures.size(), 0);  // failed validations
    std::map<std::string, long> penetrating;  // object-penetration failures by deepest link
    int found = 0;
    for (int i = 0; i < n; ++i) {
      const auto* learned = mode == "forest" || mode == "rstar" || mode == "rstar_only"
                                ? learnedSession(mode == "forest" ? "forest" : "rstar")
                                : nullptr;
      PlanResult r;
      if (mode == "rstar_only") {  // R* alone (the paper's planner: no fallback to R)
        auto ro = o;
        ro.search.objective = PlannerObjective::ReachabilityOnly;
        r = learned->planner().plan(object, hfts, ro, rng, memory_used);
      } else if (learned) {
        auto p = learned->plan(object, hfts, o, rng, memory_used);
        fell_back += p.fellBack();
        r = std::move(p.result);
      } else {
        r = setup().planner.plan(object, hfts, o, rng, memory_used);
      }
      times.push_back(r.time_s);
      total += r.time_s;
      q1_time += r.stats.q1_time_s;
      modeled += modeledCost(r.stats);
      q1_evals += r.stats.q1_evaluations;
      heuristic_evals += r.stats.heuristic_evaluations;
      heuristic += r.stats.heuristic_time_s;
      post += r.stats.post_optimization_time_s;
      validation += r.stats.validation_time_s;
      screened += r.stats.screened;
      screen += r.stats.screen_time_s;
      screen_rejections += r.stats.screen_rejections;
      for (std::size_t k = 0; k < by_reason.size(); ++k) by_reason[k] += r.stats.validation_failures.at(k);
      restarts += r.stats.restarts;
      below_min_gamma += r.stats.restarts_below_min_gamma;
      abandoned += r.stats.restarts_abandoned;
      for (const auto& [link, count] : r.stats.penetrating_links) penetrating[link] += count;
      if (!r.found()) continue;
      ++found;
      eps += r.epsilon;
      eps_h += r.epsilon_heuristic;
      q1 += r.q1;
    }
    std::sort(times.begin(), times.end());
    state.counters["success"] = double(found) / n;
    state.counters["median_ms"] = 1000 * times[times.size() / 2];
    state.counters["mean_ms"] = 1000 * total / n;
    state.counters["modeled_ms"] = 1000 * modeled / n;  // grasping::modeledCost (for R*: of its result only)
    state.counters["eps_heuristic_cm"] = found ? 100 * eps_h / found : 0;
    state.counters["eps_cm"] = found ? 100 * eps / found : 0;
    state.counters["q1"] = found ? q1 / found : 0;
    state.counters["q1_evals"] = double(q1_evals) / n;
    state.counters["q1_share"] = q1_time / total;
    state.counters["heuristic_share"] = heuristic / total;
    state.counters["heuristic_evals"] = double(heuristic_evals) / n;
    state.counters["post_opt_share"] = post / total;
    state.counters["validation_share"] = validation / total;
    state.counters["screened"] = double(screened) / n;
    state.counters["screen_share"] = screen / total;
    state.counters["screen_rejections"] = double(screen_rejections) / n;
    state.counters["failed_validations"] =
        double(std::accumulate(by_reason.begin(), by_reason.end(), 0L)) / n;
    state.counters["restarts"] = double(restarts) / n;
    state.counters["below_min_gamma"] = double(below_min_gamma) / n;
    state.counters["abandoned"] = double(abandoned) / n;
    for (std::size_t k = 1; k < by_reason.size(); ++k)  // failed validations per plan by reason
      if (by_reason[k] > 0)
        state.counters[std::string("fail_") + toString(static_cast<ValidationFailure>(k))] =
            double(by_reason[k]) / n;
    for (const auto& [link, count] : penetrating)  // per plan, by the deepest link
      state.counters["pen_" + link] = double(count) / n;
    if (mode == "rstar") state.counters["fell_back"] = double(fell_back) / n;
  }
}

void registerPlans() {
  for (const char* obj : {"rivella", "box", "pen", "jug", "ball", "key"})
    for (const auto& [label, alpha] : {std::pair<const char*, double>{"alpha0", 0.0},
                                       {"kdtree", 3.0},
                                       {"forest", 0.5},
                                       {"rstar", 0.5},
                                       {"rstar_only", 0.5}}) {
      if (std::string(label) != "alpha0" && std::string(label) != "kdtree" && !std::getenv("MEMORY"))
        continue;
      benchmark::RegisterBenchmark((std::string("BM_Plan/") + obj + "/" + label).c_str(),
                                   [obj = std::string(obj), label = std::string(label),
                                    alpha = alpha](benchmark::State& s) { BM_Plan(s, obj, label, alpha); })
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
}

// Q1 of the 256 grasps in turn, from their wrenches: qhull's general hull (`hull`) or computeQ1(W, k).
void runQ1(benchmark::State& state, const std::vector<std::vector<Contact>>& grasps,
           const Eigen::Vector3d& centre, const GraspQualityOptions& o, bool hull) {
  std::size_t i = 0;
  for (auto _ : state) {
    const auto W = contactWrenches(grasps[i++ & 255], centre, o);
    benchmark::DoNotOptimize(hull ? computeQ1(W).q1 : computeQ1(W, o.cone_edges).q1);
  }
}

void BM_Q1(benchmark::State& state) {
  const auto ball = setup().catalog.loadObject("box");
  Rng rng(2);
  std::vector<std::vector<Contact>> grasps;
  for (int i = 0; i < 256; ++i) {
    std::vector<Contact> cs;
    for (int k = 0; k < 3; ++k) {
      const auto j = static_cast<Eigen::Index>(rng.uniformIndex(ball.surfacePoints().cols()));
      cs.push_back({ball.surfacePoints().col(j), ball.surfaceNormals().col(j)});
    }
    grasps.push_back(cs);
  }
  GraspQualityOptions o;
  o.cone_edges = static_cast<int>(state.range(0));
  o.torque_scale = 1.0 / ball.maxRadius();
  runQ1(state, grasps, ball.centerOfMass(), o, state.range(1) == 0);
}
// Args: cone edges; 0 = qhull's general hull (computeQ1(W)), 1 = the three-polygon facet enumeration.
BENCHMARK(BM_Q1)->Args({4, 0})->Args({4, 1})->Args({8, 0})->Args({8, 1})->Unit(benchmark::kMicrosecond);

// Q1 as validation computes it for a found grasp: force-closure contact triples (rejection-sampled on the
// object's surface samples), the validation's friction and cone (ValidationOptions::quality), λ = 1/r_max.
void BM_Q1ForceClosure(benchmark::State& state, const std::string& object_name) {
  const auto object = setup().catalog.loadObject(object_name);
  GraspQualityOptions o = ValidationOptions{}.quality;
  o.torque_scale = 1.0 / object.maxRadius();
  Rng rng(2);
  std::vector<std::vector<Contact>> grasps;
  while (grasps.size() < 256) {
    std::vector<Contact> cs;
    for (int k = 0; k < 3; ++k) {
      const auto j = static_cast<Eigen::Index>(rng.uniformIndex(object.surfacePoints().cols()));
      cs.push_back({object.surfacePoints().col(j), object.surfaceNormals().col(j)});
    }
    if (computeQ1(cs, object.centerOfMass(), o).force_closure) grasps.push_back(cs);
  }
  runQ1(state, grasps, object.centerOfMass(), o, state.range(0) == 0);
}
// Arg: 0 = qhull's general hull, 1 = the three-polygon facet enumeration.
BENCHMARK_CAPTURE(BM_Q1ForceClosure, box, "box")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Q1ForceClosure, key, "key")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Q1ForceClosure, rivella, "rivella")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// validate() on grasps the kd-tree planner found (64 per object, seeded; what every found grasp pays once):
// each link's penetration against the object's mesh and surface samples, self-collision, Q1. Arg 0:
// validation's own early exits (the planner's call); the counter `valid` checks that the grasps stay valid.
void BM_ValidateFound(benchmark::State& state, const std::string& object_name) {
  auto& s = setup();
  const auto object = s.catalog.loadObject(object_name);
  const auto hfts = Hfts::loadOrBuild(object, {}, defaultCacheDirectory());
  PlannerOptions o;
  o.search.alpha = 3.0;
  o.termination.time_limit = 1.0;
  struct Found {
    Eigen::VectorXd q;
    Pose X_OH;
    std::vector<Contact> contacts;
  };
  std::vector<Found> found;
  Rng rng(11);
  for (int i = 0; i < 200 && found.size() < 64; ++i)
    if (const auto r = s.planner.plan(object, hfts, o, rng); r.found())
      found.push_back({r.q, r.X_OH, r.contacts});
  ValidationOptions vo = o.validation;
  vo.quality.torque_scale = 1.0 / object.maxRadius();
  const GraspValidator validator(s.hand, s.checker);
  std::size_t i = 0;
  long valid = 0;
  for (auto _ : state) {
    const auto& g = found[i++ % found.size()];
    valid += validator.validate(object, g.q, g.X_OH, g.contacts, vo).valid();
  }
  state.counters["valid"] = double(valid) / double(std::max<std::size_t>(i, 1));
  state.counters["grasps"] = double(found.size());
}
BENCHMARK_CAPTURE(BM_ValidateFound, rivella, "rivella")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ValidateFound, box, "box")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ValidateFound, ball, "ball")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ValidateFound, key, "key")->Unit(benchmark::kMicrosecond);

// The surface sample nearest a fingertip (the validation's achieved contact, 3 per validation): the object's
// kd-tree (Arg 1) against scanning the 5000 samples (Arg 0, what the validation did before).
void BM_NearestSurfaceSample(benchmark::State& state) {
  const auto jug = setup().catalog.loadObject("jug");
  const auto& P = jug.surfacePoints();
  Rng rng(3);
  std::vector<Eigen::Vector3d> queries;
  for (int i = 0; i < 256; ++i) {
    const auto j = static_cast<Eigen::Index>(rng.uniformIndex(static_cast<std::uint64_t>(P.cols())));
    queries.push_back(P.col(j) + 0.005 * tipgrasp::uniformVector3(rng, -0.5, 0.5));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = queries[i++ & 255];
    Eigen::Index best = 0;
    if (state.range(0) == 1)
      best = jug.nearestSurfaceSample(q);
    else
      (P.colwise() - q).colwise().squaredNorm().minCoeff(&best);
    benchmark::DoNotOptimize(best);
  }
}
BENCHMARK(BM_NearestSurfaceSample)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One ray-facet bound (q1UpperBoundAlong) on the same grasps, from a random direction (the planner starts it
// from a nearby grasp's facet normal, which needs fewer pivots).
void BM_Q1RayBound(benchmark::State& state) {
  const auto box = setup().catalog.loadObject("box");
  Rng rng(2);
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> wrenches;
  std::vector<Eigen::Matrix<double, 6, 1>> starts;
  GraspQualityOptions o;
  o.cone_edges = static_cast<int>(state.range(0));
  o.torque_scale = 1.0 / box.maxRadius();
  for (int i = 0; i < 256; ++i) {
    std::vector<Contact> cs;
    for (int k = 0; k < 3; ++k) {
      const auto j = static_cast<Eigen::Index>(rng.uniformIndex(box.surfacePoints().cols()));
      cs.push_back({box.surfacePoints().col(j), box.surfaceNormals().col(j)});
    }
    wrenches.push_back(contactWrenches(cs, box.centerOfMass(), o));
    Eigen::Matrix<double, 6, 1> u;
    for (int k = 0; k < 6; ++k) u[k] = rng.normal();
    starts.push_back(u.normalized());
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q1UpperBoundAlong(wrenches[i & 255], starts[i & 255]).bound);
    ++i;
  }
}
BENCHMARK(BM_Q1RayBound)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

// The joint-and-pose refinement (refineGrasp, our dense Levenberg–Marquardt) against the same problem in
// Ceres (tests/support/ceres_grasp_refinement: bounded joints, left-SE(3) manifold, DENSE_QR), on 64 seeded
// problems: arg 0 = reachable contacts from a start 0.1 rad off (the planner's usual case), arg 1 = contacts
// pushed 1–3 cm apart (no exact solution). Counters: mean final ε and iterations.
void BM_RefineGrasp(benchmark::State& state, bool use_ceres) {
  const auto& hand = setup().hand;
  Rng rng(41);
  struct Problem {
    Eigen::VectorXd q0;
    Pose X0;
    std::vector<Contact> contacts;
  };
  std::vector<Problem> problems;
  kinematics::HandData data(hand);
  for (int i = 0; i < 64; ++i) {
    const Eigen::VectorXd q_true = kinematics::sampleUniformConfiguration(hand, rng);
    Pose X = Pose::Identity();
    X.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
    std::vector<Contact> contacts;
    for (const auto& t : kinematics::fingertipContacts(hand, q_true, data)) {
      Contact c = transform(X, t);
      c.n = -c.n;
      contacts.push_back(c);
    }
    if (state.range(0) == 1) {
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const auto& c : contacts) centroid += c.p / double(contacts.size());
      for (auto& c : contacts) c.p += rng.uniform(0.01, 0.03) * (c.p - centroid).normalized();
    }
    Eigen::VectorXd q0 = q_true;
    for (Eigen::Index k = 0; k < q0.size(); ++k) q0[k] += 0.1 * rng.normal();
    q0 = q0.cwiseMax(hand.lowerLimits()).cwiseMin(hand.upperLimits());
    const Pose X0 = fitHandPose(kinematics::fingertipContacts(hand, q0, data), contacts, 0.005);
    problems.push_back({q0, X0, contacts});
  }
  const LeastSquaresOptions o;  // the planner's: 60 iterations at most
  std::size_t i = 0;
  double eps = 0, iterations = 0;
  for (auto _ : state) {
    const auto& p = problems[i++ % problems.size()];
    const auto fit = use_ceres ? test_support::refineGraspWithCeres(hand, p.q0, p.X0, p.contacts, o).fit
                               : refineGrasp(hand, p.q0, p.X0, p.contacts, o);
    eps += fit.epsilon;
    iterations += fit.iterations;
  }
  state.counters["eps_cm"] = 100 * eps / double(i);
  state.counters["iterations"] = iterations / double(i);
}
BENCHMARK_CAPTURE(BM_RefineGrasp, ours, false)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_RefineGrasp, ceres, true)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The pad-normal screen's and every candidate's closed-form hand pose (fitHandPose, weighted Kabsch with a
// 3 x 3 SVD) on 64 seeded fingertip-contact sets, and the forward kinematics it follows (fingertipContacts).
void BM_FitHandPose(benchmark::State& state) {
  const auto& hand = setup().hand;
  Rng rng(43);
  kinematics::HandData data(hand);
  std::vector<std::pair<std::vector<Contact>, std::vector<Contact>>> problems;
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 64; ++i) {
    const Eigen::VectorXd q = kinematics::sampleUniformConfiguration(hand, rng);
    qs.push_back(q);
    const auto tips = kinematics::fingertipContacts(hand, q, data);
    std::vector<Contact> contacts;
    for (const auto& t : tips) contacts.push_back({t.p + 0.01 * tipgrasp::normalVector3(rng), -t.n});
    problems.emplace_back(tips, contacts);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto k = i++ % problems.size();
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(fitHandPose(problems[k].first, problems[k].second, 0.005).translation().x());
    else
      benchmark::DoNotOptimize(kinematics::fingertipContacts(hand, qs[k], data).front().p.x());
  }
}
// Arg: 0 = fitHandPose, 1 = fingertipContacts (forward kinematics).
BENCHMARK(BM_FitHandPose)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  registerPlans();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

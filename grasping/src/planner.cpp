#include "tipgrasp/grasping/planner.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <unordered_map>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::uint64_t tupleKey(const std::vector<int>& nodes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (int n : nodes) {
    h ^= static_cast<std::uint64_t>(n) + 0x9e3779b97f4a7c15ULL;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

const char* toString(PlannerObjective o) {
  return o == PlannerObjective::ReachabilityOnly ? "reachability_only" : "quality_and_reachability";
}

Json toJson(const PlannerOptions& o) {
  return Json{{"objective", toString(o.objective)},
              {"table_contact_clearance_m", o.table_contact_clearance},
              {"alpha", o.alpha},
              {"iterations_per_level", o.iterations_per_level},
              {"move_probability", o.move_probability},
              {"time_limit_s", o.time_limit},
              {"max_restarts", o.max_restarts},
              {"leaf_candidates", o.leaf_candidates},
              {"search_quality", toJson(o.search_quality)},
              {"torque_scale_from_object", o.torque_scale_from_object},
              {"least_squares",
               {{"max_iterations", o.least_squares.max_iterations},
                {"normal_weight_m", o.least_squares.normal_weight}}},
              {"validation", toJson(o.validation)}};
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Found:
      return "found";
    case PlanStatus::TimeLimitReached:
      return "time_limit_reached";
    case PlanStatus::RestartLimitReached:
      return "no_valid_grasp";
  }
  return "unknown";
}

GraspPlanner::GraspPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                           const ReachabilityHeuristic& heuristic)
    : hand_(&hand), heuristic_(&heuristic), validator_(hand, checker) {}

PlanResult GraspPlanner::plan(const ObjectModel& object, const Hfts& hfts, const PlannerOptions& options_in,
                              Rng& rng) const {
  const auto t0 = Clock::now();
  PlannerOptions o = options_in;
  if (o.torque_scale_from_object) {
    o.search_quality.torque_scale = 1.0 / object.maxRadius();
    o.validation.quality.torque_scale = 1.0 / object.maxRadius();
  }
  if (o.iterations_per_level < 1 || !(o.time_limit > 0) || o.max_restarts < 0)
    throw InvalidArgument(describeMismatch(
        "PlannerOptions", "iterations_per_level >= 1, time_limit > 0, max_restarts >= 0", toJson(o).dump()));
  const int f = hand_->numFingertips();
  const auto top = hfts.level(0);
  if (static_cast<int>(top.size()) < f)
    throw InvalidArgument(describeMismatch("HFTS of '" + object.name() + "'",
                                           "at least " + std::to_string(f) + " top-level nodes",
                                           std::to_string(top.size())));
  const auto& nodes = hfts.nodes();
  const GraspCodeOptions code_options = heuristic_->codeOptions();
  PlanResult result;
  PlanStatistics& st = result.stats;

  struct Eval {
    double gamma = -std::numeric_limits<double>::infinity();
    double q1 = 0, reach = 0;
    Eigen::VectorXd q;
    bool pruned = false;  ///< gamma is only an upper bound (Q1 not computed): it could not beat the threshold
    std::vector<Eigen::Matrix<double, 6, 1>> weakest;
  };
  std::vector<Contact> contacts(static_cast<std::size_t>(f));
  const auto table = o.validation.scene ? o.validation.scene->tableInObjectFrame() : std::nullopt;
  // Γ of a node tuple. Q1 is skipped when even its upper bound cannot lift Γ above `threshold` (the search
  // only accepts improvements, so this pruning never changes its course). The bound: the 12 axis directions,
  // and the weakest direction of the incumbent (most proposals move one or two fingertips, so the incumbent's
  // nearest facet still bounds the new hull tightly).
  auto evaluate = [&](const std::vector<int>& tuple, bool leaf, double threshold,
                      const std::vector<Eigen::Matrix<double, 6, 1>>& incumbent_weakest) {
    Eval e;
    for (int i = 0; i < f; ++i) {
      for (int j = 0; j < i; ++j)
        if (tuple[i] == tuple[j]) return e;  // two fingertips on one node
      const auto& nd = nodes[tuple[i]];
      contacts[i] =
          leaf ? Contact{object.surfacePoints().col(nd.medoid), object.surfaceNormals().col(nd.medoid)}
               : Contact{nd.p, nd.n};
      if (table && table->normal.dot(contacts[i].p) + table->d < o.table_contact_clearance) return e;
    }
    const bool quality = o.objective == PlannerObjective::QualityAndReachability;
    if (o.alpha != 0.0 || leaf || !quality) {
      const auto a = Clock::now();
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const auto& c : contacts) centroid += c.p / f;
      const auto est = heuristic_->evaluate(computeGraspCode(contacts, code_options),
                                            (centroid - object.centerOfMass()).norm());
      ++st.heuristic_evaluations;
      st.heuristic_time_s += seconds(a, Clock::now());
      e.reach = est.score;
      e.q = est.q;
    }
    if (!quality) {
      e.gamma = e.reach;
      return e;
    }
    const auto a = Clock::now();
    const auto W = contactWrenches(contacts, object.centerOfMass(), o.search_quality);
    double q1_bound = q1UpperBound(W);
    for (const auto& u : incumbent_weakest)
      q1_bound = std::min(q1_bound, std::max(0.0, (u.transpose() * W).maxCoeff()));
    const double bound = q1_bound + o.alpha * e.reach;
    if (bound <= threshold) {
      e.gamma = bound;
      e.pruned = true;
      ++st.q1_pruned;
    } else {
      const auto q = computeQ1(W);
      ++st.q1_evaluations;
      e.q1 = q.q1;
      e.weakest = q.weakest_directions;
      e.gamma = q.q1 + o.alpha * e.reach;
    }
    st.q1_time_s += seconds(a, Clock::now());
    return e;
  };
  constexpr double kNoThreshold = -std::numeric_limits<double>::infinity();

  // Restarts revisit the same upper-level tuples (level 0 has only 12 nodes): fully evaluated tuples are
  // remembered for the whole plan. Node indices are unique across levels, so a tuple's key names its level
  // too.
  std::unordered_map<std::uint64_t, Eval> memo;
  auto evaluateMemo = [&](const std::vector<int>& tuple, bool leaf, double threshold,
                          const std::vector<Eigen::Matrix<double, 6, 1>>& incumbent_weakest) {
    const auto key = tupleKey(tuple);
    if (const auto it = memo.find(key); it != memo.end()) return it->second;
    Eval e = evaluate(tuple, leaf, threshold, incumbent_weakest);
    if (!e.pruned) memo.emplace(key, e);
    return e;
  };

  auto time_left = [&] { return seconds(t0, Clock::now()) < o.time_limit; };
  while (true) {
    if (!time_left()) {
      result.status = PlanStatus::TimeLimitReached;
      break;
    }
    if (o.max_restarts > 0 && st.restarts >= o.max_restarts) {
      result.status = PlanStatus::RestartLimitReached;
      break;
    }
    ++st.restarts;
    // Level 0: distinct random top nodes.
    std::vector<int> tuple(static_cast<std::size_t>(f));
    std::vector<int> pool = top;
    for (int i = 0; i < f; ++i) {
      const auto k = rng.uniformIndex(pool.size());
      tuple[i] = pool[k];
      pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(k));
    }
    Eval best;
    std::unordered_map<std::uint64_t, std::pair<std::vector<int>, Eval>> last_level;
    for (int level = 0; level < hfts.numLevels(); ++level) {
      const bool leaf = level + 1 == hfts.numLevels();
      if (level > 0)
        for (int i = 0; i < f; ++i) {
          const auto& nd = nodes[tuple[i]];
          tuple[i] =
              nd.child_begin +
              static_cast<int>(rng.uniformIndex(static_cast<std::uint64_t>(nd.child_end - nd.child_begin)));
        }
      std::unordered_map<std::uint64_t, std::pair<std::vector<int>, Eval>> seen;
      best = evaluateMemo(tuple, leaf, kNoThreshold, {});
      seen.emplace(tupleKey(tuple), std::make_pair(tuple, best));
      for (int it = 0; it < o.iterations_per_level; ++it) {
        std::vector<int> proposal = tuple;
        bool moved = false;
        const int forced = static_cast<int>(rng.uniformIndex(static_cast<std::uint64_t>(f)));
        for (int i = 0; i < f; ++i) {
          if (i != forced && rng.uniform01() >= o.move_probability) continue;
          const auto& parent = nodes[nodes[tuple[i]].parent];
          const int count = parent.child_end - parent.child_begin;
          if (count < 2) continue;
          int pick =
              parent.child_begin + static_cast<int>(rng.uniformIndex(static_cast<std::uint64_t>(count - 1)));
          if (pick >= tuple[i]) ++pick;  // a sibling other than the current node
          proposal[i] = pick;
          moved = true;
        }
        if (!moved) continue;
        const auto key = tupleKey(proposal);
        auto it_seen = seen.find(key);
        const Eval e =
            it_seen != seen.end()
                ? it_seen->second.second
                : seen.emplace(key, std::make_pair(proposal,
                                                   evaluateMemo(proposal, leaf, best.gamma, best.weakest)))
                      .first->second.second;
        if (e.gamma > best.gamma) {
          best = e;
          tuple = proposal;
        }
      }
      if (leaf) last_level.swap(seen);
      if (level + 1 < hfts.numLevels() && !time_left()) break;
    }
    if (!std::isfinite(best.gamma) || last_level.empty()) continue;  // search stopped early or degenerate
    // The best few leaf tuples, best first.
    std::vector<std::pair<double, std::vector<int>>> candidates;
    for (const auto& [key, entry] : last_level)
      if (std::isfinite(entry.second.gamma) && entry.second.q.size() > 0)
        candidates.emplace_back(entry.second.gamma, entry.first);
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& x, const auto& y) { return x.first > y.first; });
    if (static_cast<int>(candidates.size()) > o.leaf_candidates)
      candidates.resize(static_cast<std::size_t>(std::max(1, o.leaf_candidates)));
    bool found = false;
    for (const auto& [gamma, leaves] : candidates) {
      const Eval& e = last_level.at(tupleKey(leaves)).second;
      for (int i = 0; i < f; ++i) {
        const auto& nd = nodes[leaves[i]];
        contacts[i] = Contact{object.surfacePoints().col(nd.medoid), object.surfaceNormals().col(nd.medoid)};
      }
      const auto a = Clock::now();
      const auto match = matchGraspCode(*hand_, e.q, computeGraspCode(contacts, code_options), code_options,
                                        o.least_squares);
      kinematics::HandData data(*hand_);
      const auto tips_H = kinematics::fingertipContacts(*hand_, match.q, data);
      const Pose X0 = fitHandPose(tips_H, contacts, o.least_squares.normal_weight);
      const auto fit = refineGrasp(*hand_, match.q, X0, contacts, o.least_squares);
      double e2_fit = 0, e2_heuristic = 0;
      for (int i = 0; i < f; ++i) e2_fit += (X0 * tips_H[i].p - contacts[i].p).squaredNorm();
      {
        const auto raw_H = kinematics::fingertipContacts(*hand_, e.q, data);
        const Pose Xr = fitHandPose(raw_H, contacts, o.least_squares.normal_weight);
        for (int i = 0; i < f; ++i) e2_heuristic += (Xr * raw_H[i].p - contacts[i].p).squaredNorm();
      }
      const auto b = Clock::now();
      st.post_optimization_time_s += seconds(a, b);
      const auto v = validator_.validate(object, fit.q, fit.X_OH, contacts, o.validation);
      st.validation_time_s += seconds(b, Clock::now());
      if (!v.valid()) {
        ++st.validation_failures[static_cast<int>(v.failure)];
        if (v.failure == ValidationFailure::ObjectPenetration) ++st.penetrating_links[v.deepest_link];
        if (v.failure == ValidationFailure::SceneCollision) ++st.scene_colliding_links[v.deepest_scene_link];
        continue;
      }
      result.status = PlanStatus::Found;
      result.contacts = contacts;
      result.q = fit.q;
      result.X_OH = fit.X_OH;
      result.fingertips_achieved = fit.fingertips_O;
      result.achieved_contacts = v.achieved_contacts;
      result.q1 = v.quality.q1;
      result.search_q1 = e.q1;
      result.reachability = e.reach;
      result.epsilon = fit.epsilon;
      result.epsilon_fit = std::sqrt(e2_fit);
      result.epsilon_heuristic = std::sqrt(e2_heuristic);
      found = true;
      break;
    }
    if (found) break;
  }
  result.time_s = seconds(t0, Clock::now());
  return result;
}

}  // namespace tipgrasp::grasping

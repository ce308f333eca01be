#include "tipgrasp/grasping/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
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

// Unit facet normals of earlier Q1 evaluations, the oldest overwritten first: each gives an exact upper
// bound max_i u·w_i on the Q1 of any wrench set W.
class BoundDirections {
 public:
  explicit BoundDirections(int capacity) : U_(6, std::max(0, capacity)) {}
  void add(const Eigen::Matrix<double, 6, 1>& u) {
    if (U_.cols() == 0) return;
    U_.col(next_) = u;
    next_ = (next_ + 1) % U_.cols();
    size_ = std::max(size_, next_ == 0 ? static_cast<Eigen::Index>(U_.cols()) : next_);
  }
  /// min over the pool of max_i u·w_i (infinity for an empty pool); `best` receives the minimizing u.
  double bound(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, Eigen::Matrix<double, 6, 1>& best) {
    if (size_ == 0) return std::numeric_limits<double>::infinity();
    projections_.noalias() = U_.leftCols(size_).transpose() * W;
    Eigen::Index k = 0;
    const double b = projections_.rowwise().maxCoeff().minCoeff(&k);
    best = U_.col(k);
    return b;
  }

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> U_;
  Eigen::Index next_ = 0, size_ = 0;
  Eigen::MatrixXd projections_;
};

}  // namespace

const char* toString(PlannerObjective o) {
  return o == PlannerObjective::ReachabilityOnly ? "reachability_only" : "quality_and_reachability";
}

Json toJson(const PlannerOptions& o) {
  const Json min_gamma = std::isfinite(o.min_candidate_gamma) ? Json(o.min_candidate_gamma) : Json();
  const Json abandon =
      std::isfinite(o.abandon_below_min_gamma_margin) ? Json(o.abandon_below_min_gamma_margin) : Json();
  return Json{{"objective", toString(o.objective)},
              {"table_contact_clearance_m", o.table_contact_clearance},
              {"alpha", o.alpha},
              {"iterations_per_level", o.iterations_per_level},
              {"move_probability", o.move_probability},
              {"time_limit_s", o.time_limit},
              {"max_restarts", o.max_restarts},
              {"leaf_candidates", o.leaf_candidates},
              {"candidate_assignments", o.candidate_assignments},
              {"screen_pad_normals", o.screen_pad_normals},
              {"min_candidate_gamma", min_gamma},
              {"max_restarts_below_min_gamma", o.max_restarts_below_min_gamma},
              {"abandon_below_min_gamma_margin", abandon},
              {"restart_memory_probability", o.restart_memory_probability},
              {"q1_bound_pool", o.q1_bound_pool},
              {"q1_bound_ray", o.q1_bound_ray},
              {"search_quality", toJson(o.search_quality)},
              {"torque_scale_from_object", o.torque_scale_from_object},
              {"skip_code_match_below_m", o.skip_code_match_below},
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
                              Rng& rng, RestartMemory* memory) const {
  const auto t0 = Clock::now();
  PlannerOptions o = options_in;
  if (o.torque_scale_from_object) {
    o.search_quality.torque_scale = 1.0 / object.maxRadius();
    o.validation.quality.torque_scale = 1.0 / object.maxRadius();
  }
  if (o.iterations_per_level < 1 || !(o.time_limit > 0) || o.max_restarts < 0 || o.q1_bound_pool < 0 ||
      std::isnan(o.min_candidate_gamma) || o.max_restarts_below_min_gamma < 0 ||
      !(o.abandon_below_min_gamma_margin >= 0.0) ||
      !(o.restart_memory_probability >= 0.0 && o.restart_memory_probability <= 1.0) ||
      !(o.skip_code_match_below >= 0.0))
    throw InvalidArgument(describeMismatch("PlannerOptions",
                                           "iterations_per_level >= 1, time_limit > 0, max_restarts >= 0, "
                                           "q1_bound_pool >= 0, min_candidate_gamma not NaN, "
                                           "max_restarts_below_min_gamma >= 0, "
                                           "abandon_below_min_gamma_margin >= 0, "
                                           "restart_memory_probability in [0, 1], "
                                           "skip_code_match_below >= 0",
                                           toJson(o).dump()));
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
    bool screened = false;  ///< passed screen_pad_normals (a tuple that failed it has gamma −∞)
    std::vector<Eigen::Matrix<double, 6, 1>> weakest;
  };
  std::vector<Contact> contacts(static_cast<std::size_t>(f));
  BoundDirections pool(o.q1_bound_pool);
  constexpr double kNoThreshold = -std::numeric_limits<double>::infinity();
  const auto table = o.validation.scene ? o.validation.scene->tableInObjectFrame() : std::nullopt;
  // Γ of a node tuple. Q1 is skipped when even its upper bound cannot lift Γ above `threshold` (the search
  // only accepts improvements, so this pruning never changes its course). The bound: the 12 axis directions,
  // the weakest directions of the incumbent (most proposals move one or two fingertips, so the incumbent's
  // nearest facets still bound the new hull tightly) and the pool of earlier weakest directions.
  // The heuristic on the fingertip contacts in `contacts`, timed and counted.
  auto reachabilityOfContacts = [&] {
    const auto a = Clock::now();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& c : contacts) centroid += c.p / f;
    auto est = heuristic_->evaluate(computeGraspCode(contacts, code_options),
                                    (centroid - object.centerOfMass()).norm());
    ++st.heuristic_evaluations;
    st.heuristic_time_s += seconds(a, Clock::now());
    return est;
  };
  // A fingertip's contact on HFTS node `node`: its medoid sample at the leaves, its mean above them.
  auto contactAt = [&](int node, bool leaf) {
    const auto& nd = nodes[static_cast<std::size_t>(node)];
    return leaf ? Contact{object.surfacePoints().col(nd.medoid), object.surfaceNormals().col(nd.medoid)}
                : Contact{nd.p, nd.n};
  };
  auto evaluate = [&](const std::vector<int>& tuple, bool leaf, double threshold,
                      const std::vector<Eigen::Matrix<double, 6, 1>>& incumbent_weakest) {
    Eval e;
    for (int i = 0; i < f; ++i) {
      for (int j = 0; j < i; ++j)
        if (tuple[i] == tuple[j]) return e;  // two fingertips on one node
      contacts[i] = contactAt(tuple[i], leaf);
      if (table && table->normal.dot(contacts[i].p) + table->d < o.table_contact_clearance) return e;
    }
    const bool quality = o.objective == PlannerObjective::QualityAndReachability;
    if (o.alpha != 0.0 || leaf || !quality) {
      auto est = reachabilityOfContacts();
      e.reach = est.score;
      e.q = std::move(est.q);
    }
    if (!quality) {
      e.gamma = e.reach;
      return e;
    }
    const auto a = Clock::now();
    const auto W = contactWrenches(contacts, object.centerOfMass(), o.search_quality);
    double q1_bound = q1UpperBound(W), best_direction_bound = std::numeric_limits<double>::infinity();
    Eigen::Matrix<double, 6, 1> best_direction = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& u : incumbent_weakest)
      if (const double b = (u.transpose() * W).maxCoeff(); b < best_direction_bound) {
        best_direction_bound = b;
        best_direction = u;
      }
    {
      Eigen::Matrix<double, 6, 1> u = Eigen::Matrix<double, 6, 1>::Zero();
      if (const double b = pool.bound(W, u); b < best_direction_bound) {
        best_direction_bound = b;
        best_direction = u;
      }
    }
    q1_bound = std::min(q1_bound, std::max(0.0, best_direction_bound));
    // Still not pruned: the facet that the ray along the best direction crosses (a few simplex pivots, ~1 µs
    // against ~75 µs for the hull, bench_planner BM_Q1RayBound) usually is, or is near, the nearest facet.
    if (o.q1_bound_ray && threshold > kNoThreshold && q1_bound + o.alpha * e.reach > threshold &&
        best_direction.squaredNorm() > 0) {
      const auto ray = q1UpperBoundAlong(W, best_direction);
      ++st.q1_bound_rays;
      if (ray.outside) {  // not force closure: Q1 = 0 exactly
        e.gamma = o.alpha * e.reach;
        st.q1_time_s += seconds(a, Clock::now());
        return e;
      }
      if (ray.bound < q1_bound) {
        q1_bound = ray.bound;
        pool.add(ray.direction);
      }
    }
    const double bound = q1_bound + o.alpha * e.reach;
    if (bound <= threshold) {
      e.gamma = bound;
      e.pruned = true;
      ++st.q1_pruned;
    } else {
      const auto q = computeQ1(W, o.search_quality.cone_edges);
      ++st.q1_evaluations;
      e.q1 = q.q1;
      e.weakest = q.weakest_directions;
      for (const auto& u : q.weakest_directions) pool.add(u);
      e.gamma = q.q1 + o.alpha * e.reach;
    }
    st.q1_time_s += seconds(a, Clock::now());
    return e;
  };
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

  // screen_pad_normals of `tuple` (its contacts: the nodes' means, or the medoids at the leaves) with
  // Θ_γ = e.q: true if it passes or is not screened. A failing tuple's Γ becomes −∞ in `e` and in the memo,
  // so it is never taken again in this plan.
  kinematics::HandData screen_data(*hand_);
  const double min_pad_cos = std::cos(o.validation.max_normal_angle);
  auto passesScreen = [&](const std::vector<int>& tuple, bool leaf, Eval& e) {
    if (!o.screen_pad_normals || e.screened || !std::isfinite(e.gamma) || e.q.size() == 0) return true;
    const auto a = Clock::now();
    for (int i = 0; i < f; ++i) contacts[i] = contactAt(tuple[i], leaf);
    const auto tips_H = kinematics::fingertipContacts(*hand_, e.q, screen_data);
    const Eigen::Matrix3d R_OH = fitHandPose(tips_H, contacts, o.least_squares.normal_weight).linear();
    bool passes = true;
    for (int i = 0; i < f && passes; ++i) passes = -(R_OH * tips_H[i].n).dot(contacts[i].n) >= min_pad_cos;
    ++st.screened;
    st.screen_time_s += seconds(a, Clock::now());
    if (passes) {
      e.screened = true;
    } else {
      ++st.screen_rejections;
      e.gamma = -std::numeric_limits<double>::infinity();
      e.pruned = false;
    }
    if (const auto it = memo.find(tupleKey(tuple)); it != memo.end()) it->second = e;
    return passes;
  };

  // `tuple`'s contacts in the fingertip assignment Γ ranks best (Q1 is the same in every one; e.gamma exact).
  // Above the leaves `tuple` is a climb's incumbent: a permutation must pass the screen like any incumbent,
  // and is remembered. A leaf candidate is screened afterwards, in its best assignment.
  auto adoptBestAssignment = [&](std::vector<int>& tuple, Eval& e, bool leaf) {
    const bool quality = o.objective == PlannerObjective::QualityAndReachability;
    if (f > 5 || (quality && o.alpha == 0.0) || !std::isfinite(e.gamma)) return;
    std::vector<int> perm = tuple;
    std::sort(perm.begin(), perm.end());
    const std::vector<int> searched = tuple;
    do {
      if (perm == searched) continue;
      for (int i = 0; i < f; ++i) contacts[i] = contactAt(perm[i], leaf);
      auto est = reachabilityOfContacts();
      const double g = quality ? e.q1 + o.alpha * est.score : est.score;
      if (!(g > e.gamma)) continue;
      Eval better = e;
      better.gamma = g;
      better.reach = est.score;
      better.q = std::move(est.q);
      better.screened = false;
      if (!leaf) {
        if (!passesScreen(perm, false, better)) continue;
        memo.insert_or_assign(tupleKey(perm), better);
      }
      e = std::move(better);
      tuple = perm;
    } while (std::next_permutation(perm.begin(), perm.end()));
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
    // Or where an earlier plan's successful restart started (a tuple of distinct level-0 nodes).
    if (memory && o.restart_memory_probability > 0.0)
      if (auto start = memory->draw(object.contentHash(), o.objective, rng);
          start && static_cast<int>(start->size()) == f && rng.uniform01() < o.restart_memory_probability &&
          std::all_of(start->begin(), start->end(),
                      [&](int n) { return std::find(top.begin(), top.end(), n) != top.end(); }))
        tuple = *start;
    std::vector<int> top_tuple;  // after the level-0 climb
    Eval best;
    bool abandoned = false;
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
      passesScreen(tuple, leaf, best);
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
        Eval& e = it_seen != seen.end()
                      ? it_seen->second.second
                      : seen.emplace(key, std::make_pair(proposal, evaluateMemo(proposal, leaf, best.gamma,
                                                                                best.weakest)))
                            .first->second.second;
        if (e.gamma > best.gamma && passesScreen(proposal, leaf, e)) {
          best = e;
          tuple = proposal;
        }
      }
      if (leaf) last_level.swap(seen);
      if (level == 0) top_tuple = tuple;
      // Abandoned only if no assignment of its contacts lifts it (the leaves' candidates get theirs).
      const auto hopeless = [&] {
        return std::isfinite(best.gamma) &&
               best.gamma < o.min_candidate_gamma - o.abandon_below_min_gamma_margin;
      };
      if (!leaf && level > 0 && hopeless()) {
        if (o.candidate_assignments) adoptBestAssignment(tuple, best, false);
        if (hopeless()) {
          abandoned = true;
          break;
        }
      }
      if (level + 1 < hfts.numLevels() && !time_left()) break;
    }
    if (abandoned) {
      ++st.restarts_abandoned;
      if (++st.restarts_below_min_gamma >= o.max_restarts_below_min_gamma &&
          o.max_restarts_below_min_gamma > 0) {
        result.status = PlanStatus::RestartLimitReached;
        break;
      }
      continue;
    }
    if (!std::isfinite(best.gamma) || last_level.empty()) continue;  // search stopped early or degenerate
    // The best few leaf tuples by Γ, best first (ties by key). A pruned tuple carries an upper bound of its
    // Γ: while one ranks among the best few it is evaluated exactly, so the ranking (and the grasp) does not
    // depend on how tight the bounds were.
    std::vector<std::pair<double, std::uint64_t>> candidates;
    for (const auto& [key, entry] : last_level)
      if (std::isfinite(entry.second.gamma) && entry.second.q.size() > 0)
        candidates.emplace_back(entry.second.gamma, key);
    const auto by_gamma = [](const auto& x, const auto& y) {
      return x.first > y.first || (x.first == y.first && x.second < y.second);
    };
    const auto wanted = std::min(candidates.size(), static_cast<std::size_t>(std::max(1, o.leaf_candidates)));
    for (bool exact = false; !exact;) {
      std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(wanted),
                        candidates.end(), by_gamma);
      exact = true;
      for (std::size_t i = 0; i < wanted && exact; ++i) {
        auto& [leaves, eval] = last_level.at(candidates[i].second);
        if (!eval.pruned) continue;
        eval = evaluateMemo(leaves, true, kNoThreshold, {});
        candidates[i].first = std::isfinite(eval.gamma) ? eval.gamma : -std::numeric_limits<double>::max();
        exact = false;
      }
    }
    candidates.resize(wanted);
    bool found = false, any_above = false;
    for (const auto& [gamma, key] : candidates) {
      auto [leaves, e] = last_level.at(key);
      if (o.candidate_assignments) adoptBestAssignment(leaves, e, true);
      if (e.gamma < o.min_candidate_gamma) continue;
      any_above = true;
      if (!passesScreen(leaves, true, e)) continue;
      for (int i = 0; i < f; ++i) contacts[i] = contactAt(leaves[i], true);
      const auto a = Clock::now();
      // Θ_γ at its closed-form pose (its ε is the heuristic's error), then the code match unless that is
      // already within skip_code_match_below, then the refinement.
      kinematics::HandData data(*hand_);
      // The closed-form pose of the hand at q on the contacts, and its ε².
      const auto closedFormPose = [&](const Eigen::VectorXd& q) {
        const auto tips_H = kinematics::fingertipContacts(*hand_, q, data);
        const Pose X = fitHandPose(tips_H, contacts, o.least_squares.normal_weight);
        double e2 = 0;
        for (int i = 0; i < f; ++i) e2 += (X * tips_H[i].p - contacts[i].p).squaredNorm();
        return std::make_pair(X, e2);
      };
      const auto [X_raw, e2_heuristic] = closedFormPose(e.q);
      double e2_fit = e2_heuristic;
      Eigen::VectorXd q0 = e.q;
      Pose X0 = X_raw;
      ++st.refinements;
      if (!(std::sqrt(e2_heuristic) < o.skip_code_match_below)) {
        ++st.code_matches;
        q0 = matchGraspCode(*hand_, e.q, computeGraspCode(contacts, code_options), code_options,
                            o.least_squares)
                 .q;
        std::tie(X0, e2_fit) = closedFormPose(q0);
      }
      const auto fit = refineGrasp(*hand_, q0, X0, contacts, o.least_squares);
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
      if (memory) memory->recordSuccess(object.contentHash(), o.objective, top_tuple);
      break;
    }
    if (found) break;
    if (!any_above && ++st.restarts_below_min_gamma >= o.max_restarts_below_min_gamma &&
        o.max_restarts_below_min_gamma > 0) {
      result.status = PlanStatus::RestartLimitReached;
      break;
    }
  }
  result.time_s = seconds(t0, Clock::now());
  return result;
}

}  // namespace tipgrasp::grasping

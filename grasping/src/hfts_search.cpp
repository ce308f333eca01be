#include "detail/hfts_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"

namespace tipgrasp::grasping::detail {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

constexpr double kNoThreshold = -std::numeric_limits<double>::infinity();

std::uint64_t tupleKey(const std::vector<int>& nodes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (int n : nodes) {
    h ^= static_cast<std::uint64_t>(n) + 0x9e3779b97f4a7c15ULL;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

BoundDirections::BoundDirections(int capacity) : U_(6, std::max(0, capacity)) {}

void BoundDirections::add(const Wrench& u) {
  if (U_.cols() == 0) return;
  U_.col(next_) = u;
  next_ = (next_ + 1) % U_.cols();
  size_ = std::max(size_, next_ == 0 ? static_cast<Eigen::Index>(U_.cols()) : next_);
}

double BoundDirections::bound(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, Wrench& best) {
  if (size_ == 0) return std::numeric_limits<double>::infinity();
  projections_.noalias() = U_.leftCols(size_).transpose() * W;
  Eigen::Index k = 0;
  const double b = projections_.rowwise().maxCoeff().minCoeff(&k);
  best = U_.col(k);
  return b;
}

HftsSearch::HftsSearch(const kinematics::HandModel& hand, const ReachabilityHeuristic& heuristic,
                       const GraspValidator& validator, const ObjectModel& object, const Hfts& hfts,
                       const PlannerOptions& options, Rng& rng, RestartMemory* memory)
    : hand_(hand),
      heuristic_(heuristic),
      validator_(validator),
      object_(object),
      hfts_(hfts),
      o_(options),
      rng_(rng),
      memory_(memory),
      f_(hand.numFingertips()),
      quality_(options.search.objective == PlannerObjective::QualityAndReachability),
      code_options_(heuristic.codeOptions()),
      table_(options.scene.obstacles ? options.scene.obstacles->tableInObjectFrame() : std::nullopt),
      min_pad_cos_(std::cos(options.validation.max_normal_angle)),
      t0_(Clock::now()),
      contacts_(static_cast<std::size_t>(f_)),
      pool_(options.q1_bounds.pool),
      screen_data_(hand) {
  if (object.numInferredSamples() == 0 || !(options.search.inferred_contact_penalty > 0.0)) return;
  // Inferred samples per node from prefix sums over the point order (a node's points are a contiguous range).
  const auto& order = hfts.pointOrder();
  std::vector<int> inferred_before(order.size() + 1, 0);
  for (std::size_t i = 0; i < order.size(); ++i)
    inferred_before[i + 1] = inferred_before[i] + !object.surfaceSampleObserved(order[i]);
  for (const auto& node : hfts.nodes()) {
    const int count = node.point_end - node.point_begin;
    node_inferred_share_.push_back(
        count > 0 ? static_cast<double>(inferred_before[static_cast<std::size_t>(node.point_end)] -
                                        inferred_before[static_cast<std::size_t>(node.point_begin)]) /
                        count
                  : 0.0);
  }
}

bool HftsSearch::timeLeft() const {
  return seconds(t0_, Clock::now()) < o_.termination.time_limit;
}

void HftsSearch::run(PlanResult& result) {
  st_ = &result.stats;
  while (checkLimits(result) == Outcome::Searching)
    if (searchOnce(result) != Outcome::Searching) break;
}

HftsSearch::Outcome HftsSearch::checkLimits(PlanResult& result) const {
  if (!timeLeft()) {
    result.status = PlanStatus::TimeLimitReached;
    return Outcome::Stop;
  }
  if (o_.termination.max_restarts > 0 && st_->restarts >= o_.termination.max_restarts) {
    result.status = PlanStatus::RestartLimitReached;
    return Outcome::Stop;
  }
  return Outcome::Searching;
}

// One restart: climb every level from a start tuple, then turn the best leaf candidates into hands.
HftsSearch::Outcome HftsSearch::searchOnce(PlanResult& result) {
  ++st_->restarts;
  Restart r = climbAllLevels(startTuple());
  if (r.abandoned) {
    ++st_->restarts_abandoned;
    return countRestartBelowMinGamma(result);
  }
  if (!std::isfinite(r.best.gamma) || r.leaves.empty()) return Outcome::Searching;  // stopped early
  bool any_above = false;
  for (const auto key : rankLeafCandidates(r.leaves)) {
    auto [leaves, e] = r.leaves.at(key);
    if (o_.search.candidate_assignments) assignFingertips(leaves, e, true);
    if (e.gamma < o_.search.min_candidate_gamma) continue;
    any_above = true;
    if (!passesScreen(leaves, true, e)) continue;
    if (realizeHand(leaves, e, result)) {
      if (memory_) memory_->recordSuccess(object_.contentHash(), o_.search.objective, r.top_tuple);
      return Outcome::Found;
    }
  }
  return any_above ? Outcome::Searching : countRestartBelowMinGamma(result);
}

HftsSearch::Outcome HftsSearch::countRestartBelowMinGamma(PlanResult& result) {
  if (++st_->restarts_below_min_gamma >= o_.termination.max_restarts_below_min_gamma &&
      o_.termination.max_restarts_below_min_gamma > 0) {
    result.status = PlanStatus::RestartLimitReached;
    return Outcome::Stop;
  }
  return Outcome::Searching;
}

// Level 0: distinct random top nodes, or (with a restart memory) where an earlier plan's successful restart
// started.
std::vector<int> HftsSearch::startTuple() {
  const auto top = hfts_.level(0);
  std::vector<int> tuple(static_cast<std::size_t>(f_));
  std::vector<int> pool = top;
  for (int i = 0; i < f_; ++i) {
    const auto k = rng_.uniformIndex(pool.size());
    tuple[i] = pool[k];
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(k));
  }
  if (memory_ && o_.search.restart_memory_probability > 0.0)
    if (auto start = memory_->draw(object_.contentHash(), o_.search.objective, rng_);
        start && static_cast<int>(start->size()) == f_ &&
        rng_.uniform01() < o_.search.restart_memory_probability &&
        std::all_of(start->begin(), start->end(),
                    [&](int n) { return std::find(top.begin(), top.end(), n) != top.end(); }))
      tuple = *start;
  return tuple;
}

HftsSearch::Restart HftsSearch::climbAllLevels(std::vector<int> tuple) {
  const auto& nodes = hfts_.nodes();
  Restart r;
  for (int level = 0; level < hfts_.numLevels(); ++level) {
    const bool leaf = level + 1 == hfts_.numLevels();
    if (level > 0)  // descend: each fingertip to a random child of its node
      for (int i = 0; i < f_; ++i) {
        const auto& nd = nodes[tuple[i]];
        tuple[i] =
            nd.child_begin +
            static_cast<int>(rng_.uniformIndex(static_cast<std::uint64_t>(nd.child_end - nd.child_begin)));
      }
    TupleTable seen;
    climbLevel(level, tuple, r.best, seen);
    if (leaf) r.leaves.swap(seen);
    if (level == 0) r.top_tuple = tuple;
    // Abandoned only if no assignment of its contacts lifts it (the leaves' candidates get theirs).
    if (!leaf && level > 0 && hopeless(r.best)) {
      if (o_.search.candidate_assignments) assignFingertips(tuple, r.best, false);
      if (hopeless(r.best)) {
        r.abandoned = true;
        return r;
      }
    }
    if (level + 1 < hfts_.numLevels() && !timeLeft()) break;
  }
  return r;
}

// Stochastic hill climbing on one level: proposals move fingertips to sibling nodes; an improvement that
// passes the screen becomes the incumbent.
void HftsSearch::climbLevel(int level, std::vector<int>& tuple, TupleEvaluation& best, TupleTable& seen) {
  const bool leaf = level + 1 == hfts_.numLevels();
  best = evaluateRemembered(tuple, leaf, kNoThreshold, {});
  passesScreen(tuple, leaf, best);
  seen.emplace(tupleKey(tuple), std::make_pair(tuple, best));
  for (int it = 0; it < o_.search.iterations_per_level; ++it) {
    bool moved = false;
    std::vector<int> proposal = propose(tuple, moved);
    if (!moved) continue;
    const auto key = tupleKey(proposal);
    auto it_seen = seen.find(key);
    TupleEvaluation& e =
        it_seen != seen.end()
            ? it_seen->second.second
            : seen.emplace(key, std::make_pair(proposal,
                                               evaluateRemembered(proposal, leaf, best.gamma, best.weakest)))
                  .first->second.second;
    if (e.gamma > best.gamma && passesScreen(proposal, leaf, e)) {
      best = e;
      tuple = proposal;
    }
  }
}

// One fingertip chosen at random always moves, each other one with move_probability, to a random sibling.
std::vector<int> HftsSearch::propose(const std::vector<int>& tuple, bool& moved) {
  const auto& nodes = hfts_.nodes();
  std::vector<int> proposal = tuple;
  const int forced = static_cast<int>(rng_.uniformIndex(static_cast<std::uint64_t>(f_)));
  for (int i = 0; i < f_; ++i) {
    if (i != forced && rng_.uniform01() >= o_.search.move_probability) continue;
    const auto& parent = nodes[nodes[tuple[i]].parent];
    const int count = parent.child_end - parent.child_begin;
    if (count < 2) continue;
    int pick =
        parent.child_begin + static_cast<int>(rng_.uniformIndex(static_cast<std::uint64_t>(count - 1)));
    if (pick >= tuple[i]) ++pick;  // a sibling other than the current node
    proposal[i] = pick;
    moved = true;
  }
  return proposal;
}

bool HftsSearch::hopeless(const TupleEvaluation& e) const {
  return std::isfinite(e.gamma) &&
         e.gamma < o_.search.min_candidate_gamma - o_.search.abandon_below_min_gamma_margin;
}

// A fingertip's contact on HFTS node `node`: its medoid sample at the leaves, its mean above them.
Contact HftsSearch::contactAt(int node, bool leaf) const {
  const auto& nd = hfts_.nodes()[static_cast<std::size_t>(node)];
  return leaf ? Contact{object_.surfacePoints().col(nd.medoid), object_.surfaceNormals().col(nd.medoid)}
              : Contact{nd.p, nd.n};
}

// Γ's penalty for `tuple`'s contacts on inferred surface: the medoid sample's flag at the leaves, the node's
// inferred share above them, times SearchOptions::inferred_contact_penalty.
double HftsSearch::inferredPenalty(const std::vector<int>& tuple, bool leaf) const {
  if (node_inferred_share_.empty()) return 0.0;
  double inferred = 0.0;
  for (const int node : tuple)
    inferred += leaf ? !object_.surfaceSampleObserved(hfts_.nodes()[static_cast<std::size_t>(node)].medoid)
                     : node_inferred_share_[static_cast<std::size_t>(node)];
  return o_.search.inferred_contact_penalty * inferred;
}

// The heuristic on the fingertip contacts in contacts_, timed and counted.
ReachabilityEstimate HftsSearch::reachabilityOfContacts() {
  const auto a = Clock::now();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : contacts_) centroid += c.p / f_;
  auto est = heuristic_.evaluate(computeGraspCode(contacts_, code_options_),
                                 (centroid - object_.centerOfMass()).norm());
  ++st_->heuristic_evaluations;
  st_->heuristic_time_s += seconds(a, Clock::now());
  return est;
}

// Γ of a node tuple: −∞ for two fingertips on one node or a contact too near the table.
TupleEvaluation HftsSearch::evaluateContactTuple(const std::vector<int>& tuple, bool leaf, double threshold,
                                                 const std::vector<Wrench>& incumbent_weakest) {
  TupleEvaluation e;
  for (int i = 0; i < f_; ++i) {
    for (int j = 0; j < i; ++j)
      if (tuple[i] == tuple[j]) return e;
    contacts_[i] = contactAt(tuple[i], leaf);
    if (table_ && table_->normal.dot(contacts_[i].p) + table_->d < o_.scene.table_contact_clearance) return e;
  }
  e.inferred_penalty = inferredPenalty(tuple, leaf);
  if (o_.search.alpha != 0.0 || leaf || !quality_) {
    auto est = reachabilityOfContacts();
    e.reach = est.score;
    e.q = std::move(est.q);
  }
  if (!quality_) {
    e.gamma = e.reach - e.inferred_penalty;
    return e;
  }
  evaluateQuality(e, threshold, incumbent_weakest);
  return e;
}

// Q1 of contacts_ into e (with Γ = Q1 + α R). Q1 is skipped when even its upper bound cannot lift Γ above
// `threshold` (the search only accepts improvements, so this never changes its course). The bound: the 12
// axis directions, the incumbent's weakest directions, the pool of earlier ones, and the facet that the ray
// along the best of them crosses.
void HftsSearch::evaluateQuality(TupleEvaluation& e, double threshold,
                                 const std::vector<Wrench>& incumbent_weakest) {
  const auto a = Clock::now();
  const double rest = o_.search.alpha * e.reach - e.inferred_penalty;  // Γ − Q1
  const auto W = contactWrenches(contacts_, object_.centerOfMass(), o_.search.quality);
  double q1_bound = q1UpperBound(W), best_direction_bound = std::numeric_limits<double>::infinity();
  Wrench best_direction = Wrench::Zero();
  for (const auto& u : incumbent_weakest)
    if (const double b = (u.transpose() * W).maxCoeff(); b < best_direction_bound) {
      best_direction_bound = b;
      best_direction = u;
    }
  {
    Wrench u = Wrench::Zero();
    if (const double b = pool_.bound(W, u); b < best_direction_bound) {
      best_direction_bound = b;
      best_direction = u;
    }
  }
  q1_bound = std::min(q1_bound, std::max(0.0, best_direction_bound));
  if (o_.q1_bounds.ray && threshold > kNoThreshold && q1_bound + rest > threshold &&
      best_direction.squaredNorm() > 0) {
    const auto ray = q1UpperBoundAlong(W, best_direction);
    ++st_->q1_bound_rays;
    if (ray.outside) {  // not force closure: Q1 = 0 exactly
      e.gamma = rest;
      st_->q1_time_s += seconds(a, Clock::now());
      return;
    }
    if (ray.bound < q1_bound) {
      q1_bound = ray.bound;
      pool_.add(ray.direction);
    }
  }
  const double bound = q1_bound + rest;
  if (bound <= threshold) {
    e.gamma = bound;
    e.pruned = true;
    ++st_->q1_pruned;
  } else {
    const auto q = computeQ1(W, o_.search.quality.cone_edges);
    ++st_->q1_evaluations;
    e.q1 = q.q1;
    e.weakest = q.weakest_directions;
    for (const auto& u : q.weakest_directions) pool_.add(u);
    e.gamma = q.q1 + rest;
  }
  st_->q1_time_s += seconds(a, Clock::now());
}

TupleEvaluation HftsSearch::evaluateRemembered(const std::vector<int>& tuple, bool leaf, double threshold,
                                               const std::vector<Wrench>& incumbent_weakest) {
  const auto key = tupleKey(tuple);
  if (const auto it = memo_.find(key); it != memo_.end()) return it->second;
  TupleEvaluation e = evaluateContactTuple(tuple, leaf, threshold, incumbent_weakest);
  if (!e.pruned) memo_.emplace(key, e);
  return e;
}

// The screen of `tuple` with Θ_γ = e.q at its closed-form pose: every pad within the validation's angle
// (search.screen_pad_normals) and, with an arm, the hand pose within the arm's reach (an IK solution). True
// if it passes or is not screened. A failing tuple's Γ becomes −∞ in `e` and in the memo, so it is never
// taken again in this plan.
bool HftsSearch::passesScreen(const std::vector<int>& tuple, bool leaf, TupleEvaluation& e) {
  const bool pads = o_.search.screen_pad_normals, arm = static_cast<bool>(o_.scene.arm);
  if ((!pads && !arm) || e.screened || !std::isfinite(e.gamma) || e.q.size() == 0) return true;
  const auto a = Clock::now();
  for (int i = 0; i < f_; ++i) contacts_[i] = contactAt(tuple[i], leaf);
  const auto tips_H = kinematics::fingertipContacts(hand_, e.q, screen_data_);
  const Pose X_OH = fitHandPose(tips_H, contacts_, o_.post_optimization.least_squares.normal_weight);
  bool passes = true;
  for (int i = 0; i < f_ && passes && pads; ++i)
    passes = -(X_OH.linear() * tips_H[i].n).dot(contacts_[i].n) >= min_pad_cos_;
  if (passes && arm && !o_.scene.arm->reachable(o_.scene.X_WO, X_OH).solved()) {
    passes = false;
    ++st_->screen_arm_rejections;
  }
  ++st_->screened;
  st_->screen_time_s += seconds(a, Clock::now());
  if (passes) {
    e.screened = true;
  } else {
    ++st_->screen_rejections;
    e.gamma = -std::numeric_limits<double>::infinity();
    e.pruned = false;
  }
  if (const auto it = memo_.find(tupleKey(tuple)); it != memo_.end()) it->second = e;
  return passes;
}

// `tuple`'s contacts in the fingertip assignment Γ ranks best (Q1 is the same in every one; e.gamma exact).
// Above the leaves `tuple` is a climb's incumbent: a permutation must pass the screen like any incumbent,
// and is remembered. A leaf candidate is screened afterwards, in its best assignment.
void HftsSearch::assignFingertips(std::vector<int>& tuple, TupleEvaluation& e, bool leaf) {
  if (f_ > 5 || (quality_ && o_.search.alpha == 0.0) || !std::isfinite(e.gamma)) return;
  std::vector<int> perm = tuple;
  std::sort(perm.begin(), perm.end());
  const std::vector<int> searched = tuple;
  do {
    if (perm == searched) continue;
    for (int i = 0; i < f_; ++i) contacts_[i] = contactAt(perm[i], leaf);
    auto est = reachabilityOfContacts();
    const double g = (quality_ ? e.q1 + o_.search.alpha * est.score : est.score) - e.inferred_penalty;
    if (!(g > e.gamma)) continue;
    TupleEvaluation better = e;
    better.gamma = g;
    better.reach = est.score;
    better.q = std::move(est.q);
    better.screened = false;
    if (!leaf) {
      if (!passesScreen(perm, false, better)) continue;
      memo_.insert_or_assign(tupleKey(perm), better);
    }
    e = std::move(better);
    tuple = perm;
  } while (std::next_permutation(perm.begin(), perm.end()));
}

// The best leaf_candidates leaf tuples by Γ, best first (ties by key). A pruned tuple carries an upper bound
// of its Γ: while one ranks among the best it is evaluated exactly, so the ranking (and the grasp) does not
// depend on how tight the bounds were.
std::vector<std::uint64_t> HftsSearch::rankLeafCandidates(TupleTable& leaves) {
  std::vector<std::pair<double, std::uint64_t>> candidates;
  for (const auto& [key, entry] : leaves)
    if (std::isfinite(entry.second.gamma) && entry.second.q.size() > 0)
      candidates.emplace_back(entry.second.gamma, key);
  const auto by_gamma = [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  };
  const auto wanted =
      std::min(candidates.size(), static_cast<std::size_t>(std::max(1, o_.search.leaf_candidates)));
  for (bool exact = false; !exact;) {
    std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(wanted),
                      candidates.end(), by_gamma);
    exact = true;
    for (std::size_t i = 0; i < wanted && exact; ++i) {
      auto& [tuple, eval] = leaves.at(candidates[i].second);
      if (!eval.pruned) continue;
      eval = evaluateRemembered(tuple, true, kNoThreshold, {});
      candidates[i].first = std::isfinite(eval.gamma) ? eval.gamma : -std::numeric_limits<double>::max();
      exact = false;
    }
  }
  std::vector<std::uint64_t> keys;
  for (std::size_t i = 0; i < wanted; ++i) keys.push_back(candidates[i].second);
  return keys;
}

// The closed-form pose of the hand at q on contacts_, and its ε² (m²).
std::pair<Pose, double> HftsSearch::closedFormPose(const Eigen::VectorXd& q,
                                                   kinematics::HandData& data) const {
  const auto tips_H = kinematics::fingertipContacts(hand_, q, data);
  const Pose X = fitHandPose(tips_H, contacts_, o_.post_optimization.least_squares.normal_weight);
  double e2 = 0;
  for (int i = 0; i < f_; ++i) e2 += (X * tips_H[i].p - contacts_[i].p).squaredNorm();
  return {X, e2};
}

// A leaf candidate's hand: Θ_γ at its closed-form pose (its ε is the heuristic's error), then the code match
// unless that is already within skip_code_match_below, then the joint-and-pose refinement, then the
// validation. Fills `result` and returns true if the hand is valid.
bool HftsSearch::realizeHand(const std::vector<int>& leaves, const TupleEvaluation& e, PlanResult& result) {
  for (int i = 0; i < f_; ++i) contacts_[i] = contactAt(leaves[i], true);
  const auto a = Clock::now();
  kinematics::HandData data(hand_);
  const auto [X_raw, e2_heuristic] = closedFormPose(e.q, data);
  double e2_fit = e2_heuristic;
  Eigen::VectorXd q0 = e.q;
  Pose X0 = X_raw;
  ++st_->refinements;
  if (!(std::sqrt(e2_heuristic) < o_.post_optimization.skip_code_match_below)) {
    ++st_->code_matches;
    q0 = matchGraspCode(hand_, e.q, computeGraspCode(contacts_, code_options_), code_options_,
                        o_.post_optimization.least_squares)
             .q;
    std::tie(X0, e2_fit) = closedFormPose(q0, data);
  }
  const auto fit = refineGrasp(hand_, q0, X0, contacts_, o_.post_optimization.least_squares);
  const auto b = Clock::now();
  st_->post_optimization_time_s += seconds(a, b);
  if (!armReaches(fit.X_OH)) return false;
  const auto c = Clock::now();
  const auto v =
      validator_.validate(object_, fit.q, fit.X_OH, contacts_, o_.validation, o_.scene.obstacles.get());
  st_->validation_time_s += seconds(c, Clock::now());
  if (!v.valid()) {
    ++st_->validation_failures[static_cast<int>(v.failure)];
    if (v.failure == ValidationFailure::ObjectPenetration) ++st_->penetrating_links[v.deepest_link];
    if (v.failure == ValidationFailure::SceneCollision) ++st_->scene_colliding_links[v.deepest_scene_link];
    return false;
  }
  if (!armExecutes(fit.q, fit.X_OH, result)) return false;
  result.status = PlanStatus::Found;
  result.contacts = contacts_;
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
  return true;
}

// The cheap arm test before validation: an IK solution at the hand pose (true without an arm).
bool HftsSearch::armReaches(const Pose& X_OH) {
  if (!o_.scene.arm) return true;
  const auto a = Clock::now();
  const bool reached = o_.scene.arm->reachable(o_.scene.X_WO, X_OH).solved();
  st_->arm_time_s += seconds(a, Clock::now());
  if (!reached) ++st_->arm_failures[static_cast<int>(ArmCheckFailure::GraspUnreachable)];
  return reached;
}

// The whole arm test after validation: approach, lift, collisions (true without an arm; result.arm set),
// then with SceneOptions::motion the pick-and-place motion (result.motion set).
bool HftsSearch::armExecutes(const Eigen::VectorXd& q, const Pose& X_OH, PlanResult& result) {
  if (!o_.scene.arm) return true;
  const auto a = Clock::now();
  // The hand approaches pre-shaped (the motion's approach), its fingertips backed off from the contacts.
  auto check = o_.scene.arm->check(
      object_, o_.scene.X_WO, q, X_OH, o_.scene.obstacles.get(), o_.validation,
      approachPreshape(hand_, object_, q, X_OH, contacts_, o_.scene.motion.value_or(MotionOptions{})));
  st_->arm_time_s += seconds(a, Clock::now());
  if (!check.executable()) {
    ++st_->arm_failures[static_cast<int>(check.failure)];
    return false;
  }
  if (o_.scene.motion) {
    const auto b = Clock::now();
    Rng vias(rng_.nextSeed());
    auto motion = planPickAndPlace(*o_.scene.arm, object_, o_.scene.X_WO, q, X_OH, contacts_, check,
                                   o_.scene.obstacles.get(), o_.validation, *o_.scene.motion, vias);
    st_->motion_time_s += seconds(b, Clock::now());
    if (!motion.planned()) {
      ++st_->motion_failures[static_cast<int>(motion.status)];
      return false;
    }
    result.motion = std::move(motion);
  }
  result.arm = std::move(check);
  return true;
}

}  // namespace tipgrasp::grasping::detail

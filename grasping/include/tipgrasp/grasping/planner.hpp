#pragma once
/// The HFTS fingertip grasp planner: maximize Γ(γ) = Q(γ) + α R(γ) over the object's HFTS by stochastic hill
/// climbing per level, then turn the contacts into a hand (code match, pose fit, joint refinement) and
/// validate; re-plan on failure until a grasp is found or a limit is hit (paper Sec. III-A, prior work [14]).

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/grasp_validation.hpp"
#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/reachability_heuristic.hpp"
#include "tipgrasp/grasping/restart_memory.hpp"

namespace tipgrasp::grasping {

/// What the search maximizes.
enum class PlannerObjective {
  /// Γ = Q1 + α R (paper Eq. 4).
  QualityAndReachability,
  /// Γ = R alone, Q1 never computed while searching (paper Sec. III-D, for R*: its posterior already encodes
  /// the quality of past successful grasps). The validation still requires force closure at the achieved
  /// contacts.
  ReachabilityOnly,
};
const char* toString(PlannerObjective o);

struct PlannerOptions {
  PlannerObjective objective = PlannerObjective::QualityAndReachability;
  /// α: weight of the reachability score R against Q1 in Γ = Q + αR. 0 plans on quality alone. With the
  /// kd-tree heuristic (R = −code distance, position weight 10/m) α = 3 makes a 1 cm fingertip-distance
  /// mismatch cost 0.3 of Q1 (Q1 with λ = 1/r_max is ~0.1–0.5 for good grasps). Measured on the six paper
  /// objects (bench_planner): α = 3 re-plans least; α = 0.3–1 gives ~10–30% higher Q1 but up to 2x the plan
  /// time.
  double alpha = 3.0;
  /// Hill-climbing proposals per HFTS level (reference: 40).
  int iterations_per_level = 40;
  /// Probability that a proposal moves a given finger to a random sibling (at least one always moves).
  double move_probability = 0.5;
  /// Wall-clock budget for one plan, seconds. Limits are checked between restarts and levels.
  double time_limit = 1.0;
  /// Largest number of restarts (searches from the top level); 0 = limited by time only.
  int max_restarts = 0;
  /// After a search, the best this-many distinct leaf tuples (by Γ) are turned into hands and validated in
  /// turn before restarting: a failed validation (mostly a link hitting the object) is far cheaper to retry
  /// there.
  int leaf_candidates = 4;
  /// Each leaf candidate's contacts go to the fingertips in the assignment that Γ ranks best, of all f!
  /// (f ≤ 5; the searched order is kept for more fingertips, and when α = 0 under Q + αR). The search moves
  /// one fingertip at a time to a sibling node, so it never swaps two fingertips' contacts; Q1 does not
  /// depend on the assignment, but reachability (R, R*, the kd-tree's code distance) does. Costs f! − 1
  /// heuristic queries per candidate (5 for three fingertips). Measured (bench_planner, 100 plans per case,
  /// the balanced run's memory after R*'s adaptation, off/on alternated twice in one run,
  /// bench/results/2026-12-16-assignments), restarts per plan off → on:
  /// - R: rivella 3.13 → 2.26, box 3.66 → 2.18, jug 8.22 → 6.04, key 3.43 → 2.69 (failed validations
  ///   −25 to −50%), pen and ball unchanged; plan time 0.65–0.88x on those four, Q1 within ±3%.
  /// - kd-tree (α = 3): jug 12.9 → 9.8, key 3.2 → 2.9, the others within 8%; R*: rivella 3.94 → 3.23,
  ///   jug 5.29 → 4.27, box 6.2 → 5.7, key 9.3 → 9.0.
  bool candidate_assignments = true;
  /// A tuple only becomes the climb's incumbent, at any level, if the heuristic's Θ_γ for it, at the
  /// closed-form hand pose on its contacts (fitHandPose; the nodes' mean points and normals above the
  /// leaves), presents every pad within validation.max_normal_angle of its contact's inward normal; the leaf
  /// candidates are screened the same way before their post-optimization. Costs FK and a 3×3 SVD per
  /// screened tuple (~2 µs; only would-be incumbents are screened). The grasp code holds only pairwise normal
  /// differences, so a Θ_γ that matches the code can face its pads away from the contacts; the
  /// post-optimization then drags the hand centimetres to align them, into the object or into itself
  /// (measured on R*'s leaf candidates: 90% of its validated hands had their worst pad within 0.49 rad (box),
  /// 0.21 (key) and 0.34 (rivella) before the post-optimization; 50% of the ones that failed were over 0.73,
  /// 1.14 and 0.35). Screening the levels above the leaves too is what cuts R*'s restarts (bench_planner,
  /// box 5.9 → 3.9, key 9.0 → 4.2; the leaves alone left them as they were). Off by default: for R, whose
  /// Θ_γ is coarser, the post-optimization rescues more of the hands it would reject (bench_planner on the
  /// key: restarts 2.7 → 2.8–4.1); RStarPlannerOptions::rstar_screen_pad_normals turns it on for R*'s search.
  bool screen_pad_normals = false;
  /// Leaf candidates whose Γ (in their best assignment) is below this are not turned into hands; −∞ (the
  /// default): none is left out. R* sets its coverage threshold here, as it would refuse such a grasp anyway
  /// (RStarPlanner, RStarPlannerOptions::rstar_max_uncovered_restarts).
  double min_candidate_gamma = -std::numeric_limits<double>::infinity();
  /// The plan ends (status RestartLimitReached) after this many restarts whose every leaf candidate was below
  /// min_candidate_gamma (PlanStatistics::restarts_below_min_gamma); 0: no such limit.
  int max_restarts_below_min_gamma = 0;
  /// A restart is abandoned after a level above the leaves, from level 1 on (level 0's node means are too
  /// coarse to tell), whose incumbent's Γ is finite and below min_candidate_gamma − this margin (Γ's units)
  /// in every fingertip assignment of its contacts (the incumbent moves to the best one first, as the leaf
  /// candidates do, when candidate_assignments): its leaves would almost surely be too. It counts as a
  /// restart below min_candidate_gamma (and PlanStatistics::restarts_abandoned). ∞ (the default): restarts
  /// always descend to the leaves. Traced on R*'s searches (the adapted memory of
  /// bench/results/2026-12-17-rstar-abandon, 100 plans per object): of the pen's 405 restarts, 247 had their
  /// level-2 incumbent below R*'s coverage threshold in every assignment and none of them found the grasp;
  /// at level 1, 252 and 2 did. RStarPlannerOptions::rstar_abandon_margin sets it for R*. The margin suits a
  /// heuristic that scores node means on its leaves' scale, as R*'s log-density does; the kd-tree scores
  /// them far below its leaves (on the box, margins up to 0.04 abandon every restart).
  double abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
  /// With a RestartMemory passed to plan(): the probability that a restart starts its level-0 climb at a
  /// tuple the memory recorded for this object (one whose restart gave an earlier plan's grasp) instead of
  /// at random. Measured with bench_planner (100 plans per object sharing one memory, against none;
  /// bench/results/2026-12-16-restart-memory), restarts per plan at 0.5: kd-tree box 7.95 → 2.33, jug 9.79
  /// → 4.70, key 2.85 → 1.51; R box 2.18 → 1.49, key 2.69 → 1.74; R* box 5.85 → 2.25, key 8.96 → 2.45, jug
  /// 4.27 → 2.49. Q1 stays or rises. The grasps repeat more: off in tipgrasp evolve, whose dreaming and ε
  /// assume varied grasps.
  double restart_memory_probability = 0.5;
  /// Q1 is only computed when its upper bound could lift Γ above the incumbent's; the bound is min over
  /// directions u of max_i u·w_i (exact for any unit u). Besides the 12 axis directions and the incumbent's
  /// weakest facets, it can use a pool of this many facet normals from earlier Q1 evaluations of the same
  /// plan (nearby contact tuples have nearby weakest facets). 0 disables the pool. Exact: neither the
  /// search's course nor the grasp changes (a pruned tuple that would rank among the leaf candidates is
  /// evaluated exactly). The pool paid when Q1 was a qhull call (~80 µs; 256 cut the calls by 19–43%); with
  /// the three-contact enumeration (~6 µs for 4 edges) its 256 × 6 × 12 products cost more than the Q1s
  /// they save: off, R plans 15% and the kd-tree baseline 11% faster than with 256 (bench_planner, six
  /// objects, 5 alternated runs, bench/results/2026-12-17-polygon-q1).
  int q1_bound_pool = 0;
  /// When the bound does not prune, tighten it with the facet that the ray along the best direction so far
  /// crosses (q1UpperBoundAlong, ~1 µs). Exact like the pool. Measured (jug, 5 seeds, with qhull): halved
  /// the qhull calls; with the enumeration still ~10% faster than without (same bench).
  bool q1_bound_ray = true;
  /// Q1 while searching: 4 pyramid edges (Q1 ~3x cheaper than with 8; the validation and every reported Q1
  /// use 8). Its torque scale is replaced by 1/r_max of the object when torque_scale_from_object.
  GraspQualityOptions search_quality{1.0, 4};
  bool torque_scale_from_object = true;
  LeastSquaresOptions least_squares;
  /// A leaf candidate's hand is post-optimized in two steps: the code match (matchGraspCode: joints that
  /// reproduce the contacts' grasp code), then the joint-and-pose refinement (refineGrasp) from the match at
  /// its closed-form pose. When the heuristic's Θ_γ at its own closed-form pose already puts the fingertips
  /// within this of the contacts (ε, metres), the match is skipped and the refinement starts from Θ_γ.
  /// 0: always match. Measured (bench_planner, SKIP_CODE_MATCH_BELOW, 100-150 plans per case): from up to
  /// 1 cm the refinement reaches the same grasps with or without the match (R* on rivella, box, key, pen,
  /// jug, ball: identical ε, Q1 and failed validations; R and the kd-tree baseline: failed validations and
  /// Q1 within 1%, the pen's kd-tree 9.5 → 8.7 failures), and the post-optimization's share of R*'s plan
  /// time falls from 0.19 to 0.10 (rivella), 0.25 to 0.15 (box), 0.31 to 0.21 (key), of R's from 0.40 to
  /// 0.30 (key), 0.14 to 0.07 (rivella).
  double skip_code_match_below = 0.01;
  /// Validation; its quality's torque scale follows the same rule. Its scene (if any) is also used while
  /// searching: contacts nearer the scene's table than table_contact_clearance (metres; the node's mean
  /// position, or the sample at the leaves) are not searched, as a fingertip there puts its finger into the
  /// table (measured on bundled recordings: without it, 97% of the ball's validations failed on the table).
  ValidationOptions validation;
  double table_contact_clearance = 0.02;
};

void checkPlannerOptions(const PlannerOptions& options);
Json toJson(const PlannerOptions& options);

enum class PlanStatus { Found, TimeLimitReached, RestartLimitReached };
const char* toString(PlanStatus s);

struct PlanStatistics {
  int restarts = 0;
  /// Q1 computed with qhull, and Q1 skipped because its cheap upper bound could not win.
  long q1_evaluations = 0;
  long q1_pruned = 0;
  /// Ray-facet bounds computed (q1UpperBoundAlong), pruned or not.
  long q1_bound_rays = 0;
  /// Time in Q1 (wrenches, bound and hull).
  double q1_time_s = 0.0;
  long heuristic_evaluations = 0;
  double heuristic_time_s = 0.0;
  double post_optimization_time_s = 0.0;
  double validation_time_s = 0.0;
  /// Hands post-optimized (each then validated), and of those the ones whose Θ_γ went through the code
  /// match first (PlannerOptions::skip_code_match_below).
  long refinements = 0, code_matches = 0;
  /// Leaf tuples screened (PlannerOptions::screen_pad_normals) and those it rejected.
  long screened = 0, screen_rejections = 0;
  /// Time in that screen (forward kinematics and hand pose fit), s.
  double screen_time_s = 0.0;
  /// Restarts whose every leaf candidate had Γ below PlannerOptions::min_candidate_gamma (none validated).
  int restarts_below_min_gamma = 0;
  /// Of those, the restarts abandoned above the leaves (PlannerOptions::abandon_below_min_gamma_margin).
  int restarts_abandoned = 0;
  /// Failed validations by reason (index = ValidationFailure).
  std::vector<int> validation_failures = std::vector<int>(8, 0);
  /// For object-penetration failures: how often each link was the deepest.
  std::map<std::string, int> penetrating_links;
  /// For scene-collision failures: how often each link was the deepest into the scene.
  std::map<std::string, int> scene_colliding_links;
};

struct PlanResult {
  PlanStatus status = PlanStatus::RestartLimitReached;
  bool found() const { return status == PlanStatus::Found; }
  /// γ: planned contacts (surface samples) in the hand's fingertip order, object frame, outward normals.
  std::vector<Contact> contacts;
  Eigen::VectorXd q;
  Pose X_OH = Pose::Identity();
  /// Fingertip points and pad normals at (q, X_OH), object frame.
  std::vector<Contact> fingertips_achieved;
  /// The surface samples nearest the fingertips, and Q1 there (validation quality).
  std::vector<Contact> achieved_contacts;
  double q1 = 0.0;
  /// Γ terms of the chosen contacts during search.
  double search_q1 = 0.0, reachability = 0.0;
  double epsilon = 0.0;
  /// ε before the joint refinement: Θ from the heuristic matched to the code, H from the closed-form fit. It
  /// measures how good the heuristic's Θ_γ was (the paper's ε), metres.
  double epsilon_fit = 0.0;
  /// ε of the heuristic's own Θ_γ, before any post-optimization (H by the closed-form fit): how well the
  /// heuristic alone predicts a hand configuration, metres (the accuracy of R that dreaming improves).
  double epsilon_heuristic = 0.0;
  double time_s = 0.0;
  PlanStatistics stats;
};

/// A planner bound to one hand and one heuristic. Immutable; plan() is const and thread-safe.
class GraspPlanner {
 public:
  GraspPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
               const ReachabilityHeuristic& heuristic);

  /// Plans one grasp on `object` over its hierarchy `hfts`. Expected outcomes (time-out, no valid grasp
  /// within the restart limit) are statuses.
  /// With `memory`, restarts may start where earlier plans' successful restarts did, and a found grasp's
  /// restart is recorded there (see RestartMemory; the same HFTS of the object is assumed throughout).
  PlanResult plan(const ObjectModel& object, const Hfts& hfts, const PlannerOptions& options, Rng& rng,
                  RestartMemory* memory = nullptr) const;

  const GraspValidator& validator() const { return validator_; }

 private:
  const kinematics::HandModel* hand_;
  const ReachabilityHeuristic* heuristic_;
  GraspValidator validator_;
};

}  // namespace tipgrasp::grasping

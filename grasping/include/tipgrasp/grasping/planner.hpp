#pragma once
/// The HFTS fingertip grasp planner: maximize Γ(γ) = Q(γ) + α R(γ) over the object's HFTS by stochastic hill
/// climbing per level, then turn the contacts into a hand (code match, pose fit, joint refinement) and
/// validate; restart on failure until a grasp is found or a limit is hit (paper Sec. III-A, prior work [14]).
/// docs/design.md "The planner" walks through the steps.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/grasp_validation.hpp"
#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/reachability_heuristic.hpp"
#include "tipgrasp/grasping/restart_memory.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"

namespace tipgrasp::grasping {

/// What the search maximizes.
enum class PlannerObjective {
  /// Γ = Q1 + α R (paper Eq. 4).
  QualityAndReachability,
  /// Γ = R alone, Q1 never computed while searching (paper Sec. III-D, for R*). The validation still requires
  /// force closure at the achieved contacts.
  ReachabilityOnly,
};
const char* toString(PlannerObjective o);

/// Γ and the stochastic hill climbing over the HFTS levels.
struct SearchOptions {
  /// What Γ is. Default: Q1 + αR.
  PlannerObjective objective = PlannerObjective::QualityAndReachability;
  /// α ≥ 0: weight of R against Q1 in Γ = Q1 + αR; 0 plans on quality alone. Default 3, suited to the
  /// kd-tree's R = −code distance (1/m weighted); apps use 0.5 for the learned R ∈ (0, 1).
  double alpha = 3.0;
  /// Hill-climbing proposals per HFTS level, ≥ 1. Default 40 (the reference implementation's).
  int iterations_per_level = 40;
  /// Probability in [0, 1] that a proposal moves each fingertip to a random sibling node (one fingertip,
  /// drawn at random, always moves). Default 0.5.
  double move_probability = 0.5;
  /// Leaf tuples, the best by Γ, that one search turns into hands and validates before restarting, ≥ 1.
  /// Default 4.
  int leaf_candidates = 4;
  /// Give each leaf candidate's contacts to the fingertips in the assignment Γ ranks best of all f! (f ≤ 5;
  /// f! − 1 more heuristic queries per candidate). Default on.
  bool candidate_assignments = true;
  /// Keep a would-be incumbent or leaf candidate only if Θ_γ at its closed-form hand pose presents every pad
  /// within validation.max_normal_angle of its contact's inward normal (FK and a 3×3 SVD per tuple).
  /// Default off; R*'s search turns it on (learning::rstarPlannerOptions).
  bool screen_pad_normals = false;
  /// Leaf candidates whose Γ is below this are not turned into hands (Γ's units, not NaN). Default −∞.
  double min_candidate_gamma = -std::numeric_limits<double>::infinity();
  /// Abandon a restart after a level ≥ 1 above the leaves whose incumbent's Γ is below
  /// min_candidate_gamma − this margin in every fingertip assignment (Γ's units, ≥ 0). Default ∞: never.
  double abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
  /// With a RestartMemory passed to plan(): probability in [0, 1] that a restart starts its level-0 climb at
  /// a tuple the memory recorded for the object instead of at random. Default 0.5.
  double restart_memory_probability = 0.5;
  /// Γ's penalty per fingertip contact on surface that shape completion inferred rather than a sensor saw
  /// (ObjectModel::surfaceSampleObserved): Γ −= this × the inferred share of the contact's node's samples
  /// (the sample itself at the leaves), so that of two grasps alike the one on seen points wins (Γ's units,
  /// ≥ 0; no effect on objects seen whole). Default 0.05.
  double inferred_contact_penalty = 0.05;
  /// Q1 while searching: μ = 1, 4 pyramid edges (the validation and every reported Q1 use 8).
  GraspQualityOptions quality{1.0, 4};
};

/// When a plan ends without a grasp.
struct TerminationOptions {
  /// Wall-clock budget of one plan, s, > 0. Default 1. Checked between restarts and between levels.
  double time_limit = 1.0;
  /// Most restarts (searches from the top level), ≥ 0; 0: limited by time only. Default 0.
  int max_restarts = 0;
  /// End the plan (RestartLimitReached) after this many restarts whose every leaf candidate was below
  /// search.min_candidate_gamma (abandoned ones included), ≥ 0; 0: no such limit. Default 0.
  int max_restarts_below_min_gamma = 0;
};

/// Exact upper bounds on Q1 that let the search skip evaluations that cannot beat the incumbent. Neither the
/// search's course nor the grasp depends on them.
struct Q1BoundOptions {
  /// Facet normals of earlier Q1 evaluations kept as extra bound directions, ≥ 0; 0 (default): none.
  int pool = 0;
  /// Tighten an unpruned bound with the facet that the ray along its best direction crosses. Default on.
  bool ray = true;
};

/// Turning a leaf candidate's contacts into a hand: the code match (matchGraspCode), then the joint-and-pose
/// refinement (refineGrasp).
struct PostOptimizationOptions {
  LeastSquaresOptions least_squares;
  /// Skip the code match when Θ_γ at its closed-form pose already puts the fingertips within this of the
  /// contacts (ε, m, ≥ 0); 0: always match. Default 0.01.
  double skip_code_match_below = 0.01;
};

/// The rest of the scene around the object.
struct SceneOptions {
  /// The table and other objects in the object frame: no link may penetrate them deeper than
  /// validation.scene_penetration. Null (default): the object alone.
  std::shared_ptr<const SceneObstacles> obstacles;
  /// Contacts nearer the obstacles' table than this are not searched (m, ≥ 0; the node's mean position, or
  /// the sample at the leaves). Default 0.02.
  double table_contact_clearance = 0.02;
  /// The arm of a cell: a grasp is found only if the arm can execute it (ArmGraspChecker::check: an IK
  /// solution at the grasp, a straight approach and lift, links clear). Reachability of the hand pose is
  /// tested before validation, the paths after. Null (default): the hand alone.
  std::shared_ptr<const ArmGraspChecker> arm;
  /// The object's frame in the cell's world W (with `arm`).
  Pose X_WO = Pose::Identity();
  /// With `arm`: a grasp is found only if its whole pick-and-place motion plans too (planPickAndPlace with
  /// these options, after the arm check; its random vias from a generator seeded by the plan's), so that
  /// every grasp returned is executable from home to the bin. Unset (default): the arm check alone.
  std::optional<MotionOptions> motion;
};

/// Every option of one plan, by concern. Each refused value is reported with its field's name
/// (checkPlannerOptions).
struct PlannerOptions {
  SearchOptions search;
  TerminationOptions termination;
  Q1BoundOptions q1_bounds;
  PostOptimizationOptions post_optimization;
  ValidationOptions validation;
  SceneOptions scene;
  /// Set search.quality's and validation.quality's torque scale λ to 1/r_max of the object. Default on.
  bool torque_scale_from_object = true;
};

/// Throws InvalidArgument naming the first field outside its range, the range, and the value that came.
void checkPlannerOptions(const PlannerOptions& options);

/// The options by group, with the field names above (metres and seconds as in the names' suffixes).
Json toJson(const PlannerOptions& options);

enum class PlanStatus { Found, TimeLimitReached, RestartLimitReached };
const char* toString(PlanStatus s);

/// What one plan did: counts of its steps and the time spent in them.
struct PlanStatistics {
  int restarts = 0;
  /// Q1 computed, and Q1 skipped because its upper bound could not win.
  long q1_evaluations = 0;
  long q1_pruned = 0;
  /// Ray-facet bounds computed (q1UpperBoundAlong), pruned or not.
  long q1_bound_rays = 0;
  /// Time in Q1 (wrenches, bounds and exact Q1), s.
  double q1_time_s = 0.0;
  long heuristic_evaluations = 0;
  double heuristic_time_s = 0.0;
  double post_optimization_time_s = 0.0;
  double validation_time_s = 0.0;
  /// Hands post-optimized (each then validated), and of those the ones whose Θ_γ went through the code
  /// match first (PostOptimizationOptions::skip_code_match_below).
  long refinements = 0, code_matches = 0;
  /// Tuples screened (SearchOptions::screen_pad_normals, and with an arm its reach) and those it rejected;
  /// of those, the ones rejected because the arm could not reach the hand pose.
  long screened = 0, screen_rejections = 0, screen_arm_rejections = 0;
  /// Time in that screen (forward kinematics and hand pose fit), s.
  double screen_time_s = 0.0;
  /// Restarts whose every leaf candidate had Γ below SearchOptions::min_candidate_gamma (none validated).
  int restarts_below_min_gamma = 0;
  /// Of those, the restarts abandoned above the leaves (SearchOptions::abandon_below_min_gamma_margin).
  int restarts_abandoned = 0;
  /// Failed validations by reason (index = ValidationFailure).
  std::vector<int> validation_failures = std::vector<int>(8, 0);
  /// For object-penetration failures: how often each link was the deepest.
  std::map<std::string, int> penetrating_links;
  /// For scene-collision failures: how often each link was the deepest into the scene.
  std::map<std::string, int> scene_colliding_links;
  /// With an arm (SceneOptions::arm): hands the arm could not execute, by reason (index = ArmCheckFailure),
  /// and the time in the arm's checks, s.
  std::vector<int> arm_failures = std::vector<int>(kNumArmCheckFailures, 0);
  double arm_time_s = 0.0;
  /// With a motion (SceneOptions::motion): grasps whose motion did not plan, by status (index =
  /// MotionStatus), and the time in motion planning, s.
  std::vector<int> motion_failures = std::vector<int>(kNumMotionStatuses, 0);
  double motion_time_s = 0.0;
};

/// The plan's refusals in words, nonzero counts only: "restarts N; <validation failure> N ...; <arm check
/// failure> N ...; <motion status> N ..." (toString of each reason).
std::string refusalCounts(const PlanStatistics& stats);

struct PlanResult {
  PlanStatus status = PlanStatus::RestartLimitReached;
  bool found() const { return status == PlanStatus::Found; }
  /// γ: planned contacts (surface samples) in the hand's fingertip order, object frame, outward normals.
  std::vector<Contact> contacts;
  /// Actuated joints, rad.
  Eigen::VectorXd q;
  /// The hand's root frame in the object frame.
  Pose X_OH = Pose::Identity();
  /// Fingertip points and pad normals at (q, X_OH), object frame.
  std::vector<Contact> fingertips_achieved;
  /// The surface samples nearest the fingertips, and Q1 there (validation quality).
  std::vector<Contact> achieved_contacts;
  double q1 = 0.0;
  /// Γ terms of the chosen contacts during search.
  double search_q1 = 0.0, reachability = 0.0;
  /// ε: norm of the stacked fingertip-to-contact offsets of the final hand, m.
  double epsilon = 0.0;
  /// ε before the joint refinement: Θ from the heuristic matched to the code, H from the closed-form fit, m.
  double epsilon_fit = 0.0;
  /// ε of the heuristic's own Θ_γ, before any post-optimization (H by the closed-form fit), m: the accuracy
  /// of R that dreaming improves (the paper's ε).
  double epsilon_heuristic = 0.0;
  /// With an arm (SceneOptions::arm): the arm's joints at the grasp, the pre-grasp and the lift.
  std::optional<ArmCheckResult> arm;
  /// With a motion (SceneOptions::motion): the planned pick-and-place motion of the grasp.
  std::optional<PickPlaceMotion> motion;
  /// Wall-clock time of the plan, s.
  double time_s = 0.0;
  PlanStatistics stats;
};

/// A planner bound to one hand and one heuristic. Immutable; plan() is const and thread-safe.
class GraspPlanner {
 public:
  GraspPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
               const ReachabilityHeuristic& heuristic);

  /// Plans one grasp on `object` over its hierarchy `hfts`. Expected outcomes (time-out, no valid grasp
  /// within the restart limit) are statuses; bad options throw InvalidArgument (checkPlannerOptions).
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

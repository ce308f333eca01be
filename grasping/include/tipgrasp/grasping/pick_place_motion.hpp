#pragma once
/// The motion of one pick-and-place: home → pre-grasp → grasp → close → lift → bin → release, as timed
/// joint trajectories of the arm and the hand, collision-checked densely (no point of the arm, the hand or
/// the carried object moves more than MotionOptions::max_point_step between two checks) and within the
/// arm's and the hand's velocity and acceleration limits (kinematics/joint_trajectory.hpp).
///
/// Frames: W the world, O the object (on the table at X_WO), H the hand's root. Units: metres, radians,
/// seconds.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/kinematics/joint_trajectory.hpp"

namespace tipgrasp::grasping {

struct MotionOptions {
  /// Largest displacement of any point of the arm, the hand or the carried object between two collision
  /// checks, m (> 0). Default 0.01.
  double max_point_step = 0.01;
  /// The close: each fingertip's target this far past its contact, into the object along the contact
  /// normal, m (≥ 0). Default 0.001 (the paper's 0.1 cm).
  double squeeze = 0.001;
  /// The pre-shape of the approach and the release: each fingertip's target this far back out of its contact
  /// along the contact normal, m (> 0); the fingers open as far towards it as their limits let, at least a
  /// quarter of it. Default 0.02.
  double release_opening = 0.02;
  /// The drop pose: the carried object's lowest point this far above the bin's rim, m (≥ 0). Default 0.03.
  double drop_clearance = 0.03;
  /// Via configurations tried per connection when the straight joint move collides: first the hand raised
  /// by via_height over both ends, then seeded random ones within the limits (≥ 0). Default 24.
  int via_attempts = 24;
  /// How far the first via raises the hand over the start and the goal, m (> 0). Default 0.2.
  double via_height = 0.2;
  /// The arm's speed and acceleration as a share of its limits, (0, 1]: its velocity limits times
  /// speed_scale and its acceleration limits times speed_scale² (the same path, slower in time by 1 /
  /// speed_scale). Default 0.5: at the full limits, a crayon box held by the fingertips slipped out during
  /// the carry (bench/results/2026-12-23-fig11).
  double speed_scale = 0.5;
  /// Largest fingertip residual accepted for the close and the release targets, m (> 0). Default 0.002.
  double fingertip_tolerance = 0.002;
  /// Carry to the bin only with the hand level (PickPlaceMotion::level_carry); else a joint-space carry,
  /// which turns the hand, is the fallback. Default off.
  bool level_carry_only = false;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkMotionOptions(const MotionOptions& options);
Json toJson(const MotionOptions& options);

enum class MotionStatus {
  Planned,
  GraspNotExecutable,  ///< the arm check failed (ArmCheckResult::failure says which part)
  HomeInCollision,     ///< the arm's home configuration collides
  NoPathToPregrasp,    ///< no collision-free joint path from home to the pre-grasp
  CloseUnreachable,    ///< the fingers cannot reach past the contacts (joint limits)
  BinUnreachable,      ///< no collision-free arm configuration over the bin
  NoPathToBin,         ///< no collision-free joint path from the lift to the drop pose
  ReleaseUnreachable,  ///< the fingers cannot open, or opening collides
};
/// "planned", "grasp_not_executable", "home_in_collision", "no_path_to_pregrasp", "close_unreachable",
/// "bin_unreachable", "no_path_to_bin", "release_unreachable".
const char* toString(MotionStatus status);
constexpr int kNumMotionStatuses = 8;

/// One segment of the motion: both groups' trajectories over the same duration (one of them held).
struct MotionSegment {
  /// "preshape", "to_pregrasp", "approach", "close", "lift", "to_bin", "release".
  std::string name;
  kinematics::JointTrajectory arm, hand;
  /// The object moves with the hand during this segment.
  bool object_in_hand = false;
  double duration() const { return std::max(arm.duration(), hand.duration()); }
};

struct MotionSample {
  Eigen::VectorXd q_arm, q_hand, qd_arm, qd_hand;
  int segment = 0;
};

struct PickPlaceMotion {
  MotionStatus status = MotionStatus::GraspNotExecutable;
  bool planned() const { return status == MotionStatus::Planned; }
  /// Why it failed, in words ("collision_on_approach: sdh_palm_link vs table", ...); empty when planned.
  std::string reason;
  ArmCheckResult arm_check;
  std::vector<MotionSegment> segments;
  /// The hand's grasp, close and release configurations, rad (the release is also the approach's pre-shape).
  Eigen::VectorXd q_hand_grasp, q_hand_close, q_hand_release;
  /// The object frame in H while it is carried (the grasp's X_OH inverted).
  Pose X_HO = Pose::Identity();
  /// The carry to the bin kept the hand level (turning about W's z only); else it is a joint-space move.
  bool level_carry = false;
  /// Configurations checked for collisions, and via configurations tried.
  int collision_checks = 0, vias_tried = 0;
  double time_s = 0.0;  ///< wall-clock planning time, s

  double duration() const;
  /// The start time of segment `i`, s.
  double segmentStart(int i) const;
  /// Both groups at time t ∈ [0, duration()] (clamped).
  MotionSample at(double t) const;
};

/// The hand's pre-shape for the approach, also its release: each fingertip moved options.release_opening m
/// back out along its contact's outward normal from where it is at q_hand (H fixed), as far as the joint
/// limits let; a fingertip that gets less than a quarter of the way (a joint at its limit) opens instead the
/// joints that move it alone a quarter, half or all of the way to the open configuration, the first that puts
/// it a quarter of release_opening outside the object. Null if none does. `contacts`: object frame, the
/// hand's fingertip order; throws InvalidArgument for a wrong count.
std::optional<Eigen::VectorXd> approachPreshape(const kinematics::HandModel& hand, const ObjectModel& object,
                                                const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                                const std::vector<Contact>& contacts,
                                                const MotionOptions& options);

/// Plans the pick-and-place of `object` at X_WO grasped by the hand at (q_hand, X_OH) with its fingertips
/// on `contacts` (object frame, outward normals, the hand's fingertip order), then dropped into the cell's
/// bin. `scene`: the other objects (object frame; may be null). `rng` draws the random vias.
PickPlaceMotion planPickAndPlace(const ArmGraspChecker& checker, const ObjectModel& object, const Pose& X_WO,
                                 const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                 const std::vector<Contact>& contacts, const SceneObstacles* scene,
                                 const ValidationOptions& validation, const MotionOptions& options, Rng& rng);

/// The same from an arm check already made for this grasp (checker.check(object, X_WO, q_hand, X_OH, scene,
/// validation)); a check that is not executable gives GraspNotExecutable.
PickPlaceMotion planPickAndPlace(const ArmGraspChecker& checker, const ObjectModel& object, const Pose& X_WO,
                                 const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                 const std::vector<Contact>& contacts, const ArmCheckResult& check,
                                 const SceneObstacles* scene, const ValidationOptions& validation,
                                 const MotionOptions& options, Rng& rng);

Json toJson(const PickPlaceMotion& motion);

}  // namespace tipgrasp::grasping

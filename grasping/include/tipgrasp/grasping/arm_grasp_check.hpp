#pragma once
/// Whether the arm of a cell can execute a grasp: an inverse-kinematics solution at the grasp, a straight
/// approach from a pre-grasp about 10 cm back along the hand's approach axis, and a straight lift about 10 cm
/// up, each continuous in joint space and with the arm's and hand's links clear of the cell (table, bin,
/// obstacles), the scene's other objects and the object itself.
///
/// Frames: W the world, O the object, H the hand's root, B the arm's base, T its tip (kinematics/cell.hpp).
/// Units: metres, radians.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/grasping/grasp_validation.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::grasping {

struct ArmCheckOptions {
  /// The pre-grasp's distance back along the hand's approach axis, m (> 0). Default 0.10.
  double approach_distance = 0.10;
  /// The lift's height along W's +z, m (> 0). Default 0.10.
  double lift_distance = 0.10;
  /// Largest hand displacement between two collision checks along the approach and the lift, m (> 0).
  /// Default 0.01.
  double max_step = 0.01;
  /// Largest joint change between neighbouring checks of a straight path, rad (> 0): more means the path
  /// leaves the IK branch (a singularity or a limit on the way) and is not executable. Default 0.2.
  double max_joint_step = 0.2;
  /// Penetration allowed between an arm link and the cell, the scene or the object, m (≥ 0). The KR5's boxes
  /// are bounding boxes of its meshes; its first link's box reaches 0.65 mm below its base. Default 0.002.
  double arm_penetration = 0.002;
  /// Penetration allowed between a hand link and the cell's fixed boxes or the scene along the approach and
  /// the lift, m (≥ 0). Default 0.002.
  double hand_penetration = 0.002;
  /// The hand's approach direction in H (unit): the pre-grasp is X_WH · translate(−approach_distance · a_H).
  /// Default +z (the SDH's fingers extend along its palm's +z).
  Eigen::Vector3d approach_axis_H = Eigen::Vector3d::UnitZ();
  /// Check collisions along the approach and the lift (else only the IK and the continuity). Default on.
  bool check_collisions = true;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkArmCheckOptions(const ArmCheckOptions& options);
Json toJson(const ArmCheckOptions& options);

enum class ArmCheckFailure {
  None,
  GraspUnreachable,     ///< no IK solution within the limits at the grasp
  ApproachUnreachable,  ///< no continuous IK path from the pre-grasp to the grasp
  LiftUnreachable,      ///< no continuous IK path from the grasp up the lift
  ArmCollisionAtGrasp,  ///< an arm link in the cell, the scene or the object at the grasp
  CollisionOnApproach,  ///< an arm or hand link in collision along the approach
  CollisionOnLift,      ///< an arm or hand link in collision along the lift
};
/// "none", "grasp_unreachable", "approach_unreachable", "lift_unreachable", "arm_collision_at_grasp",
/// "collision_on_approach", "collision_on_lift".
const char* toString(ArmCheckFailure failure);
constexpr int kNumArmCheckFailures = 7;

struct ArmCheckResult {
  ArmCheckFailure failure = ArmCheckFailure::GraspUnreachable;
  bool executable() const { return failure == ArmCheckFailure::None; }
  /// Arm joint values at the grasp, the pre-grasp and the top of the lift (set when executable).
  Eigen::VectorXd q_grasp, q_pregrasp, q_lift;
  /// The arm joints at every checked step of the approach (pre-grasp first, grasp last) and of the lift
  /// (grasp first, top last), set when executable.
  std::vector<Eigen::VectorXd> approach_path, lift_path;
  /// For collisions: "<link> vs <obstacle>" of the first one found, and its depth (m).
  std::string collision;
  double penetration = 0.0;
  /// IK solutions at the grasp that were tried (each with its approach and lift).
  int solutions_tried = 0;
};

/// Immutable; check() and reachable() are const and thread-safe.
class ArmGraspChecker {
 public:
  /// `cell` must carry an arm; `hand` and `validator` must outlive the checker. Throws InvalidArgument for
  /// bad options.
  ArmGraspChecker(std::shared_ptr<const kinematics::Cell> cell, const kinematics::HandModel& hand,
                  const GraspValidator& validator, const ArmCheckOptions& options = {});

  const kinematics::Cell& cell() const { return *cell_; }
  const ArmCheckOptions& options() const { return options_; }
  const kinematics::HandModel& hand() const { return *hand_; }

  /// The cheap test: IK solutions within the limits for the hand at X_OH on the object at X_WO.
  kinematics::ArmIkResult reachable(const Pose& X_WO, const Pose& X_OH) const;

  /// The whole test for the hand at (q_hand, X_OH) on `object` at X_WO: each IK solution at the grasp
  /// (nearest the arm's home first) until one has a collision-free grasp, approach and lift. `scene`: the
  /// other objects in the object frame (may be null). The hand at the grasp itself is the validator's job
  /// (not repeated here); along the approach the hand, at `q_hand_approach` (the pre-shape it approaches
  /// with, grasping::approachPreshape; default q_hand), may penetrate the object only as far as
  /// `validation`'s link allowances. During the lift (hand at q_hand) the object moves with the hand and is
  /// not checked.
  ArmCheckResult check(const ObjectModel& object, const Pose& X_WO, const Eigen::VectorXd& q_hand,
                       const Pose& X_OH, const SceneObstacles* scene,
                       const ValidationOptions& validation = {},
                       const std::optional<Eigen::VectorXd>& q_hand_approach = std::nullopt) const;

  /// Deepest penetration of any arm link (bodies 1..n) into the cell's fixed boxes, the scene and the
  /// object at arm joint values q_arm, and which pair; 0 if clear.
  double armPenetration(const ObjectModel& object, const Pose& X_WO, const Eigen::VectorXd& q_arm,
                        const SceneObstacles* scene, std::string* pair = nullptr) const;

  /// One instant of a motion: the deepest collision beyond its allowance, 0 if clear. Arm links against the
  /// cell's fixed boxes, the scene and (object on the table) the object, beyond arm_penetration; hand links
  /// against the fixed boxes and the scene beyond hand_penetration, and (object on the table) the object
  /// beyond `validation`'s link allowances; a carried object (X_HO_carried: the object frame in H) against
  /// the fixed boxes and the scene beyond hand_penetration (a cloud's beyond it plus its voxels' diagonal,
  /// ObjectModel::cloudVoxelSize). `pair` gets "<link> vs <obstacle>".
  double motionCollision(const ObjectModel& object, const Pose& X_WO, const Eigen::VectorXd& q_arm,
                         const Eigen::VectorXd& q_hand, const std::optional<Pose>& X_HO_carried,
                         const SceneObstacles* scene, const ValidationOptions& validation,
                         std::string* pair = nullptr) const;

 private:
  bool followPath(const ObjectModel& object, const Pose& X_WO, const Eigen::VectorXd& q_hand,
                  const Pose& X_WH_start, const Eigen::Vector3d& step_W, int steps,
                  const Eigen::VectorXd& q_start, const SceneObstacles* scene, bool object_in_hand,
                  const ValidationOptions& validation, std::vector<Eigen::VectorXd>& path,
                  ArmCheckResult& r) const;
  double stepCollision(const ObjectModel* object, const Pose& X_WO, const Eigen::VectorXd& q_arm,
                       const Eigen::VectorXd& q_hand, const Pose& X_WH, const SceneObstacles* scene,
                       const ValidationOptions& validation, std::string& pair) const;
  double armDepth(const ObjectModel* object, const Pose& X_WO, const Eigen::VectorXd& q_arm,
                  const SceneObstacles* scene, std::string* pair) const;
  double handPenetrationInCell(const Eigen::VectorXd& q_hand, const Pose& X_WH, std::string* pair) const;
  double handObjectExcess(const ObjectModel& object, const Eigen::VectorXd& q_hand, const Pose& X_OH,
                          const ValidationOptions& validation, std::string* pair) const;

  std::shared_ptr<const kinematics::Cell> cell_;
  const kinematics::HandModel* hand_;
  const GraspValidator* validator_;
  ArmCheckOptions options_;
  /// FCL geometry of the cell's fixed boxes (W) and of each arm body's shapes (body frame).
  std::vector<kinematics::CellBox> fixed_;
  std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>> fixed_geometry_;
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>>> body_geometry_;
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>>> hand_geometry_;
};

}  // namespace tipgrasp::grasping

#pragma once
/// Validation of a hand at (q, X_OH) on an object: the checks a found grasp must pass (docs/design.md "The
/// planner", step 6).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

namespace tipgrasp::grasping {

struct ValidationOptions {
  /// Largest positioning error ε (norm of the stacked fingertip offsets), metres.
  double max_position_error = 0.01;
  /// Largest angle between a pad normal and the inward surface normal at its contact, radians (45°).
  double max_normal_angle = 0.7853981633974483;
  /// Penetration depth allowed for the links that carry a fingertip pad (their pad is meant to touch),
  /// metres.
  double fingertip_link_penetration = 0.005;
  /// Penetration depth allowed for every other link, metres. 3 mm: the SDH's collision boxes are the bounding
  /// boxes of its rounded link meshes, so their edges and corners stand several millimetres proud of the real
  /// links; a stricter bound rejects grasps the real hand makes.
  double other_link_penetration = 0.003;
  /// Quality at the contacts the hand achieves (the surface samples nearest the fingertips); must be force
  /// closure.
  GraspQualityOptions quality;
  /// Penetration allowed into validate()'s scene, metres (the map's voxels are coarse: half a 1 cm voxel is
  /// noise).
  double scene_penetration = 0.002;
  /// Least Q1 (at the achieved contacts, with `quality`) of a valid grasp; a force-closure grasp below it
  /// fails with LowQuality. 0: any force closure. R* sets it to what its experiences reached.
  double min_q1 = 0.0;
};

Json toJson(const ValidationOptions& options);

enum class ValidationFailure {
  None,
  PositionError,
  NormalMisaligned,
  SelfCollision,
  NotForceClosure,
  ObjectPenetration,
  SceneCollision,
  LowQuality
};
const char* toString(ValidationFailure f);

struct ValidationResult {
  ValidationFailure failure = ValidationFailure::None;
  bool valid() const { return failure == ValidationFailure::None; }
  double epsilon = 0.0;
  /// The achieved contacts: surface samples nearest each fingertip, object frame.
  std::vector<Contact> achieved_contacts;
  /// Q1 at the achieved contacts; empty (q1 0) when validate() stopped before it, at an earlier failure or
  /// (not all_checks) at a LowQuality decided by an upper bound of Q1 below min_q1, with no hull built.
  GraspQuality quality;
  /// Deepest penetration of any link into the object and which link, metres: FCL's deepest contact (64 at
  /// most per shape; for a cloud, its deepest point inside the shape) over the shapes whose eroded shapes
  /// meet the object (GraspValidator::linkMayPenetrate; the others count 0). The allowances it is held to
  /// are the options' plus ObjectModel::collisionMargin (a cloud's noise). Without all_checks, when
  /// validate() stopped at a penetration, the deepest of the links checked up to the first one over its
  /// allowance, or, when the surface samples' bound rejected a link (linkSampleDepths), that link and its
  /// bound (a lower bound on its depth: the true depth is at least this).
  double max_penetration = 0.0;
  std::string deepest_link;
  /// Deepest penetration of any link into the scene obstacles and which link, metres.
  double max_scene_penetration = 0.0;
  std::string deepest_scene_link;
};

/// Immutable per-hand validator. Const methods are thread-safe.
class GraspValidator {
 public:
  GraspValidator(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker);

  /// Checks the hand at q (within limits) and X_OH against `object` and, if not null, `scene` (the table and
  /// other objects in the object frame); `contacts_O` are the planned contacts.
  /// Checks in order: ε, pad normals, self-collision, link penetration, scene collision, force
  /// closure, Q1 at least options.min_q1; stops at the first
  /// failure unless `all_checks`. A link penetrates (ObjectPenetration) if one of its shapes may
  /// (linkMayPenetrate) and FCL's deepest contact of that shape, or (not all_checks) the surface samples'
  /// bound on it, exceeds the link's allowance; a shape whose eroded shape clears the object passes whatever
  /// FCL's contacts would report (FCL measures a triangle's depth along the centres' direction, which can
  /// exceed the shortest separation several times over on large triangles).
  ValidationResult validate(const ObjectModel& object, const Eigen::VectorXd& q, const Pose& X_OH,
                            const std::vector<Contact>& contacts_O, const ValidationOptions& options,
                            const SceneObstacles* scene = nullptr, bool all_checks = false) const;

  /// Deepest penetration of each link with collision geometry into the object (0 if apart), metres: FCL's
  /// deepest contact over all contacts, for every shape. validate() asks FCL for at most 64 contacts per
  /// shape (with all_checks too), and only for shapes that may penetrate (linkMayPenetrate); 64 can report a
  /// link deep in a finely meshed scan shallower than it is, and its samples' bound (linkSampleDepths)
  /// rejects those links first.
  std::vector<double> linkPenetrations(const ObjectModel& object, const Eigen::VectorXd& q,
                                       const Pose& X_OH) const;

  /// Per link, a lower bound on its penetration into the object from the surface samples: the deepest
  /// sample inside any of its primitive shapes (boxes, cylinders, spheres), measured from the shape's
  /// boundary; 0 if none is inside and for mesh shapes. Metres. validate() rejects a link on this bound
  /// before computing FCL's contacts; for an object without a mesh (a cloud: the samples are its points) it
  /// is the penetration validate() uses (an octree voxel stands up to its diagonal proud of its point).
  std::vector<double> linkSampleDepths(const ObjectModel& object, const Eigen::VectorXd& q,
                                       const Pose& X_OH) const;

  /// Per link, whether it may penetrate the object deeper than its allowance (options'
  /// fingertip_link_penetration or other_link_penetration): false when each of its primitive shapes, eroded
  /// by an amount that keeps the translation separating any piece of the object (a triangle of the mesh, a
  /// voxel of a cloud's octree) from the whole shape within the allowance (box: allowance/√3 per face,
  /// cylinder: allowance/√2 in radius and half-length, sphere: allowance), meets no piece of the object. So a
  /// link that is false has no surface sample deeper than its shapes' erosion, and (with an exact penetration
  /// depth) no piece deeper than its allowance. True for a link with a mesh shape (no such test), false for
  /// one without collision geometry. validate() computes FCL's contacts only for the shapes that may.
  std::vector<bool> linkMayPenetrate(const ObjectModel& object, const Eigen::VectorXd& q, const Pose& X_OH,
                                     const ValidationOptions& options) const;

  /// Deepest penetration of each link into the scene obstacles (0 if apart), metres.
  std::vector<double> sceneLinkPenetrations(const SceneObstacles& scene, const Eigen::VectorXd& q,
                                            const Pose& X_OH) const;

  /// Links that carry a fingertip pad (nearest ancestor of each fingertip frame with collision geometry).
  const std::vector<int>& fingertipLinks() const { return fingertip_links_; }

 private:
  bool objectPenetrates(const ObjectModel& object, const kinematics::HandData& data, const Pose& X_OH,
                        const ValidationOptions& o, bool all_checks, ValidationResult& r) const;
  const kinematics::HandModel* hand_;
  const kinematics::SelfCollisionChecker* checker_;
  std::vector<int> fingertip_links_;
  std::vector<bool> is_fingertip_link_;
  /// Links with collision geometry in the order validate() checks their penetration: others, then pads.
  std::vector<int> penetration_order_;
  /// FCL geometry of each link's shapes, built once (immutable, shared by concurrent queries).
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>>> link_shapes_;
};

}  // namespace tipgrasp::grasping

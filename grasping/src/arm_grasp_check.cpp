#include "tipgrasp/grasping/arm_grasp_check.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/fcl_geometry.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

// The object's bounding box at X_WO as an axis-aligned box in W: its centre and half-extents (m).
std::pair<Eigen::Vector3d, Eigen::Vector3d> worldBox(const ObjectModel& object, const Pose& X_WO) {
  const Eigen::Vector3d c = 0.5 * (object.boundingBoxMin() + object.boundingBoxMax());
  const Eigen::Vector3d h = 0.5 * (object.boundingBoxMax() - object.boundingBoxMin());
  return {X_WO * c, X_WO.linear().cwiseAbs() * h};
}

// The axis-aligned box (in the frame X maps into) around a geometry placed at X: centre and half sides.
std::pair<Eigen::Vector3d, Eigen::Vector3d> worldBox(const fcl::CollisionGeometryd& g, const Pose& X) {
  const Eigen::Vector3d c = 0.5 * (g.aabb_local.min_ + g.aabb_local.max_);
  const Eigen::Vector3d h = 0.5 * (g.aabb_local.max_ - g.aabb_local.min_);
  return {X * c, X.linear().cwiseAbs() * h};
}

// Penetration depth of two FCL shapes (0 if apart; a touch counts as 1e-12). Shapes whose axis-aligned
// boxes are apart are apart without FCL.
// `box_b` (centre, half sides) replaces b's own local box (an object's BVH has none computed).
double depthBetween(const fcl::CollisionGeometryd& a, const Pose& X_a, const fcl::CollisionGeometryd& b,
                    const Pose& X_b,
                    const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& box_b = std::nullopt) {
  const auto [ca, ha] = worldBox(a, X_a);
  const auto [cb, hb] = box_b ? *box_b : worldBox(b, X_b);
  if (((ca - cb).cwiseAbs() - ha - hb).maxCoeff() > 0.0) return 0.0;
  fcl::CollisionRequestd request(4, true);
  fcl::CollisionResultd result;
  if (fcl::collide(&a, X_a, &b, X_b, request, result) == 0) return 0.0;
  double depth = 1e-12;
  for (std::size_t i = 0; i < result.numContacts(); ++i)
    depth = std::max(depth, result.getContact(i).penetration_depth);
  return depth;
}

std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>> shapesOf(
    const std::vector<std::vector<kinematics::CollisionShape>>& shapes) {
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>> out(shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (const auto& s : shapes[i]) {
      out[i].push_back(kinematics::makeFclGeometry(s));
      out[i].back()->computeLocalAABB();
    }
  return out;
}

// The deepest of several penetrations, with the pair that made it.
struct Deepest {
  double depth = 0.0;
  std::string pair;
  void offer(double d, const std::string& a, const std::string& b) {
    if (d > depth) {
      depth = d;
      pair = a + " vs " + b;
    }
  }
};

}  // namespace

void checkArmCheckOptions(const ArmCheckOptions& o) {
  requireOption(o.approach_distance > 0.0, "ArmCheckOptions.approach_distance", "m > 0", o.approach_distance);
  requireOption(o.lift_distance > 0.0, "ArmCheckOptions.lift_distance", "m > 0", o.lift_distance);
  requireOption(o.max_step > 0.0, "ArmCheckOptions.max_step", "m > 0", o.max_step);
  requireOption(o.max_joint_step > 0.0, "ArmCheckOptions.max_joint_step", "rad > 0", o.max_joint_step);
  requireOption(o.arm_penetration >= 0.0, "ArmCheckOptions.arm_penetration", "m >= 0", o.arm_penetration);
  requireOption(o.hand_penetration >= 0.0, "ArmCheckOptions.hand_penetration", "m >= 0", o.hand_penetration);
  requireOption(std::abs(o.approach_axis_H.norm() - 1.0) < 1e-6, "ArmCheckOptions.approach_axis_H",
                "a unit vector (norm 1)", o.approach_axis_H.norm());
}

Json toJson(const ArmCheckOptions& o) {
  return Json{{"approach_distance_m", o.approach_distance},
              {"lift_distance_m", o.lift_distance},
              {"max_step_m", o.max_step},
              {"max_joint_step_rad", o.max_joint_step},
              {"arm_penetration_m", o.arm_penetration},
              {"hand_penetration_m", o.hand_penetration},
              {"approach_axis_H", tipgrasp::toJson(o.approach_axis_H)},
              {"check_collisions", o.check_collisions}};
}

const char* toString(ArmCheckFailure f) {
  switch (f) {
    case ArmCheckFailure::None:
      return "none";
    case ArmCheckFailure::GraspUnreachable:
      return "grasp_unreachable";
    case ArmCheckFailure::ApproachUnreachable:
      return "approach_unreachable";
    case ArmCheckFailure::LiftUnreachable:
      return "lift_unreachable";
    case ArmCheckFailure::ArmCollisionAtGrasp:
      return "arm_collision_at_grasp";
    case ArmCheckFailure::CollisionOnApproach:
      return "collision_on_approach";
    case ArmCheckFailure::CollisionOnLift:
      return "collision_on_lift";
  }
  return "unknown";
}

ArmGraspChecker::ArmGraspChecker(std::shared_ptr<const kinematics::Cell> cell,
                                 const kinematics::HandModel& hand, const GraspValidator& validator,
                                 const ArmCheckOptions& options)
    : cell_(std::move(cell)), hand_(&hand), validator_(&validator), options_(options) {
  if (!cell_ || !cell_->arm)
    throw InvalidArgument(describeMismatch("ArmGraspChecker", "a cell with an arm", "none"));
  checkArmCheckOptions(options_);
  fixed_ = cell_->fixedBoxes();
  for (const auto& b : fixed_)
    fixed_geometry_.push_back(std::make_shared<fcl::Boxd>(b.size.x(), b.size.y(), b.size.z()));
  std::vector<std::vector<kinematics::CollisionShape>> bodies, links;
  for (const auto& b : cell_->arm->bodies()) bodies.push_back(b.collision);
  for (const auto& l : hand.links()) links.push_back(l.collision);
  body_geometry_ = shapesOf(bodies);
  hand_geometry_ = shapesOf(links);
}

kinematics::ArmIkResult ArmGraspChecker::reachable(const Pose& X_WO, const Pose& X_OH) const {
  return kinematics::inverseKinematics(*cell_->arm, cell_->X_BT(X_WO * X_OH));
}

double ArmGraspChecker::armPenetration(const ObjectModel& object, const Pose& X_WO,
                                       const Eigen::VectorXd& q_arm, const SceneObstacles* scene,
                                       std::string* pair) const {
  return armDepth(&object, X_WO, q_arm, scene, pair);
}

double ArmGraspChecker::armDepth(const ObjectModel* object, const Pose& X_WO, const Eigen::VectorXd& q_arm,
                                 const SceneObstacles* scene, std::string* pair) const {
  thread_local std::vector<Pose> X_BL;
  kinematics::armBodyPoses(*cell_->arm, q_arm, X_BL);
  const Pose X_OW = X_WO.inverse();
  Deepest deepest;
  const auto& bodies = cell_->arm->bodies();
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> object_box;
  if (object) object_box = worldBox(*object, X_WO);
  for (std::size_t b = 1; b < bodies.size(); ++b)  // the base does not move
    for (std::size_t s = 0; s < bodies[b].collision.size(); ++s) {
      const Pose X_WS = cell_->X_WB * X_BL[b] * bodies[b].collision[s].X_LS;
      const auto& g = *body_geometry_[b][s];
      for (std::size_t k = 0; k < fixed_.size(); ++k)
        deepest.offer(depthBetween(g, X_WS, *fixed_geometry_[k], fixed_[k].X_WBox), bodies[b].link_names[0],
                      fixed_[k].name);
      if (scene) deepest.offer(scene->penetration(g, X_OW * X_WS), bodies[b].link_names[0], "scene");
      if (object && object->collisionGeometry())
        deepest.offer(depthBetween(g, X_WS, *object->collisionGeometry(), X_WO, object_box),
                      bodies[b].link_names[0], "object");
    }
  if (pair) *pair = deepest.pair;
  return deepest.depth;
}

double ArmGraspChecker::handPenetrationInCell(const Eigen::VectorXd& q_hand, const Pose& X_WH,
                                              std::string* pair) const {
  thread_local std::unique_ptr<kinematics::HandData> data;
  if (!data || data->X_HL.size() != hand_->links().size())
    data = std::make_unique<kinematics::HandData>(*hand_);
  kinematics::forwardKinematics(*hand_, q_hand, *data);
  Deepest deepest;
  for (std::size_t l = 0; l < hand_->links().size(); ++l)
    for (std::size_t s = 0; s < hand_->links()[l].collision.size(); ++s) {
      const Pose X_WS = X_WH * data->X_HL[l] * hand_->links()[l].collision[s].X_LS;
      for (std::size_t k = 0; k < fixed_.size(); ++k)
        deepest.offer(depthBetween(*hand_geometry_[l][s], X_WS, *fixed_geometry_[k], fixed_[k].X_WBox),
                      hand_->links()[l].name, fixed_[k].name);
    }
  if (pair) *pair = deepest.pair;
  return deepest.depth;
}

// The deepest penetration of the hand at (q_hand, X_OH) into the object beyond validation's allowances (pad
// links: fingertip_link_penetration, others: other_link_penetration, each plus the object's collision margin,
// as validate() holds them), 0 if within them, for the links whose eroded shapes meet the object
// (GraspValidator::linkMayPenetrate). The depth is the deepest surface sample inside the link
// (GraspValidator::linkSampleDepths): for a mesh, FCL's depth of a large triangle, measured along the
// centres' direction, reports several millimetres for a link that grazes a box's face along the approach;
// for a cloud, FCL's octree voxels stand up to their diagonal proud of their points, so that every closing
// finger seemed to penetrate (validate() measures a cloud by its points too).
double ArmGraspChecker::handObjectExcess(const ObjectModel& object, const Eigen::VectorXd& q_hand,
                                         const Pose& X_OH, const ValidationOptions& v,
                                         std::string* pair) const {
  const auto may = validator_->linkMayPenetrate(object, q_hand, X_OH, v);
  if (std::find(may.begin(), may.end(), true) == may.end()) return 0.0;
  const auto depth = validator_->linkSampleDepths(object, q_hand, X_OH);
  const auto& pads = validator_->fingertipLinks();
  for (std::size_t l = 0; l < depth.size(); ++l) {
    const bool pad = std::find(pads.begin(), pads.end(), static_cast<int>(l)) != pads.end();
    const double allowance =
        (pad ? v.fingertip_link_penetration : v.other_link_penetration) + object.collisionMargin();
    if (may[l] && depth[l] > allowance) {
      if (pair) *pair = hand_->links()[l].name + " vs object";
      return depth[l];
    }
  }
  return 0.0;
}

// The first collision of the arm and the hand at one step of a path, as (depth beyond its allowance > 0,
// pair); 0 if clear. `object` null: the object is in the hand (not checked).
double ArmGraspChecker::stepCollision(const ObjectModel* object, const Pose& X_WO,
                                      const Eigen::VectorXd& q_arm, const Eigen::VectorXd& q_hand,
                                      const Pose& X_WH, const SceneObstacles* scene,
                                      const ValidationOptions& validation, std::string& pair) const {
  double depth = armDepth(object, X_WO, q_arm, scene, &pair);
  if (depth > options_.arm_penetration) return depth;
  depth = handPenetrationInCell(q_hand, X_WH, &pair);
  if (scene) {
    const auto scene_depth = validator_->sceneLinkPenetrations(*scene, q_hand, X_WO.inverse() * X_WH);
    for (std::size_t l = 0; l < scene_depth.size(); ++l)
      if (scene_depth[l] > depth) {
        depth = scene_depth[l];
        pair = hand_->links()[l].name + " vs scene";
      }
  }
  if (depth > options_.hand_penetration) return depth;
  return object ? handObjectExcess(*object, q_hand, X_WO.inverse() * X_WH, validation, &pair) : 0.0;
}

double ArmGraspChecker::motionCollision(const ObjectModel& object, const Pose& X_WO,
                                        const Eigen::VectorXd& q_arm, const Eigen::VectorXd& q_hand,
                                        const std::optional<Pose>& X_HO_carried, const SceneObstacles* scene,
                                        const ValidationOptions& validation, std::string* pair) const {
  const Pose X_WH = cell_->X_WH(q_arm);
  std::string found;
  double depth =
      stepCollision(X_HO_carried ? nullptr : &object, X_WO, q_arm, q_hand, X_WH, scene, validation, found);
  if (depth == 0.0 && X_HO_carried && object.collisionGeometry()) {
    const Pose X_WObj = X_WH * *X_HO_carried;
    const auto box = worldBox(object, X_WObj);
    Deepest deepest;
    for (std::size_t k = 0; k < fixed_.size(); ++k)
      deepest.offer(
          depthBetween(*fixed_geometry_[k], fixed_[k].X_WBox, *object.collisionGeometry(), X_WObj, box),
          "object", fixed_[k].name);
    if (scene)
      deepest.offer(scene->penetration(*object.collisionGeometry(), X_WO.inverse() * X_WObj), "object",
                    "scene");
    // A cloud's voxels stand up to their diagonal proud of its points (a scan resting on the table reaches
    // into it by that much).
    if (deepest.depth > options_.hand_penetration + std::sqrt(3.0) * object.cloudVoxelSize()) {
      depth = deepest.depth;
      found = deepest.pair;
    }
  }
  if (pair) *pair = found;
  return depth;
}

// Follows the straight hand path X_WH_start + i·step_W (i = 1..steps) from arm joints q_start, each step's IK
// solution the one nearest the previous joints; checks continuity and (options) collisions at each step.
// False with r.failure set if the path is not executable.
bool ArmGraspChecker::followPath(const ObjectModel& object, const Pose& X_WO, const Eigen::VectorXd& q_hand,
                                 const Pose& X_WH_start, const Eigen::Vector3d& step_W, int steps,
                                 const Eigen::VectorXd& q_start, const SceneObstacles* scene,
                                 bool object_in_hand, const ValidationOptions& validation,
                                 std::vector<Eigen::VectorXd>& path, ArmCheckResult& r) const {
  Eigen::VectorXd q = q_start;
  path.assign(1, q_start);
  kinematics::ArmIkOptions ik_options;
  ik_options.max_solutions = 1;
  for (int i = 1; i <= steps; ++i) {
    Pose X_WH = X_WH_start;
    X_WH.translation() += static_cast<double>(i) * step_W;
    ik_options.seed = q;
    const auto ik = kinematics::inverseKinematics(*cell_->arm, cell_->X_BT(X_WH), ik_options);
    if (!ik.solved() || (ik.solutions[0] - q).cwiseAbs().maxCoeff() > options_.max_joint_step) {
      r.failure = object_in_hand ? ArmCheckFailure::LiftUnreachable : ArmCheckFailure::ApproachUnreachable;
      return false;
    }
    q = ik.solutions[0];
    path.push_back(q);
    if (!options_.check_collisions) continue;
    std::string pair;
    const double depth =
        stepCollision(object_in_hand ? nullptr : &object, X_WO, q, q_hand, X_WH, scene, validation, pair);
    if (depth > 0.0) {
      r.failure = object_in_hand ? ArmCheckFailure::CollisionOnLift : ArmCheckFailure::CollisionOnApproach;
      r.collision = pair;
      r.penetration = depth;
      return false;
    }
  }
  return true;
}

ArmCheckResult ArmGraspChecker::check(const ObjectModel& object, const Pose& X_WO,
                                      const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                      const SceneObstacles* scene, const ValidationOptions& validation,
                                      const std::optional<Eigen::VectorXd>& q_hand_approach) const {
  ArmCheckResult r;
  const Pose X_WH = X_WO * X_OH;
  // Joint values 2π apart put every link in the same place: one of each (the one nearest the home).
  kinematics::ArmIkOptions ik_options;
  ik_options.include_turn_equivalents = false;
  const auto ik = kinematics::inverseKinematics(*cell_->arm, cell_->X_BT(X_WH), ik_options);
  if (!ik.solved()) return r;  // GraspUnreachable
  const Eigen::Vector3d approach_W = X_WH.linear() * options_.approach_axis_H;
  const int approach_steps =
      std::max(1, static_cast<int>(std::ceil(options_.approach_distance / options_.max_step)));
  const int lift_steps = std::max(1, static_cast<int>(std::ceil(options_.lift_distance / options_.max_step)));
  const Eigen::Vector3d approach_step = -approach_W * (options_.approach_distance / approach_steps);
  const Eigen::Vector3d lift_step = Eigen::Vector3d::UnitZ() * (options_.lift_distance / lift_steps);
  ArmCheckResult last;
  for (const auto& q : ik.solutions) {
    ArmCheckResult attempt;
    attempt.solutions_tried = r.solutions_tried + 1;
    r.solutions_tried = attempt.solutions_tried;
    if (options_.check_collisions) {
      std::string pair;
      const double depth = armPenetration(object, X_WO, q, scene, &pair);
      if (depth > options_.arm_penetration) {
        attempt.failure = ArmCheckFailure::ArmCollisionAtGrasp;
        attempt.collision = pair;
        attempt.penetration = depth;
        last = attempt;
        continue;
      }
    }
    std::vector<Eigen::VectorXd> back, lift;
    if (!followPath(object, X_WO, q_hand_approach.value_or(q_hand), X_WH, approach_step, approach_steps, q,
                    scene, false, validation, back, attempt) ||
        !followPath(object, X_WO, q_hand, X_WH, lift_step, lift_steps, q, scene, true, validation, lift,
                    attempt)) {
      last = attempt;
      continue;
    }
    attempt.failure = ArmCheckFailure::None;
    attempt.q_grasp = q;
    attempt.q_pregrasp = back.back();
    attempt.q_lift = lift.back();
    attempt.approach_path.assign(back.rbegin(), back.rend());
    attempt.lift_path = std::move(lift);
    return attempt;
  }
  last.solutions_tried = r.solutions_tried;
  return last;
}

}  // namespace tipgrasp::grasping

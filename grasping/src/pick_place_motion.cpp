#include "tipgrasp/grasping/pick_place_motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "detail/fingertip_offsets.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

// Largest distance from a link's origin of any point of its collision shapes, m.
double shapeExtent(const std::vector<kinematics::CollisionShape>& shapes) {
  double e = 0.0;
  for (const auto& s : shapes) {
    double r = 0.0;
    switch (s.type) {
      case kinematics::CollisionShape::Type::Box:
        r = 0.5 * s.size.norm();
        break;
      case kinematics::CollisionShape::Type::Cylinder:
        r = std::hypot(s.size.x(), 0.5 * s.size.y());
        break;
      case kinematics::CollisionShape::Type::Sphere:
        r = s.size.x();
        break;
      case kinematics::CollisionShape::Type::Mesh:
        if (s.mesh) r = s.mesh->vertices.colwise().norm().maxCoeff();
        break;
    }
    e = std::max(e, s.X_LS.translation().norm() + r);
  }
  return e;
}

// Largest distance from H's origin of any point of the hand over its whole joint range, m: each link's
// origin is at most the summed joint offsets of its chain from H.
double handRadius(const kinematics::HandModel& hand) {
  std::vector<double> reach(hand.links().size(), 0.0);
  double radius = 0.0;
  for (int j : hand.jointOrder()) {
    const auto& joint = hand.joints()[static_cast<std::size_t>(j)];
    reach[static_cast<std::size_t>(joint.child_link)] =
        reach[static_cast<std::size_t>(joint.parent_link)] + joint.X_PJ.translation().norm();
  }
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    radius = std::max(radius, reach[l] + shapeExtent(hand.links()[l].collision));
  return radius;
}

// The arm's state during planning: the fixed inputs and the counters.
class MotionPlanner {
 public:
  MotionPlanner(const ArmGraspChecker& checker, const ObjectModel& object, const Pose& X_WO,
                const SceneObstacles* scene, const ValidationOptions& validation,
                const MotionOptions& options, Rng& rng, PickPlaceMotion& motion)
      : checker_(checker),
        arm_(*checker.cell().arm),
        hand_(checker.hand()),
        object_(object),
        X_WO_(X_WO),
        scene_(scene),
        validation_(validation),
        options_(options),
        rng_(rng),
        motion_(motion),
        r_hand_(handRadius(hand_)) {}

  // The carried object's frame in H: sets the reach bound of the arm's joints with the object in the hand.
  void setCarried(const Pose& X_HO) {
    X_HO_ = X_HO;
    r_object_ = 0.0;
    for (const auto& p : boundingBoxCorners(object_)) r_object_ = std::max(r_object_, (X_HO * p).norm());
  }

  // Bound on any point's displacement per unit of |Δq_j| for arm joint j, m/rad (carried: with the object).
  Eigen::VectorXd armReach(bool carried) const {
    const int n = arm_.numJoints();
    Eigen::VectorXd R(n);
    const double tail_extent =
        checker_.cell().X_TH.translation().norm() + std::max(r_hand_, carried ? r_object_ : 0.0);
    for (int j = 0; j < n; ++j) {
      double chain = 0.0, reach = 0.0;
      for (int m = j + 1; m <= n; ++m) {
        if (m > j + 1) chain += arm_.joints()[static_cast<std::size_t>(m - 1)].X_PJ.translation().norm();
        reach = std::max(reach, chain + shapeExtent(arm_.bodies()[static_cast<std::size_t>(m)].collision));
      }
      reach = std::max(reach, chain + arm_.X_LnT().translation().norm() + tail_extent);
      R[j] =
          arm_.joints()[static_cast<std::size_t>(j)].type == kinematics::JointType::Prismatic ? 1.0 : reach;
    }
    return R;
  }

  // Same for the hand's actuated coordinates: any two points of the hand are at most 2 r_hand apart.
  Eigen::VectorXd handReach() const {
    Eigen::VectorXd R = Eigen::VectorXd::Zero(hand_.numActuated());
    for (const auto& j : hand_.joints())
      if (j.source >= 0) R[j.source] += std::abs(j.multiplier) * 2.0 * r_hand_;
    return R;
  }

  // Checks the arm along `path` (hand held at q_hand) at samples no point moves more than max_point_step
  // between; false with `pair` at the first collision.
  bool armPathClear(const kinematics::JointPath& path, const Eigen::VectorXd& q_hand, bool carried,
                    std::string& pair) {
    const int n = samples(path, armReach(carried));
    for (int i = 0; i <= n; ++i)
      if (collides(path.position(path.length() * i / std::max(1, n)), q_hand, carried, pair)) return false;
    return true;
  }

  // Checks the hand along `path` (arm at q_arm) likewise; `pad_squeeze` (m) adds to the fingertip links'
  // allowance in the object (the close drives the pads that far past their contacts by design).
  bool handPathClear(const Eigen::VectorXd& q_arm, const kinematics::JointPath& path, bool carried,
                     std::string& pair, double pad_squeeze = 0.0) {
    const int n = samples(path, handReach());
    for (int i = 0; i <= n; ++i)
      if (collides(q_arm, path.position(path.length() * i / std::max(1, n)), carried, pair, pad_squeeze))
        return false;
    return true;
  }

  bool collides(const Eigen::VectorXd& q_arm, const Eigen::VectorXd& q_hand, bool carried, std::string& pair,
                double pad_squeeze = 0.0) {
    ++motion_.collision_checks;
    const std::optional<Pose> X_HO = carried ? std::optional<Pose>(X_HO_) : std::nullopt;
    if (pad_squeeze <= 0.0)
      return checker_.motionCollision(object_, X_WO_, q_arm, q_hand, X_HO, scene_, validation_, &pair) > 0.0;
    ValidationOptions squeezed = validation_;  // only the close's checks copy the options
    squeezed.fingertip_link_penetration += pad_squeeze;
    return checker_.motionCollision(object_, X_WO_, q_arm, q_hand, X_HO, scene_, squeezed, &pair) > 0.0;
  }

  // A collision-free joint path from q_a to q_b (hand at q_hand): straight, else through vias. Null with
  // `reason` (the straight move's first collision) if none.
  std::optional<kinematics::JointPath> connect(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                                               const Eigen::VectorXd& q_hand, bool carried,
                                               std::string& reason) {
    kinematics::JointPath straight({q_a, q_b});
    if (armPathClear(straight, q_hand, carried, reason)) return straight;
    std::string ignored;
    for (int attempt = 0; attempt < options_.via_attempts; ++attempt) {
      ++motion_.vias_tried;
      std::vector<Eigen::VectorXd> waypoints{q_a};
      if (attempt == 0) {
        const auto up_a = raised(q_a), up_b = raised(q_b);
        if (!up_a || !up_b) continue;
        waypoints.push_back(*up_a);
        waypoints.push_back(*up_b);
      } else {
        Eigen::VectorXd v(arm_.numJoints());
        for (int j = 0; j < v.size(); ++j) v[j] = rng_.uniform(arm_.lowerLimits()[j], arm_.upperLimits()[j]);
        if (collides(v, q_hand, carried, ignored)) continue;
        waypoints.push_back(v);
      }
      waypoints.push_back(q_b);
      kinematics::JointPath path(waypoints);
      if (withinLimits(path) && armPathClear(path, q_hand, carried, ignored)) return path;
    }
    return std::nullopt;
  }

  // The arm's joints with the hand raised by via_height over its pose at q (the IK solution nearest q).
  std::optional<Eigen::VectorXd> raised(const Eigen::VectorXd& q) const {
    Pose X_WH = checker_.cell().X_WH(q);
    X_WH.translation().z() += options_.via_height;
    kinematics::ArmIkOptions o;
    o.seed = q;
    o.max_solutions = 1;
    const auto ik = kinematics::inverseKinematics(arm_, checker_.cell().X_BT(X_WH), o);
    if (!ik.solved()) return std::nullopt;
    return ik.solutions[0];
  }

  // Arm configurations that hold the carried object over the bin's centre, its lowest point drop_clearance
  // over the rim: the lift's hand orientation turned about W's z in steps of 45°, nearest solutions first.
  std::vector<std::pair<Eigen::VectorXd, Pose>> dropConfigurations(const Eigen::VectorXd& q_lift) const {
    const auto& cell = checker_.cell();
    const Pose X_WH_lift = cell.X_WH(q_lift);
    const Pose X_WObj = X_WH_lift * X_HO_;
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& p : boundingBoxCorners(object_)) lowest = std::min(lowest, (X_WObj * p).z());
    const Eigen::Vector3d com_W = X_WObj * object_.centerOfMass();
    const Eigen::Vector3d bin_W = cell.bin.X_WBin.translation();
    const double rim = bin_W.z() + cell.bin.size.z();
    const Eigen::Vector3d target(bin_W.x(), bin_W.y(), com_W.z() + (rim + options_.drop_clearance - lowest));
    std::vector<std::pair<Eigen::VectorXd, Pose>> out;
    for (double yaw : {0.0, 0.25, -0.25, 0.5, -0.5, 0.75, -0.75, 1.0}) {
      Pose turn = Pose::Identity();
      turn.linear() = Eigen::AngleAxisd(yaw * std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      turn.translation() = target - turn.linear() * com_W;  // com_W ↦ target
      kinematics::ArmIkOptions o;
      o.seed = q_lift;
      o.include_turn_equivalents = false;
      o.max_solutions = 2;
      const auto ik = kinematics::inverseKinematics(arm_, cell.X_BT(turn * X_WH_lift), o);
      for (const auto& q : ik.solutions) out.emplace_back(q, turn * X_WH_lift);
    }
    return out;
  }

  // A carry that keeps the hand level, so that gravity keeps its direction in the hand: up to the higher of
  // the lift's and the drop's heights, across to over the drop while turning about W's z, down to the drop;
  // IK points every 2 cm and 3°, each nearest the last. Null (with `reason`) if the IK leaves its branch or
  // the path collides.
  std::optional<kinematics::JointPath> levelCarry(const Eigen::VectorXd& q_lift, const Pose& X_WH_drop,
                                                  const Eigen::VectorXd& q_hand, std::string& reason) {
    const Pose X_WH_lift = checker_.cell().X_WH(q_lift);
    const Eigen::Matrix3d turn = X_WH_drop.linear() * X_WH_lift.linear().transpose();
    if (std::abs(turn(2, 2) - 1.0) > 1e-9) return std::nullopt;  // not a turn about z
    const double yaw = std::atan2(turn(1, 0), turn(0, 0));
    const Eigen::Vector3d a = X_WH_lift.translation(), d = X_WH_drop.translation();
    const double h = std::max(a.z(), d.z());
    const std::vector<Eigen::Vector3d> corners{a, {a.x(), a.y(), h}, {d.x(), d.y(), h}, d};
    std::vector<Eigen::VectorXd> waypoints{q_lift};
    kinematics::ArmIkOptions o;
    o.max_solutions = 1;
    for (std::size_t leg = 0; leg + 1 < corners.size(); ++leg) {
      const Eigen::Vector3d step = corners[leg + 1] - corners[leg];
      const double leg_yaw = leg == 1 ? yaw : 0.0, yaw_before = leg < 2 ? 0.0 : yaw;
      const int n = static_cast<int>(std::ceil(std::max(step.norm() / 0.02, std::abs(leg_yaw) / 0.05)));
      for (int k = 1; k <= n; ++k) {
        const double t = static_cast<double>(k) / n;
        Pose X = Pose::Identity();
        X.linear() =
            Eigen::AngleAxisd(yaw_before + t * leg_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
            X_WH_lift.linear();
        X.translation() = corners[leg] + t * step;
        o.seed = waypoints.back();
        const auto ik = kinematics::inverseKinematics(arm_, checker_.cell().X_BT(X), o);
        if (!ik.solved() ||
            (ik.solutions[0] - waypoints.back()).cwiseAbs().maxCoeff() > checker_.options().max_joint_step) {
          reason = "the level carry leaves its inverse-kinematics branch";
          return std::nullopt;
        }
        waypoints.push_back(ik.solutions[0]);
      }
    }
    kinematics::JointPath path(waypoints);
    if (!withinLimits(path) || !armPathClear(path, q_hand, true, reason)) return std::nullopt;
    return path;
  }

  bool withinLimits(const kinematics::JointPath& path) const {
    const int n = 8 * std::max(1, path.numPieces());
    for (int i = 0; i <= n; ++i) {
      const Eigen::VectorXd q = path.position(path.length() * i / n);
      if ((q.array() < arm_.lowerLimits().array() - 1e-9).any() ||
          (q.array() > arm_.upperLimits().array() + 1e-9).any())
        return false;
    }
    return true;
  }

 private:
  int samples(const kinematics::JointPath& path, const Eigen::VectorXd& reach) const {
    const double bound = reach.dot(path.maxAbsDerivative()) * path.length();
    return std::max(1, static_cast<int>(std::ceil(bound / options_.max_point_step)));
  }

  const ArmGraspChecker& checker_;
  const kinematics::ArmModel& arm_;
  const kinematics::HandModel& hand_;
  const ObjectModel& object_;
  Pose X_WO_;
  const SceneObstacles* scene_;
  const ValidationOptions& validation_;
  const MotionOptions& options_;
  Rng& rng_;
  PickPlaceMotion& motion_;
  Pose X_HO_ = Pose::Identity();
  double r_hand_ = 0.0, r_object_ = 0.0;
};

}  // namespace

void checkMotionOptions(const MotionOptions& o) {
  requireOption(o.max_point_step > 0.0, "MotionOptions.max_point_step", "m > 0", o.max_point_step);
  requireOption(o.squeeze >= 0.0, "MotionOptions.squeeze", "m >= 0", o.squeeze);
  requireOption(o.release_opening > 0.0, "MotionOptions.release_opening", "m > 0", o.release_opening);
  requireOption(o.drop_clearance >= 0.0, "MotionOptions.drop_clearance", "m >= 0", o.drop_clearance);
  requireOption(o.via_attempts >= 0, "MotionOptions.via_attempts", ">= 0", o.via_attempts);
  requireOption(o.via_height > 0.0, "MotionOptions.via_height", "m > 0", o.via_height);
  requireOption(o.speed_scale > 0.0 && o.speed_scale <= 1.0, "MotionOptions.speed_scale", "in (0, 1]",
                o.speed_scale);
  requireOption(o.fingertip_tolerance > 0.0, "MotionOptions.fingertip_tolerance", "m > 0",
                o.fingertip_tolerance);
}

Json toJson(const MotionOptions& o) {
  return Json{{"max_point_step_m", o.max_point_step},   {"squeeze_m", o.squeeze},
              {"release_opening_m", o.release_opening}, {"drop_clearance_m", o.drop_clearance},
              {"via_attempts", o.via_attempts},         {"via_height_m", o.via_height},
              {"speed_scale", o.speed_scale},           {"fingertip_tolerance_m", o.fingertip_tolerance},
              {"level_carry_only", o.level_carry_only}};
}

const char* toString(MotionStatus s) {
  switch (s) {
    case MotionStatus::Planned:
      return "planned";
    case MotionStatus::GraspNotExecutable:
      return "grasp_not_executable";
    case MotionStatus::HomeInCollision:
      return "home_in_collision";
    case MotionStatus::NoPathToPregrasp:
      return "no_path_to_pregrasp";
    case MotionStatus::CloseUnreachable:
      return "close_unreachable";
    case MotionStatus::BinUnreachable:
      return "bin_unreachable";
    case MotionStatus::NoPathToBin:
      return "no_path_to_bin";
    case MotionStatus::ReleaseUnreachable:
      return "release_unreachable";
  }
  return "unknown";
}

double PickPlaceMotion::duration() const {
  double d = 0.0;
  for (const auto& s : segments) d += s.duration();
  return d;
}

double PickPlaceMotion::segmentStart(int i) const {
  double t = 0.0;
  for (int k = 0; k < i && k < static_cast<int>(segments.size()); ++k) t += segments[k].duration();
  return t;
}

MotionSample PickPlaceMotion::at(double t) const {
  MotionSample out;
  if (segments.empty()) return out;
  double start = 0.0;
  std::size_t i = 0;
  while (i + 1 < segments.size() && t > start + segments[i].duration()) start += segments[i++].duration();
  const double local = std::clamp(t - start, 0.0, segments[i].duration());
  out.segment = static_cast<int>(i);
  out.q_arm = segments[i].arm.position(local);
  out.q_hand = segments[i].hand.position(local);
  out.qd_arm = segments[i].arm.velocity(local);
  out.qd_hand = segments[i].hand.velocity(local);
  return out;
}

namespace {

MotionSegment armSegment(const std::string& name, kinematics::JointPath path, const Eigen::VectorXd& q_hand,
                         const kinematics::ArmModel& arm, bool carried, double scale) {
  kinematics::JointTrajectory a(std::move(path), scale * arm.velocityLimits(),
                                scale * scale * arm.accelerationLimits());
  auto h = kinematics::JointTrajectory::hold(q_hand, a.duration());
  return MotionSegment{name, std::move(a), std::move(h), carried};
}

MotionSegment handSegment(const std::string& name, const Eigen::VectorXd& q_arm, const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, const kinematics::HandModel& hand, bool carried) {
  kinematics::JointTrajectory h(kinematics::JointPath({from, to}), hand.velocityLimits(),
                                hand.accelerationLimits());
  auto a = kinematics::JointTrajectory::hold(q_arm, h.duration());
  return MotionSegment{name, std::move(a), std::move(h), carried};
}

PickPlaceMotion failed(PickPlaceMotion m, MotionStatus status, const std::string& reason) {
  m.status = status;
  m.reason = reason;
  m.segments.clear();
  return m;
}

}  // namespace

namespace {

// The carry from the lift's top q_lift to a drop pose over the bin, object in the hand at q_hand: to the
// drop configurations clear of the cell, a level carry to any of them first (a joint-space carry turns the
// hand, and gravity then loads the grasp in directions the lift did not test: the crayon box slipped out in
// 5 of 6 such carries at one placement, none of the level ones), else (unless level_carry_only) any
// collision-free joint path. Null with `reason`, and `any_clear` saying whether a drop pose was clear.
std::optional<kinematics::JointPath> carryToBin(MotionPlanner& planner, const Eigen::VectorXd& q_lift,
                                                const Eigen::VectorXd& q_hand, const MotionOptions& options,
                                                PickPlaceMotion& m, bool& any_clear, std::string& reason) {
  reason = "no inverse-kinematics solution over the bin";
  std::string pair;
  std::vector<std::pair<Eigen::VectorXd, Pose>> drops;
  for (auto& drop : planner.dropConfigurations(q_lift)) {
    if (planner.collides(drop.first, q_hand, true, pair)) {
      if (drops.empty()) reason = "over the bin: " + pair;
      continue;
    }
    drops.push_back(std::move(drop));
  }
  any_clear = !drops.empty();
  for (const auto& [q_drop, X_WH_drop] : drops)
    if (auto path = planner.levelCarry(q_lift, X_WH_drop, q_hand, pair)) {
      m.level_carry = true;
      return path;
    }
  if (options.level_carry_only) {
    if (any_clear) reason = "no level carry: " + pair;
    return std::nullopt;
  }
  for (const auto& drop : drops) {
    if (auto path = planner.connect(q_lift, drop.first, q_hand, true, pair)) return path;
    reason = pair;
  }
  return std::nullopt;
}

}  // namespace

PickPlaceMotion planPickAndPlace(const ArmGraspChecker& checker, const ObjectModel& object, const Pose& X_WO,
                                 const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                 const std::vector<Contact>& contacts, const SceneObstacles* scene,
                                 const ValidationOptions& validation, const MotionOptions& options,
                                 Rng& rng) {
  checkMotionOptions(options);
  const auto start = std::chrono::steady_clock::now();
  const auto check = checker.check(object, X_WO, q_hand, X_OH, scene, validation,
                                   approachPreshape(checker.hand(), object, q_hand, X_OH, contacts, options));
  auto m =
      planPickAndPlace(checker, object, X_WO, q_hand, X_OH, contacts, check, scene, validation, options, rng);
  m.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

PickPlaceMotion planPickAndPlace(const ArmGraspChecker& checker, const ObjectModel& object, const Pose& X_WO,
                                 const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                 const std::vector<Contact>& contacts, const ArmCheckResult& arm_check,
                                 const SceneObstacles* scene, const ValidationOptions& validation,
                                 const MotionOptions& options, Rng& rng) {
  checkMotionOptions(options);
  const auto start = std::chrono::steady_clock::now();
  const auto& hand = checker.hand();
  const auto& arm = *checker.cell().arm;
  if (static_cast<int>(contacts.size()) != hand.numFingertips())
    throw InvalidArgument(describeMismatch("planPickAndPlace contacts",
                                           std::to_string(hand.numFingertips()) + " (one per fingertip)",
                                           std::to_string(contacts.size())));
  PickPlaceMotion m;
  auto finish = [&](PickPlaceMotion r) {
    r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  };
  m.q_hand_grasp = q_hand;
  m.X_HO = X_OH.inverse();
  m.arm_check = arm_check;
  if (!m.arm_check.executable()) {
    std::string why = toString(m.arm_check.failure);
    if (!m.arm_check.collision.empty()) why += ": " + m.arm_check.collision;
    return finish(failed(std::move(m), MotionStatus::GraspNotExecutable, why));
  }
  MotionPlanner planner(checker, object, X_WO, scene, validation, options, rng, m);
  planner.setCarried(m.X_HO);
  const Eigen::VectorXd q_home = arm.homeConfiguration();
  const Eigen::VectorXd q_open = hand.openConfiguration();
  std::string pair;
  if (planner.collides(q_home, q_open, false, pair))
    return finish(failed(std::move(m), MotionStatus::HomeInCollision, pair));
  // Close and release targets: fingertips along the contact normals from where they are at the grasp.
  const auto squeezed = detail::moveFingertipsAlongNormals(hand, q_hand, X_OH, contacts, -options.squeeze);
  if (squeezed.residual > options.fingertip_tolerance)
    return finish(failed(std::move(m), MotionStatus::CloseUnreachable, "fingers at their limits"));
  const Eigen::VectorXd& close = squeezed.q;
  // The release and the approach's pre-shape (approachPreshape).
  const auto release = approachPreshape(hand, object, q_hand, X_OH, contacts, options);
  if (!release)
    return finish(failed(std::move(m), MotionStatus::ReleaseUnreachable, "fingers at their limits"));
  m.q_hand_close = close;
  m.q_hand_release = *release;

  const auto& check = m.arm_check;
  // The hand approaches pre-shaped with its fingertips backed off along the contact normals (the release's
  // opening) and closes at the grasp: fingers that swept in at Θ would push the object with the links that
  // the validation lets touch it.
  const Eigen::VectorXd& q_pre = *release;
  if (planner.collides(q_home, q_pre, false, pair) ||
      !planner.handPathClear(q_home, kinematics::JointPath({q_open, q_pre}), false, pair))
    return finish(failed(std::move(m), MotionStatus::HomeInCollision, "preshape: " + pair));
  m.segments.push_back(handSegment("preshape", q_home, q_open, q_pre, hand, false));
  const auto to_pre = planner.connect(q_home, check.q_pregrasp, q_pre, false, pair);
  if (!to_pre) return finish(failed(std::move(m), MotionStatus::NoPathToPregrasp, pair));
  m.segments.push_back(armSegment("to_pregrasp", *to_pre, q_pre, arm, false, options.speed_scale));
  kinematics::JointPath approach(check.approach_path);
  if (!planner.armPathClear(approach, q_pre, false, pair))
    return finish(failed(std::move(m), MotionStatus::GraspNotExecutable, "collision_on_approach: " + pair));
  m.segments.push_back(armSegment("approach", approach, q_pre, arm, false, options.speed_scale));
  if (!planner.handPathClear(check.q_grasp, kinematics::JointPath({q_pre, close}), false, pair,
                             options.squeeze))
    return finish(failed(std::move(m), MotionStatus::CloseUnreachable, pair));
  m.segments.push_back(handSegment("close", check.q_grasp, q_pre, close, hand, true));
  kinematics::JointPath lift(check.lift_path);
  if (!planner.armPathClear(lift, close, true, pair))
    return finish(failed(std::move(m), MotionStatus::GraspNotExecutable, "collision_on_lift: " + pair));
  m.segments.push_back(armSegment("lift", lift, close, arm, true, options.speed_scale));

  std::string bin_reason;
  bool any_clear = false;
  const auto to_bin = carryToBin(planner, check.q_lift, close, options, m, any_clear, bin_reason);
  if (!to_bin)
    return finish(failed(std::move(m), any_clear ? MotionStatus::NoPathToBin : MotionStatus::BinUnreachable,
                         bin_reason));
  m.segments.push_back(armSegment("to_bin", *to_bin, close, arm, true, options.speed_scale));
  const Eigen::VectorXd q_drop = to_bin->waypoints().back();
  if (!planner.handPathClear(q_drop, kinematics::JointPath({close, *release}), true, pair))
    return finish(failed(std::move(m), MotionStatus::ReleaseUnreachable, pair));
  m.segments.push_back(handSegment("release", q_drop, close, *release, hand, true));
  m.status = MotionStatus::Planned;
  return finish(std::move(m));
}

Json toJson(const PickPlaceMotion& m) {
  Json segments = Json::array();
  for (const auto& s : m.segments)
    segments.push_back(
        Json{{"name", s.name},
             {"duration_s", s.duration()},
             {"waypoints", std::max(s.arm.path().waypoints().size(), s.hand.path().waypoints().size())},
             {"object_in_hand", s.object_in_hand}});
  std::size_t waypoints = 0;
  for (const auto& s : m.segments) waypoints += s.arm.path().waypoints().size();
  return Json{{"status", toString(m.status)},
              {"reason", m.reason},
              {"duration_s", m.duration()},
              {"waypoints", waypoints},
              {"segments", segments},
              {"collision_checks", m.collision_checks},
              {"vias_tried", m.vias_tried},
              {"level_carry", m.level_carry},
              {"q_hand_grasp", tipgrasp::toJson(m.q_hand_grasp)},
              {"time_s", m.time_s}};
}

}  // namespace tipgrasp::grasping

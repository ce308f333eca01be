#pragma once
/// Simulated execution in MuJoCo (2.2): the cell's table, bin and obstacles, the arm and the hand built from
/// their models (collision boxes as geoms, the hand's mimic joints as joint equalities), and each object as
/// a free body with its mesh (MuJoCo collides a mesh as its convex hull). The arm follows the motion's joint
/// trajectory exactly (a stiff, position-controlled industrial arm: its joints are set each step); the
/// hand's actuated joints are position servos with torque limits, so the grip force comes from closing past
/// the contacts (MotionOptions::squeeze). Deterministic: the same request gives the same result.
///
/// Units: metres, radians, seconds, kilograms, newtons.

#include <memory>
#include <string>

#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/robot_io/executor.hpp"

namespace tipgrasp::robot_io {

struct PhysicsOptions {
  /// Integration step, s (> 0). Default 0.001.
  double timestep = 0.001;
  /// Coulomb friction between the fingers and the object, and the object and the table (≥ 0): the μ of Q1
  /// (GraspQualityOptions::friction_coefficient). Default 1.0.
  double friction = 1.0;
  /// The density of objects whose mass is unknown (ObjectModel::mass), kg/m³ (> 0); their mass is that times
  /// their convex hull's volume. Default 400 (a packaged good).
  double density = 400.0;
  /// The hand's servo stiffness, N·m/rad (> 0), and each actuated joint's torque limit, N·m (> 0).
  /// Defaults 200 and 2.0.
  double hand_stiffness = 500.0;
  double hand_torque_limit = 2.0;
  /// The hand's collision boxes bound its links' meshes from outside; the planner's validation lets them
  /// penetrate the object by its allowances. In physics each hand box shrinks by the same allowance per
  /// side, m (≥ 0): the fingertip links' (ValidationOptions::fingertip_link_penetration, default 0.005) and
  /// the others' (other_link_penetration, default 0.003).
  double fingertip_link_erosion = 0.005;
  double other_link_erosion = 0.003;
  /// Each fingertip's pad: a sphere of this radius touching the pad's contact point from inside the link,
  /// m (> 0); the planner's point contact. Default 0.005.
  double pad_radius = 0.005;
  /// Rolling resistance of the table, the bin and the obstacles against the objects, m (≥ 0): their
  /// contacts get MuJoCo's condim 6 with this rolling friction (the fingertips' stay point contacts with
  /// sliding friction, as Q1 assumes). Without it a ball rolled 8 mm while the arm moved to the pre-grasp,
  /// before any finger closed, and 0 of 6 ball picks succeeded at `tipgrasp execute --object ball --seed
  /// 1..6`; with it, 6 of 6. Default 0.0005 (a tennis ball's rolling resistance, about 0.015, times its
  /// radius).
  double rolling_friction = 0.0005;
  /// Contact time constant, s (≥ 2 timesteps): MuJoCo's solref[0]. Default 0.004.
  double contact_time_constant = 0.004;
  /// Time to settle after the release, s (≥ 0). Default 1.0.
  double settle_time = 1.0;
  /// The object counts as pushed before contact beyond this displacement, m (> 0). Default 0.01.
  double push_tolerance = 0.01;
  /// The object counts as slipped out of the hand beyond this displacement in the hand frame, m (> 0).
  /// Default 0.03.
  double slip_tolerance = 0.03;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkPhysicsOptions(const PhysicsOptions& options);
Json toJson(const PhysicsOptions& options);

/// Immutable; execute() is const and thread-safe (each call builds its own MuJoCo model and data).
class MujocoExecutor : public Executor {
 public:
  /// `cell` must carry an arm; `hand` must outlive the executor.
  MujocoExecutor(std::shared_ptr<const kinematics::Cell> cell, const kinematics::HandModel& hand,
                 const PhysicsOptions& options = {});
  std::string name() const override { return "sim"; }
  ExecutionResult execute(const ExecutionRequest& request) const override;

  /// The MJCF text of the scene for `request` (for inspection and for the tests).
  std::string sceneXml(const ExecutionRequest& request) const;

 private:
  std::shared_ptr<const kinematics::Cell> cell_;
  const kinematics::HandModel* hand_;
  PhysicsOptions options_;
};

}  // namespace tipgrasp::robot_io

// The Toblerone bar on the table, lying on a rectangular face or standing on its triangular end: which
// fingertip grasps of the SDH exist on it, and which of those the arm can execute and physics holds.
//
// Lying flat: every pinch across the ridge (fingers 0 and 2 on one slanted face `spacing` apart along the
// bar, the thumb on the other between them, at heights `t` of the face's height), fitted from seeded random
// starts with the table in the scene; the validation's refusals are counted. Standing: the same pinch on two
// of its (now vertical) faces 3 cm above the bar's middle (each ordered pair of faces, STARTS/6 starts each),
// through the arm check with the closed hand and with the pre-shaped one (grasping::approachPreshape), the
// pick-and-place motion, and MuJoCo (the first two executable grasps of each placement).
//
// usage: toblerone_rests [STARTS_PER_TRIPLE=300] [PLACEMENTS=3]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/hand_pose_fit.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/placement.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

// The prism of primitive_shapes (triangle of side s in the xz-plane, centroid at the origin, along y):
// the contact at height share t ∈ [0, 1] of slanted face `side` (+1: x > 0, −1: x < 0), at y.
Contact slantedFace(double s, int side, double t, double y) {
  const double h = s * std::sqrt(3.0) / 2;
  Contact c;
  c.p = Eigen::Vector3d(side * s / 2 * (1 - t), y, -h / 3 + h * t);
  c.n = Eigen::Vector3d(side * std::sqrt(3.0) / 2, 0.0, 0.5);
  return c;
}

struct Fits {
  std::vector<std::pair<Eigen::VectorXd, Pose>> valid;
  std::map<std::string, int> refused;
};

// Fits from `starts` seeded random hand configurations to the contacts, validated with `scene`.
Fits fit(const kinematics::HandModel& hand, const GraspValidator& validator, const ObjectModel& object,
         const std::vector<Contact>& c, const SceneObstacles& scene, int starts, Rng& rng) {
  Fits out;
  kinematics::HandData data(hand);
  for (int k = 0; k < starts; ++k) {
    Eigen::VectorXd q0(hand.numActuated());
    for (Eigen::Index j = 0; j < q0.size(); ++j)
      q0[j] = rng.uniform(hand.lowerLimits()[j], hand.upperLimits()[j]);
    const auto tips = kinematics::fingertipContacts(hand, q0, data);
    const auto g = refineGrasp(hand, q0, fitHandPose(tips, c, 0.005), c);
    const auto r = validator.validate(object, g.q, g.X_OH, c, ValidationOptions{}, &scene);
    if (r.valid())
      out.valid.emplace_back(g.q, g.X_OH);
    else
      ++out.refused[toString(r.failure)];
  }
  return out;
}

void print(const std::map<std::string, int>& counts) {
  for (const auto& [k, v] : counts) std::printf("    %-40s %d\n", k.c_str(), v);
}

}  // namespace

int main(int argc, char** argv) {
  const int starts = argc > 1 ? std::atoi(argv[1]) : 300;
  const int placements = argc > 2 ? std::atoi(argv[2]) : 3;
  const auto cell = std::make_shared<const kinematics::Cell>(kinematics::loadCell(apps::defaultCellFile()));
  const auto hand = kinematics::HandModel::fromUrdfFile(cell->hand_urdf);
  const kinematics::SelfCollisionChecker self(hand);
  const GraspValidator validator(hand, self);
  const ArmGraspChecker arm(cell, hand, validator);
  const robot_io::MujocoExecutor executor(cell, hand);
  const ObjectModel bar = apps::loadObjectArgument("toblerone", std::nullopt);
  const double s = bar.size().x();
  Rng rng(1);

  // Lying on a rectangular face (the prism's bottom face z = −h/3 on the table).
  Pose X_WO_flat = Pose::Identity();
  X_WO_flat.translation() = Eigen::Vector3d(0.5, 0.0, -bar.boundingBoxMin().z());
  const auto table_flat = tableOnlyScene(X_WO_flat);
  std::map<std::string, int> flat_refused;
  int flat_fits = 0, flat_valid = 0;
  for (double t_fingers : {0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.95})
    for (double t_thumb : {0.2, 0.5, 0.8, 0.9, 0.95})
      for (double spacing : {0.04, 0.066, 0.08}) {
        const std::vector<Contact> c = {slantedFace(s, 1, t_fingers, -spacing / 2),
                                        slantedFace(s, -1, t_thumb, 0.0),
                                        slantedFace(s, 1, t_fingers, spacing / 2)};
        const auto f = fit(hand, validator, bar, c, *table_flat, starts, rng);
        flat_fits += starts;
        flat_valid += static_cast<int>(f.valid.size());
        for (const auto& [k, v] : f.refused) flat_refused[k] += v;
      }
  std::printf("lying flat: ridge pinches, %d fits, %d hand-valid with the table; refused:\n", flat_fits,
              flat_valid);
  print(flat_refused);

  // Standing on its end: the pinch on faces 1 (fingers) and 2 (thumb), 3 cm above the bar's middle.
  std::map<std::string, int> outcomes;
  int standing_valid = 0;
  for (int p = 0; p < placements; ++p) {
    const Pose X_WO = apps::seededPlacement(bar, *cell, 1000 + static_cast<std::uint64_t>(p));
    const auto table = tableOnlyScene(X_WO);
    const double y0 = 0.03;
    // The centre of rectangular face k at y: 0 the bottom (z = −h/3), 1 and 2 the slanted ones.
    auto face = [&](int k, double y) {
      if (k > 0) return slantedFace(s, k == 1 ? 1 : -1, 0.5, y);
      Contact c;
      c.p = Eigen::Vector3d(0.0, y, -s * std::sqrt(3.0) / 6);
      c.n = -Eigen::Vector3d::UnitZ();
      return c;
    };
    std::vector<std::pair<Eigen::VectorXd, Pose>> valid;
    std::vector<std::vector<Contact>> contacts;
    for (int fingers = 0; fingers < 3; ++fingers)
      for (int thumb = 0; thumb < 3; ++thumb) {
        if (thumb == fingers) continue;
        const std::vector<Contact> c = {face(fingers, y0 - 0.033), face(thumb, y0),
                                        face(fingers, y0 + 0.033)};
        const auto f = fit(hand, validator, bar, c, *table, starts / 6, rng);
        for (const auto& g : f.valid) {
          valid.push_back(g);
          contacts.push_back(c);
        }
      }
    standing_valid += static_cast<int>(valid.size());
    int executed = 0;
    for (std::size_t g = 0; g < valid.size(); ++g) {
      const auto& [q, X_OH] = valid[g];
      const auto& c = contacts[g];
      const auto closed = arm.check(bar, X_WO, q, X_OH, table.get());
      ++outcomes[std::string("closed hand: ") +
                 (closed.executable() ? "executable" : toString(closed.failure))];
      const auto pre = approachPreshape(hand, bar, q, X_OH, c, MotionOptions{});
      const auto check = arm.check(bar, X_WO, q, X_OH, table.get(), ValidationOptions{}, pre);
      ++outcomes[std::string("pre-shaped: ") + (check.executable() ? "executable" : toString(check.failure))];
      if (!check.executable() || executed >= 2) continue;
      const auto m = planPickAndPlace(arm, bar, X_WO, q, X_OH, c, check, table.get(), ValidationOptions{},
                                      MotionOptions{}, rng);
      ++outcomes[std::string("motion: ") + toString(m.status)];
      if (!m.planned()) continue;
      robot_io::ExecutionRequest request;
      request.target.object = &bar;
      request.target.X_WO = X_WO;
      request.motion = &m;
      const auto e = executor.execute(request);
      ++executed;
      ++outcomes[std::string("physics: ") + robot_io::toString(e.outcome)];
      std::printf("standing p%d: %s (lift slip %.1f mm, carry slip %.1f mm) %s\n", p,
                  robot_io::toString(e.outcome), 1000 * e.lift_slip, 1000 * e.carry_slip, e.reason.c_str());
    }
  }
  std::printf("standing: %d placements, %d hand-valid side pinches:\n", placements, standing_valid);
  print(outcomes);
  return 0;
}

#pragma once
// A short pick-and-place motion of seven segments for the SDH on the KR5 around its home pose (about 3 s
// on the emulated devices): for the hardware executor's tests and the fault-stop bench.
#include <cmath>
#include <initializer_list>

#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::robot_io::test {

inline Eigen::VectorXd degrees(std::initializer_list<double> d) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(d.size()));
  Eigen::Index i = 0;
  for (const double x : d) q[i++] = x * M_PI / 180.0;
  return q;
}

// The fingers' pre-shape and close (SDH axes, deg); the distal axes 2, 4, 6 meet the "object" at 25 deg.
inline const Eigen::VectorXd kPreshape = degrees({10, -10, 15, -10, 15, -10, 15});
inline const Eigen::VectorXd kClose = degrees({10, 0, 30, 0, 30, 0, 30});

// A pick-and-place of seven segments, the arm's around its home pose.
inline grasping::PickPlaceMotion shortPickAndPlace(const kinematics::Cell& cell,
                                                   const kinematics::HandModel& hand) {
  const auto& arm = *cell.arm;
  const Eigen::VectorXd a0 = arm.homeConfiguration();
  const Eigen::VectorXd a1 = a0 + degrees({15, 6, -6, 12, 9, -18});
  const Eigen::VectorXd a2 = a1 + degrees({0, 5, -4, 0, 3, 0});
  const Eigen::VectorXd a3 = a0 + degrees({-18, 3, -3, -12, 6, 18});
  auto armMove = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    return kinematics::JointTrajectory(kinematics::JointPath({from, to}), 0.5 * arm.velocityLimits(),
                                       0.25 * arm.accelerationLimits());
  };
  auto handMove = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    return kinematics::JointTrajectory(kinematics::JointPath({from, to}), hand.velocityLimits(),
                                       hand.accelerationLimits());
  };
  using kinematics::JointTrajectory;
  grasping::PickPlaceMotion m;
  m.status = grasping::MotionStatus::Planned;
  const Eigen::VectorXd open = hand.openConfiguration();
  auto hold = [](const Eigen::VectorXd& q, const JointTrajectory& other) {
    return JointTrajectory::hold(q, other.duration());
  };
  auto add = [&](const char* name, JointTrajectory arm_tr, JointTrajectory hand_tr, bool in_hand) {
    m.segments.push_back({name, std::move(arm_tr), std::move(hand_tr), in_hand});
  };
  auto h = handMove(open, kPreshape);
  add("preshape", hold(a0, h), h, false);
  auto a = armMove(a0, a1);
  add("to_pregrasp", a, hold(kPreshape, a), false);
  a = armMove(a1, a2);
  add("approach", a, hold(kPreshape, a), false);
  h = handMove(kPreshape, kClose);
  add("close", hold(a2, h), h, false);
  a = armMove(a2, a1);
  add("lift", a, hold(kClose, a), true);
  a = armMove(a1, a3);
  add("to_bin", a, hold(kClose, a), true);
  h = handMove(kClose, kPreshape);
  add("release", hold(a3, h), h, false);
  m.q_hand_grasp = kClose;
  m.q_hand_close = kClose;
  m.q_hand_release = kPreshape;
  return m;
}

}  // namespace tipgrasp::robot_io::test

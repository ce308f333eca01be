#pragma once
/// Analytic kinematics of 6-axis arms with an ortho-parallel basis and a spherical wrist (OPW: Brandstötter,
/// Angerer, Hofbaur 2014). Frames: the arm's base frame B and the OPW tool frame O (z along the last axis).
/// Units: metres, radians.

#include <Eigen/Core>
#include <array>

#include "tipgrasp/core/types.hpp"

namespace tipgrasp::kinematics {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The seven OPW lengths (m) and the map to the arm's joint values: the formulas use
/// q'_i = sign_corrections[i] · q_i − offsets[i].
struct OpwParameters {
  double a1 = 0.0, a2 = 0.0, b = 0.0;
  double c1 = 0.0, c2 = 0.0, c3 = 0.0, c4 = 0.0;
  Vector6d offsets = Vector6d::Zero();
  Vector6d sign_corrections = Vector6d::Ones();  ///< each +1 or −1
};

/// The tool frame O in B for the joint values q.
Pose opwForward(const OpwParameters& p, const Vector6d& q);

/// The candidate solutions of one OPW inverse: 8 joint vectors (shoulder front/back × elbow up/down × wrist
/// flip), angles in (−π, π]. A branch the pose cannot reach (elbow beyond its span) is marked invalid.
/// At a wrist singularity (sin q5' = 0) joint 4 takes `q4_singular` (rad, arm convention) and joint 6 the
/// rest; over the shoulder (wrist centre on axis 1) joint 1 takes `q1_singular`.
struct OpwSolutions {
  std::array<Vector6d, 8> q;
  std::array<bool, 8> valid{};
};
OpwSolutions opwInverse(const OpwParameters& p, const Pose& X_BO, double q1_singular = 0.0,
                        double q4_singular = 0.0);

}  // namespace tipgrasp::kinematics

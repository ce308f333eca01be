#pragma once
/// Joint-space paths and their time parametrization.
///
/// A JointPath is a C¹ curve q(s) through waypoints: piecewise cubic Hermite (Catmull–Rom tangents), s the
/// cumulative chord length between waypoints (rad for revolute joints); two waypoints give a straight line.
/// A JointTrajectory runs a JointPath from rest to rest with a trapezoidal profile in s whose peak speed and
/// acceleration keep every joint within its velocity and acceleration limits everywhere on the path:
/// |q̇_j| = |q'_j| ṡ ≤ v_j and |q̈_j| ≤ |q''_j| ṡ² + |q'_j| |s̈| ≤ a_j, with the exact maxima of |q'_j| and
/// |q''_j| over each cubic piece. Units: rad (m), s.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace tipgrasp::kinematics {

class JointPath {
 public:
  /// Throws InvalidArgument for no waypoints, waypoints of different sizes or non-finite entries.
  /// Consecutive equal waypoints are merged.
  explicit JointPath(const std::vector<Eigen::VectorXd>& waypoints);

  int numJoints() const { return static_cast<int>(waypoints_.front().size()); }
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }
  /// The path parameter's range [0, length()]: the summed chord lengths, rad.
  double length() const { return knots_.back(); }
  /// q(s), q'(s) = dq/ds, q''(s); s is clamped to [0, length()].
  Eigen::VectorXd position(double s) const;
  Eigen::VectorXd derivative(double s) const;
  Eigen::VectorXd secondDerivative(double s) const;
  /// The largest |q'_j| and |q''_j| over the whole path, per joint (exact for cubic pieces).
  Eigen::VectorXd maxAbsDerivative() const;
  Eigen::VectorXd maxAbsSecondDerivative() const;
  /// Pieces between consecutive (merged) waypoints; 0 for a single point.
  int numPieces() const { return static_cast<int>(knots_.size()) - 1; }
  /// The knot s_i of waypoint i.
  double knot(int i) const { return knots_[static_cast<std::size_t>(i)]; }

 private:
  int piece(double s) const;
  /// The piece's coefficients at s and u = s − its knot (null for a single point).
  std::pair<const Eigen::MatrixX4d*, double> local(double s) const;
  std::vector<Eigen::VectorXd> waypoints_;
  std::vector<double> knots_;
  /// Per piece: q(u) = c0 + c1 u + c2 u² + c3 u³, u = s − s_i; columns c0..c3.
  std::vector<Eigen::MatrixX4d> coefficients_;
};

class JointTrajectory {
 public:
  /// Parametrizes `path` within `max_velocity` (> 0, rad/s) and `max_acceleration` (> 0, rad/s²), one per
  /// joint. Throws InvalidArgument for limits of the wrong size or not positive.
  JointTrajectory(JointPath path, const Eigen::VectorXd& max_velocity,
                  const Eigen::VectorXd& max_acceleration);
  /// A trajectory that holds `q` for `duration` s (≥ 0).
  static JointTrajectory hold(const Eigen::VectorXd& q, double duration = 0.0);

  const JointPath& path() const { return path_; }
  /// Total time, s (0 for a path of length 0 unless held).
  double duration() const { return duration_; }
  /// The profile's peak path speed ṡ (rad/s) and path acceleration s̈ (rad/s²).
  double peakPathSpeed() const { return s_dot_; }
  double peakPathAcceleration() const { return s_ddot_; }
  /// The path parameter s(t) and its rate at time t (clamped to [0, duration()]).
  double pathParameter(double t) const;
  double pathSpeed(double t) const;
  Eigen::VectorXd position(double t) const;
  Eigen::VectorXd velocity(double t) const;
  Eigen::VectorXd acceleration(double t) const;

 private:
  JointTrajectory(JointPath path, double duration);
  JointPath path_;
  double s_dot_ = 0.0, s_ddot_ = 0.0;
  double t_ramp_ = 0.0, t_cruise_ = 0.0, duration_ = 0.0;
};

}  // namespace tipgrasp::kinematics

#include "tipgrasp/kinematics/joint_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::kinematics {
namespace {

// max |c1 + 2 c2 u + 3 c3 u²| over u ∈ [0, h].
double maxAbsQuadratic(double c1, double c2, double c3, double h) {
  auto f = [&](double u) { return std::abs(c1 + 2.0 * c2 * u + 3.0 * c3 * u * u); };
  double m = std::max(f(0.0), f(h));
  if (c3 != 0.0) {
    const double u = -c2 / (3.0 * c3);
    if (u > 0.0 && u < h) m = std::max(m, f(u));
  }
  return m;
}

}  // namespace

JointPath::JointPath(const std::vector<Eigen::VectorXd>& waypoints) {
  if (waypoints.empty())
    throw InvalidArgument(describeMismatch("JointPath", "at least one waypoint", "none"));
  const auto n = waypoints.front().size();
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].size() != n)
      throw InvalidArgument(describeMismatch("JointPath waypoint " + std::to_string(i),
                                             std::to_string(n) + " joint values",
                                             std::to_string(waypoints[i].size())));
    if (!waypoints[i].allFinite())
      throw InvalidArgument(describeMismatch("JointPath waypoint " + std::to_string(i), "finite joint values",
                                             "NaN or infinity"));
    if (waypoints_.empty() || (waypoints[i] - waypoints_.back()).norm() > 1e-12)
      waypoints_.push_back(waypoints[i]);
  }
  knots_.push_back(0.0);
  for (std::size_t i = 1; i < waypoints_.size(); ++i)
    knots_.push_back(knots_.back() + (waypoints_[i] - waypoints_[i - 1]).norm());
  // Catmull–Rom tangents on the chord-length knots; the end tangents along the end chords.
  const std::size_t m = waypoints_.size();
  std::vector<Eigen::VectorXd> tangent(m);
  for (std::size_t i = 0; i < m && m > 1; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == m ? m - 1 : i + 1;
    tangent[i] = (waypoints_[b] - waypoints_[a]) / (knots_[b] - knots_[a]);
  }
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double h = knots_[i + 1] - knots_[i];
    const Eigen::VectorXd slope = (waypoints_[i + 1] - waypoints_[i]) / h;
    Eigen::MatrixX4d c(n, 4);
    c.col(0) = waypoints_[i];
    c.col(1) = tangent[i];
    c.col(2) = (3.0 * slope - 2.0 * tangent[i] - tangent[i + 1]) / h;
    c.col(3) = (tangent[i] + tangent[i + 1] - 2.0 * slope) / (h * h);
    coefficients_.push_back(std::move(c));
  }
}

int JointPath::piece(double s) const {
  if (coefficients_.empty()) return -1;
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), s);
  const int i = static_cast<int>(it - knots_.begin()) - 1;
  return std::clamp(i, 0, numPieces() - 1);
}

std::pair<const Eigen::MatrixX4d*, double> JointPath::local(double s) const {
  const int i = piece(s);
  if (i < 0) return {nullptr, 0.0};
  return {&coefficients_[static_cast<std::size_t>(i)],
          std::clamp(s, 0.0, length()) - knots_[static_cast<std::size_t>(i)]};
}

Eigen::VectorXd JointPath::position(double s) const {
  const auto [c, u] = local(s);
  if (!c) return waypoints_.front();
  return c->col(0) + u * (c->col(1) + u * (c->col(2) + u * c->col(3)));
}

Eigen::VectorXd JointPath::derivative(double s) const {
  const auto [c, u] = local(s);
  if (!c) return Eigen::VectorXd::Zero(numJoints());
  return c->col(1) + u * (2.0 * c->col(2) + 3.0 * u * c->col(3));
}

Eigen::VectorXd JointPath::secondDerivative(double s) const {
  const auto [c, u] = local(s);
  if (!c) return Eigen::VectorXd::Zero(numJoints());
  return 2.0 * c->col(2) + 6.0 * u * c->col(3);
}

Eigen::VectorXd JointPath::maxAbsDerivative() const {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(numJoints());
  for (std::size_t i = 0; i < coefficients_.size(); ++i) {
    const auto& c = coefficients_[i];
    const double h = knots_[i + 1] - knots_[i];
    for (int j = 0; j < numJoints(); ++j)
      m[j] = std::max(m[j], maxAbsQuadratic(c(j, 1), c(j, 2), c(j, 3), h));
  }
  return m;
}

Eigen::VectorXd JointPath::maxAbsSecondDerivative() const {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(numJoints());
  for (std::size_t i = 0; i < coefficients_.size(); ++i) {
    const auto& c = coefficients_[i];
    const double h = knots_[i + 1] - knots_[i];
    for (int j = 0; j < numJoints(); ++j)
      m[j] = std::max({m[j], std::abs(2.0 * c(j, 2)), std::abs(2.0 * c(j, 2) + 6.0 * h * c(j, 3))});
  }
  return m;
}

JointTrajectory::JointTrajectory(JointPath path, double duration)
    : path_(std::move(path)), duration_(duration) {}

JointTrajectory JointTrajectory::hold(const Eigen::VectorXd& q, double duration) {
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw InvalidArgument(
        describeMismatch("JointTrajectory::hold duration", "s >= 0", formatValue(duration)));
  return JointTrajectory(JointPath({q}), duration);
}

JointTrajectory::JointTrajectory(JointPath path, const Eigen::VectorXd& v, const Eigen::VectorXd& a)
    : path_(std::move(path)) {
  const int n = path_.numJoints();
  if (v.size() != n || a.size() != n)
    throw InvalidArgument(describeMismatch("JointTrajectory limits", std::to_string(n) + " values each",
                                           std::to_string(v.size()) + " and " + std::to_string(a.size())));
  if (!((v.array() > 0.0).all() && (a.array() > 0.0).all() && v.allFinite() && a.allFinite()))
    throw InvalidArgument(describeMismatch("JointTrajectory limits", "finite values > 0", "others"));
  const double L = path_.length();
  if (L <= 0.0) return;
  const Eigen::VectorXd d1 = path_.maxAbsDerivative(), d2 = path_.maxAbsSecondDerivative();
  double s_dot = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    if (d1[j] > 0.0) s_dot = std::min(s_dot, v[j] / d1[j]);
    // Half of each acceleration budget at most for the curvature term |q''| ṡ².
    if (d2[j] > 0.0) s_dot = std::min(s_dot, std::sqrt(0.5 * a[j] / d2[j]));
  }
  double s_ddot = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j)
    if (d1[j] > 0.0) s_ddot = std::min(s_ddot, (a[j] - d2[j] * s_dot * s_dot) / d1[j]);
  // Trapezoid from rest to rest over L; a triangle when the peak speed is not reached.
  if (L <= s_dot * s_dot / s_ddot) {
    t_ramp_ = std::sqrt(L / s_ddot);
    s_dot = s_ddot * t_ramp_;
    t_cruise_ = 0.0;
  } else {
    t_ramp_ = s_dot / s_ddot;
    t_cruise_ = (L - s_dot * s_dot / s_ddot) / s_dot;
  }
  s_dot_ = s_dot;
  s_ddot_ = s_ddot;
  duration_ = 2.0 * t_ramp_ + t_cruise_;
}

double JointTrajectory::pathParameter(double t) const {
  const double L = path_.length();
  if (L <= 0.0 || duration_ <= 0.0) return t <= 0.0 ? 0.0 : L;
  t = std::clamp(t, 0.0, duration_);
  if (t < t_ramp_) return 0.5 * s_ddot_ * t * t;
  if (t < t_ramp_ + t_cruise_) return 0.5 * s_ddot_ * t_ramp_ * t_ramp_ + s_dot_ * (t - t_ramp_);
  const double r = duration_ - t;
  return std::min(L, L - 0.5 * s_ddot_ * r * r);
}

double JointTrajectory::pathSpeed(double t) const {
  if (path_.length() <= 0.0 || t <= 0.0 || t >= duration_) return 0.0;
  if (t < t_ramp_) return s_ddot_ * t;
  if (t < t_ramp_ + t_cruise_) return s_dot_;
  return s_ddot_ * (duration_ - t);
}

Eigen::VectorXd JointTrajectory::position(double t) const {
  return path_.position(pathParameter(t));
}

Eigen::VectorXd JointTrajectory::velocity(double t) const {
  return path_.derivative(pathParameter(t)) * pathSpeed(t);
}

Eigen::VectorXd JointTrajectory::acceleration(double t) const {
  if (path_.length() <= 0.0 || t <= 0.0 || t >= duration_) return Eigen::VectorXd::Zero(path_.numJoints());
  const double s = pathParameter(t), sd = pathSpeed(t);
  const double sdd = t < t_ramp_ ? s_ddot_ : (t < t_ramp_ + t_cruise_ ? 0.0 : -s_ddot_);
  return path_.secondDerivative(s) * sd * sd + path_.derivative(s) * sdd;
}

}  // namespace tipgrasp::kinematics

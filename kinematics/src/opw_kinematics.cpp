#include "tipgrasp/kinematics/opw_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tipgrasp::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d rotY(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// An angle in (−π, π].
double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// q' (the formulas' joints) from arm joint values, and back.
double toFormula(const OpwParameters& p, int i, double q) {
  return p.sign_corrections[i] * q - p.offsets[i];
}
double toArm(const OpwParameters& p, int i, double qf) {
  return p.sign_corrections[i] * (qf + p.offsets[i]);
}

// sin of the wrist's middle angle below which joints 4 and 6 are taken as coupled (their sum or difference is
// all the pose fixes).
constexpr double kWristSingular = 1e-10;
// |cos| beyond 1 that still counts as the elbow's stretched (or folded) limit rather than out of reach.
constexpr double kElbowSlack = 1e-10;

// The wrist rotation M = Rz(a) Ry(b) Rz(c) (the formulas' joints 4..6) for b ≥ 0 (flip = false) or b ≤ 0
// (flip = true); a is `a_singular` when sin b vanishes. c is fitted to the whole of M given a and b, so the
// product reproduces M to rounding even near the singularity.
void wristAngles(const Eigen::Matrix3d& M, bool flip, double a_singular, double& a, double& b, double& c) {
  const double sb = std::hypot(M(0, 2), M(1, 2));
  b = std::atan2(sb, M(2, 2));
  a = sb < kWristSingular ? a_singular : std::atan2(M(1, 2), M(0, 2));
  if (flip) {
    b = -b;
    if (sb >= kWristSingular) a += kPi;
  }
  const Eigen::Matrix3d N = rotY(b).transpose() * rotZ(a).transpose() * M;
  c = std::atan2(N(1, 0), N(0, 0));
}

}  // namespace

Pose opwForward(const OpwParameters& p, const Vector6d& q) {
  Vector6d qf;
  for (int i = 0; i < 6; ++i) qf[i] = toFormula(p, i, q[i]);
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  const double cx1 = p.c2 * std::sin(qf[1]) + k * std::sin(qf[1] + qf[2] + psi3) + p.a1;
  const double cy1 = p.b;
  const double cz1 = p.c2 * std::cos(qf[1]) + k * std::cos(qf[1] + qf[2] + psi3);
  const double s1 = std::sin(qf[0]), c1 = std::cos(qf[0]);
  const Eigen::Vector3d wrist(cx1 * c1 - cy1 * s1, cx1 * s1 + cy1 * c1, cz1 + p.c1);
  const Eigen::Matrix3d R = rotZ(qf[0]) * rotY(qf[1] + qf[2]) * rotZ(qf[3]) * rotY(qf[4]) * rotZ(qf[5]);
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = wrist + p.c4 * R.col(2);
  return X;
}

OpwSolutions opwInverse(const OpwParameters& p, const Pose& X_BO, double q1_singular, double q4_singular) {
  OpwSolutions out;
  for (auto& q : out.q) q.setZero();
  const Eigen::Matrix3d R = X_BO.linear();
  const Eigen::Vector3d c = X_BO.translation() - p.c4 * R.col(2);  // the wrist centre

  // Joint 1: the wrist centre seen from above is (cx1, b) turned by q1'. Front: cx1 > 0; back: cx1 < 0.
  const double rxy2 = c.x() * c.x() + c.y() * c.y();
  const double nx2 = rxy2 - p.b * p.b;
  if (nx2 < 0.0) return out;  // inside the cylinder the shoulder offset b sweeps: no branch reaches it
  const double nx = std::sqrt(nx2);
  const double phi = rxy2 < 1e-24 ? toFormula(p, 0, q1_singular) : std::atan2(c.y(), c.x());
  const double dz = c.z() - p.c1;
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double cx1 = shoulder == 0 ? nx : -nx;
    const double q1 = phi - std::atan2(p.b, cx1);
    const double dx = cx1 - p.a1;  // the wrist centre from joint 2, in the arm's plane
    // Joints 2, 3: a planar two-link arm of lengths c2 and k with angles measured from z.
    const double cos_gamma = (dx * dx + dz * dz - p.c2 * p.c2 - k * k) / (2.0 * p.c2 * k);
    if (std::abs(cos_gamma) > 1.0 + kElbowSlack) continue;
    const double gamma0 = std::acos(std::clamp(cos_gamma, -1.0, 1.0));
    for (int elbow = 0; elbow < 2; ++elbow) {
      const double gamma = elbow == 0 ? gamma0 : -gamma0;
      const double q3 = gamma - psi3;
      const double q2 = std::atan2(dx, dz) - std::atan2(k * std::sin(gamma), p.c2 + k * std::cos(gamma));
      // Joints 4..6: the wrist rotation left after the first three joints, ZYZ.
      const Eigen::Matrix3d M = (rotZ(q1) * rotY(q2 + q3)).transpose() * R;
      for (int wrist = 0; wrist < 2; ++wrist) {
        double q4 = 0.0, q5 = 0.0, q6 = 0.0;
        wristAngles(M, wrist == 1, toFormula(p, 3, q4_singular), q4, q5, q6);
        const int s = shoulder * 4 + elbow * 2 + wrist;
        const double qf[6] = {q1, q2, q3, q4, q5, q6};
        for (int i = 0; i < 6; ++i) out.q[s][i] = wrapAngle(toArm(p, i, qf[i]));
        out.valid[s] = true;
      }
    }
  }
  return out;
}

}  // namespace tipgrasp::kinematics

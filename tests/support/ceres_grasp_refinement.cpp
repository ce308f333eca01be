#include "ceres_grasp_refinement.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::test_support {
namespace {

using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The pose as 12 numbers (R row-major, then t); tangent δ = (ω, v) acts on the left in the object frame:
// X ← (exp(ω), v) · X, as refineGrasp's update does.
class LeftSe3 final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 12; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* out) const override {
    const Eigen::Map<const RowMajor3> R(x);
    const Eigen::Map<const Eigen::Vector3d> t(x + 9), w(delta), v(delta + 3);
    Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
    if (w.norm() > 1e-15) E = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    Eigen::Map<RowMajor3> R_out(out);
    Eigen::Map<Eigen::Vector3d> t_out(out + 9);
    R_out = E * R;
    t_out = E * t + v;
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Map<const RowMajor3> R(x);
    const Eigen::Map<const Eigen::Vector3d> t(x + 9);
    Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    for (int k = 0; k < 3; ++k) {
      const RowMajor3 dR = skew(Eigen::Vector3d::Unit(k)) * R;  // ∂(exp(ω) R)/∂ω_k at 0
      for (int a = 0; a < 9; ++a) J(a, k) = dR.data()[a];
      J.block<3, 1>(9, k) = Eigen::Vector3d::Unit(k).cross(t);
    }
    J.block<3, 3>(9, 3).setIdentity();
    return true;
  }
  bool Minus(const double* y, const double* x, double* delta) const override {
    const Eigen::Map<const RowMajor3> Ry(y), Rx(x);
    const Eigen::Map<const Eigen::Vector3d> ty(y + 9), tx(x + 9);
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(Ry * Rx.transpose()));
    const Eigen::Vector3d w = aa.angle() * aa.axis();
    Eigen::Map<Eigen::Vector3d> w_out(delta), v_out(delta + 3);
    w_out = w;
    v_out = ty - aa.toRotationMatrix() * tx;
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    // A left inverse of PlusJacobian at x.
    Eigen::Matrix<double, 12, 6, Eigen::RowMajor> P;
    PlusJacobian(x, P.data());
    Eigen::Map<Eigen::Matrix<double, 6, 12, Eigen::RowMajor>> J(jacobian);
    J = (P.transpose() * P).ldlt().solve(P.transpose());
    return true;
  }
};

class FingertipResiduals final : public ceres::CostFunction {
 public:
  FingertipResiduals(const kinematics::HandModel& hand, std::span<const Contact> contacts, double s)
      : hand_(hand), contacts_(contacts.begin(), contacts.end()), s_(s), data_(hand) {
    set_num_residuals(6 * hand.numFingertips());
    mutable_parameter_block_sizes()->push_back(hand.numActuated());
    mutable_parameter_block_sizes()->push_back(12);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int d = hand_.numActuated(), f = hand_.numFingertips();
    const Eigen::Map<const Eigen::VectorXd> q(parameters[0], d);
    const Eigen::Map<const RowMajor3> R(parameters[1]);
    const Eigen::Map<const Eigen::Vector3d> t(parameters[1] + 9);
    const auto tips = kinematics::fingertipContacts(hand_, q, data_);
    for (int i = 0; i < f; ++i) {
      const Eigen::Vector3d p = R * tips[i].p + t, m = R * tips[i].n;
      Eigen::Map<Eigen::Vector3d> r_p(residuals + 6 * i), r_n(residuals + 6 * i + 3);
      r_p = p - contacts_[i].p;
      r_n = s_ * (m + contacts_[i].n);
      if (!jacobians) continue;
      if (jacobians[0]) {
        const auto Jf = kinematics::fingertipJacobian(hand_, data_, i);
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jq(jacobians[0],
                                                                                              6 * f, d);
        Jq.block(6 * i, 0, 3, d) = R * Jf.J_p;
        Jq.block(6 * i + 3, 0, 3, d) = s_ * R * Jf.J_n;
      }
      if (jacobians[1]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 12, Eigen::RowMajor>> JX(jacobians[1], 6 * f, 12);
        JX.block<6, 12>(6 * i, 0).setZero();
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            JX(6 * i + a, 3 * a + b) = tips[i].p[b];           // ∂(R x)_a/∂R_ab
            JX(6 * i + 3 + a, 3 * a + b) = s_ * tips[i].n[b];  // ∂(s R n)_a/∂R_ab
          }
        JX.block<3, 3>(6 * i, 9).setIdentity();
      }
    }
    return true;
  }

 private:
  const kinematics::HandModel& hand_;
  std::vector<Contact> contacts_;
  double s_;
  mutable kinematics::HandData data_;
};

}  // namespace

CeresRefinement refineGraspWithCeres(const kinematics::HandModel& hand, const Eigen::VectorXd& q0,
                                     const Pose& X_OH0, std::span<const Contact> contacts_O,
                                     const grasping::LeastSquaresOptions& options) {
  const int d = hand.numActuated();
  Eigen::VectorXd q = q0.cwiseMax(hand.lowerLimits()).cwiseMin(hand.upperLimits());
  double X[12];
  Eigen::Map<RowMajor3> R0(X);
  Eigen::Map<Eigen::Vector3d> t0(X + 9);
  R0 = X_OH0.linear();
  t0 = X_OH0.translation();

  ceres::Problem problem;
  problem.AddResidualBlock(new FingertipResiduals(hand, contacts_O, options.normal_weight), nullptr, q.data(),
                           X);
  problem.SetManifold(X, new LeftSe3);
  for (int j = 0; j < d; ++j) {
    problem.SetParameterLowerBound(q.data(), j, hand.lowerLimits()[j]);
    problem.SetParameterUpperBound(q.data(), j, hand.upperLimits()[j]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.parameter_tolerance = options.step_tolerance;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  CeresRefinement out;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.fit.q = q;
  out.fit.X_OH.linear() = Eigen::Map<const RowMajor3>(X);
  out.fit.X_OH.translation() = Eigen::Map<const Eigen::Vector3d>(X + 9);
  out.fit.iterations = out.iterations;
  kinematics::HandData data(hand);
  const auto tips = kinematics::fingertipContacts(hand, q, data);
  double e2 = 0;
  for (std::size_t i = 0; i < tips.size(); ++i) {
    out.fit.fingertips_O.push_back(transform(out.fit.X_OH, tips[i]));
    e2 += (out.fit.fingertips_O.back().p - contacts_O[i].p).squaredNorm();
  }
  out.fit.epsilon = std::sqrt(e2);
  return out;
}

}  // namespace tipgrasp::test_support

#include "tipgrasp/grasping/hand_pose_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Pose expSE3Left(const Eigen::Matrix<double, 6, 1>& delta) {
  Pose X = Pose::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  if (angle > 1e-15) X.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  X.translation() = delta.tail<3>();
  return X;
}

Eigen::VectorXd clampToLimits(const kinematics::HandModel& hand, const Eigen::VectorXd& q) {
  return q.cwiseMax(hand.lowerLimits()).cwiseMin(hand.upperLimits());
}

// Generic projected LM: `eval(x, r, J)` fills residuals and Jacobian; `apply(x, dx)` returns the updated x
// (projected onto the bounds); `q_of(x)` gives the bounded variables, the first entries of dx. A bounded
// variable at its bound whose descent direction points out of the box is held fixed for that step (the
// active set): projecting a step that pushes against a limit would otherwise shorten every other
// variable's step too, and the solve crawls.
template <class X, class Eval, class Apply, class Bounded>
int levenbergMarquardt(X& x, Eval eval, Apply apply, Bounded q_of, const Eigen::VectorXd& lower,
                       const Eigen::VectorXd& upper, const LeastSquaresOptions& o) {
  Eigen::VectorXd r, r_new;
  Eigen::MatrixXd J, J_new;
  eval(x, r, J);
  double cost = r.squaredNorm(), lambda = 1e-3;
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    const Eigen::MatrixXd A = J.transpose() * J;
    Eigen::VectorXd g = J.transpose() * r;
    Eigen::MatrixXd M = A;
    M.diagonal() += lambda * A.diagonal() + Eigen::VectorXd::Constant(A.rows(), 1e-12);
    {
      const Eigen::VectorXd& q = q_of(x);
      for (Eigen::Index k = 0; k < q.size(); ++k)
        if ((q[k] <= lower[k] && g[k] > 0) || (q[k] >= upper[k] && g[k] < 0)) {
          M.row(k).setZero();
          M.col(k).setZero();
          M(k, k) = 1.0;
          g[k] = 0.0;
        }
    }
    const Eigen::VectorXd dx = M.ldlt().solve(-g);
    if (!dx.allFinite()) break;
    X candidate = apply(x, dx);
    eval(candidate, r_new, J_new);
    const double new_cost = r_new.squaredNorm();
    if (new_cost < cost) {
      x = candidate;
      r.swap(r_new);
      J.swap(J_new);
      const bool converged = cost - new_cost < 1e-14 * (1 + cost) || dx.norm() < o.step_tolerance;
      cost = new_cost;
      lambda = std::max(lambda / 3, 1e-9);
      if (converged) break;
    } else {
      lambda *= 4;
      if (lambda > 1e8 || dx.norm() < o.step_tolerance) break;
    }
  }
  return it;
}

}  // namespace

Pose fitHandPose(std::span<const Contact> a, std::span<const Contact> b, double s) {
  if (a.size() != b.size() || a.empty())
    throw InvalidArgument(describeMismatch("fitHandPose", "as many fingertips as contacts (≥ 1)",
                                           std::to_string(a.size()) + " and " + std::to_string(b.size())));
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i].p;
    mb += b[i].p;
  }
  ma /= double(a.size());
  mb /= double(a.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    H += (a[i].p - ma) * (b[i].p - mb).transpose();
    H += s * s * a[i].n * (-b[i].n).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  Pose X = Pose::Identity();
  X.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  X.translation() = mb - X.linear() * ma;
  return X;
}

CodeMatchResult matchGraspCode(const kinematics::HandModel& hand, const Eigen::VectorXd& q0,
                               const GraspCode& target, const GraspCodeOptions& code_options,
                               const LeastSquaresOptions& options) {
  const int f = hand.numFingertips(), d = hand.numActuated();
  if (static_cast<int>(target.size()) != f * (f - 1))
    throw InvalidArgument(describeMismatch("matchGraspCode",
                                           "a code of " + std::to_string(f * (f - 1)) + " entries",
                                           std::to_string(target.size())));
  const auto pairs = graspCodePairs(f);
  const int np = static_cast<int>(pairs.size());
  kinematics::HandData data(hand);
  auto eval = [&](const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    const auto tips = kinematics::fingertipContacts(hand, q, data);
    std::vector<kinematics::FingertipJacobian> Jf;
    for (int i = 0; i < f; ++i) Jf.push_back(kinematics::fingertipJacobian(hand, data, i));
    r.resize(2 * np);
    J.setZero(2 * np, d);
    for (int k = 0; k < np; ++k) {
      const auto [i, j] = pairs[k];
      const Eigen::Vector3d dp = tips[i].p - tips[j].p, dn = tips[i].n - tips[j].n;
      const double lp = dp.norm(), ln = dn.norm();
      r[k] = code_options.position_weight * lp - target.values[k];
      r[np + k] = ln - target.values[np + k];
      if (lp > 1e-12)
        J.row(k) = code_options.position_weight * (dp / lp).transpose() * (Jf[i].J_p - Jf[j].J_p);
      if (ln > 1e-12) J.row(np + k) = (dn / ln).transpose() * (Jf[i].J_n - Jf[j].J_n);
    }
  };
  CodeMatchResult res;
  res.q = clampToLimits(hand, q0);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  eval(res.q, r, J);
  res.initial_residual = r.norm();
  res.iterations = levenbergMarquardt(
      res.q, eval,
      [&](const Eigen::VectorXd& q, const Eigen::VectorXd& dq) { return clampToLimits(hand, q + dq); },
      [](const Eigen::VectorXd& q) -> const Eigen::VectorXd& { return q; }, hand.lowerLimits(),
      hand.upperLimits(), options);
  eval(res.q, r, J);
  res.final_residual = r.norm();
  return res;
}

GraspFitResult refineGrasp(const kinematics::HandModel& hand, const Eigen::VectorXd& q0, const Pose& X_OH0,
                           std::span<const Contact> contacts, const LeastSquaresOptions& options) {
  const int f = hand.numFingertips(), d = hand.numActuated();
  if (static_cast<int>(contacts.size()) != f)
    throw InvalidArgument(describeMismatch("refineGrasp", std::to_string(f) + " contacts (one per fingertip)",
                                           std::to_string(contacts.size())));
  struct State {
    Eigen::VectorXd q;
    Pose X;
  };
  kinematics::HandData data(hand);
  const double s = options.normal_weight;
  auto eval = [&](const State& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    const auto tips = kinematics::fingertipContacts(hand, x.q, data);
    const Eigen::Matrix3d R = x.X.linear();
    r.resize(6 * f);
    J.setZero(6 * f, d + 6);
    for (int i = 0; i < f; ++i) {
      const auto Jf = kinematics::fingertipJacobian(hand, data, i);
      const Eigen::Vector3d p = x.X * tips[i].p, m = R * tips[i].n;
      r.segment<3>(6 * i) = p - contacts[i].p;
      r.segment<3>(6 * i + 3) = s * (m + contacts[i].n);
      J.block(6 * i, 0, 3, d) = R * Jf.J_p;
      J.block(6 * i + 3, 0, 3, d) = s * R * Jf.J_n;
      J.block<3, 3>(6 * i, d) = -skew(p);
      J.block<3, 3>(6 * i, d + 3) = Eigen::Matrix3d::Identity();
      J.block<3, 3>(6 * i + 3, d) = -s * skew(m);
    }
  };
  auto apply = [&](const State& x, const Eigen::VectorXd& dx) {
    return State{clampToLimits(hand, x.q + dx.head(d)), expSE3Left(dx.tail<6>()) * x.X};
  };
  State x{clampToLimits(hand, q0), X_OH0};
  GraspFitResult res;
  res.iterations = levenbergMarquardt(
      x, eval, apply, [](const State& s) -> const Eigen::VectorXd& { return s.q; }, hand.lowerLimits(),
      hand.upperLimits(), options);
  res.q = x.q;
  res.X_OH = x.X;
  const auto tips = kinematics::fingertipContacts(hand, x.q, data);
  double e2 = 0;
  for (int i = 0; i < f; ++i) {
    res.fingertips_O.push_back(transform(x.X, tips[i]));
    e2 += (res.fingertips_O.back().p - contacts[i].p).squaredNorm();
  }
  res.epsilon = std::sqrt(e2);
  return res;
}

}  // namespace tipgrasp::grasping

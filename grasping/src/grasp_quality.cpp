#include "tipgrasp/grasping/grasp_quality.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/detail/polygon_q1.hpp"

namespace tipgrasp::grasping {
namespace {

void checkOptions(const GraspQualityOptions& o) {
  if (!(o.friction_coefficient >= 0) || !std::isfinite(o.friction_coefficient))
    throw InvalidArgument(describeMismatch("Q1 friction_coefficient", "a finite μ ≥ 0",
                                           std::to_string(o.friction_coefficient)));
  if (o.cone_edges < 3)
    throw InvalidArgument(
        describeMismatch("Q1 cone_edges", "at least 3 edges", std::to_string(o.cone_edges)));
  if (!(o.torque_scale > 0) || !std::isfinite(o.torque_scale))
    throw InvalidArgument(
        describeMismatch("Q1 torque_scale", "a finite λ > 0 (1/m)", std::to_string(o.torque_scale)));
}

// One shared sink for qhull's messages on degenerate input (stdio serializes concurrent writers).
FILE* qhullErrorSink() {
  static FILE* sink = std::fopen("/dev/null", "w");
  return sink;
}

}  // namespace

Json toJson(const GraspQualityOptions& o) {
  return Json{{"friction_coefficient", o.friction_coefficient},
              {"cone_edges", o.cone_edges},
              {"torque_scale", o.torque_scale},
              {"normalize_edges", o.normalize_edges}};
}

Eigen::Matrix<double, 6, Eigen::Dynamic> contactWrenches(std::span<const Contact> contacts,
                                                         const Eigen::Vector3d& centre,
                                                         const GraspQualityOptions& options) {
  checkOptions(options);
  if (contacts.empty()) throw InvalidArgument(describeMismatch("Q1", "at least one contact", "none"));
  if (!centre.allFinite())
    throw InvalidArgument(describeMismatch("Q1 centre", "finite coordinates", "NaN or inf"));
  const int k = options.cone_edges;
  Eigen::Matrix<double, 6, Eigen::Dynamic> W(6, static_cast<Eigen::Index>(contacts.size()) * k);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    const double len = c.n.norm();
    if (!c.p.allFinite() || !c.n.allFinite() || !(len > 1e-12))
      throw InvalidArgument(describeMismatch("Q1 contact " + std::to_string(i),
                                             "a finite point and a non-zero normal",
                                             "NaN, inf or a zero normal"));
    const Eigen::Vector3d n = c.n / len;
    // Tangent basis orthogonal to n.
    const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = n.cross(a).normalized(), t2 = n.cross(t1);
    const Eigen::Vector3d r = c.p - centre;
    for (int j = 0; j < k; ++j) {
      const double phi = 2 * std::numbers::pi * j / k;
      Eigen::Vector3d f = -n + options.friction_coefficient * (std::cos(phi) * t1 + std::sin(phi) * t2);
      if (options.normalize_edges) f.normalize();
      const auto col = static_cast<Eigen::Index>(i) * k + j;
      W.block<3, 1>(0, col) = f;
      W.block<3, 1>(3, col) = options.torque_scale * r.cross(f);
    }
  }
  return W;
}

double q1UpperBound(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W) {
  if (W.cols() == 0) return 0.0;
  const double bound = std::min(W.rowwise().maxCoeff().minCoeff(), (-W).rowwise().maxCoeff().minCoeff());
  return std::max(bound, 0.0);
}

FacetAlongRay q1UpperBoundAlong(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W,
                                const Eigen::Matrix<double, 6, 1>& u0, int max_pivots) {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  FacetAlongRay out;
  const Eigen::Index m = W.cols();
  if (m == 0 || !(u0.norm() > 0) || !u0.allFinite()) {
    out.bound = std::numeric_limits<double>::infinity();  // no direction, no bound
    return out;
  }
  const Vec6 c = u0.normalized();
  const double scale = W.cwiseAbs().maxCoeff();
  const double tol = 1e-12 * std::max(scale, 1e-300);
  // The result for the direction y (the final vertex, or the polar's unbounded direction).
  auto finish = [&](const Vec6& y, bool unbounded) {
    const double len = y.norm();
    // No usable direction (a singular basis of dependent wrenches gave NaN): u0's own bound, still valid.
    out.direction = len > 0 && y.allFinite() ? Vec6(y / len) : c;
    if (!(len > 0 && y.allFinite())) unbounded = false;
    out.bound = std::max(0.0, (out.direction.transpose() * W).maxCoeff());
    out.outside = unbounded && out.bound <= tol;
    if (out.outside) out.bound = 0.0;
    return out;
  };
  // Ratio test along d from y: the first constraint w_i·y ≤ 1 (not in `active`) that d runs into, smallest
  // index on ties (Bland); -1 when none (unbounded).
  std::vector<char> active(static_cast<std::size_t>(m), 0);
  auto ratio = [&](const Vec6& y, const Vec6& d, double& step) {
    Eigen::Index enter = -1;
    step = std::numeric_limits<double>::infinity();
    const double dtol = tol * d.norm();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (active[static_cast<std::size_t>(i)]) continue;
      const double rate = W.col(i).dot(d);
      if (rate <= dtol) continue;
      const double s = std::max(0.0, (1.0 - W.col(i).dot(y)) / rate);
      if (s < step) {
        step = s;
        enter = i;
      }
    }
    return enter;
  };
  Vec6 y = Vec6::Zero();
  std::vector<Eigen::Index> basis;
  // Phase 1: from the interior point y = 0 along c projected on the active constraints' null space, until
  // six independent constraints are active (a vertex of the polar).
  while (basis.size() < 6) {
    Vec6 d = c;
    if (!basis.empty()) {
      Eigen::Matrix<double, 6, Eigen::Dynamic> A(6, static_cast<Eigen::Index>(basis.size()));
      for (std::size_t j = 0; j < basis.size(); ++j) A.col(static_cast<Eigen::Index>(j)) = W.col(basis[j]);
      const Eigen::MatrixXd G = A.transpose() * A;
      d = c - A * G.ldlt().solve(A.transpose() * c);
    }
    if (!d.allFinite()) return finish(y, false);
    if (!(d.norm() > 1e-12)) return finish(y, false);  // c in the active normals' span: optimal
    double step = 0;
    const Eigen::Index enter = ratio(y, d, step);
    if (enter < 0) return finish(d, true);
    y += step * d;
    basis.push_back(enter);
    active[static_cast<std::size_t>(enter)] = 1;
  }
  // Phase 2: simplex pivots between vertices, Bland's rule (no cycling on the degenerate vertices that the
  // coplanar edges of one friction pyramid make).
  for (; out.pivots < max_pivots; ++out.pivots) {
    Eigen::Matrix<double, 6, 6> B;
    for (int j = 0; j < 6; ++j) B.row(j) = W.col(basis[static_cast<std::size_t>(j)]).transpose();
    const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(B);
    const Vec6 lambda = lu.transpose().solve(c);  // c = Bᵀ λ
    if (!lambda.allFinite()) break;               // a singular basis: stop at the vertex reached
    int leave = -1;
    for (int j = 0; j < 6; ++j)
      if (lambda[j] < -1e-12 &&
          (leave < 0 || basis[static_cast<std::size_t>(j)] < basis[static_cast<std::size_t>(leave)]))
        leave = j;
    if (leave < 0) break;                         // optimal
    const Vec6 d = lu.solve(-Vec6::Unit(leave));  // off constraint `leave`, on the other five
    if (!d.allFinite()) break;
    double step = 0;
    const Eigen::Index enter = ratio(y, d, step);
    if (enter < 0) return finish(d, true);
    y += step * d;
    active[static_cast<std::size_t>(basis[static_cast<std::size_t>(leave)])] = 0;
    active[static_cast<std::size_t>(enter)] = 1;
    basis[static_cast<std::size_t>(leave)] = enter;
  }
  return finish(y, false);
}

GraspQuality computeQ1(std::span<const Contact> contacts, const Eigen::Vector3d& centre,
                       const GraspQualityOptions& options) {
  return computeQ1(contactWrenches(contacts, centre, options), options.cone_edges);
}

GraspQuality computeQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, int edges_per_contact) {
  if (auto q = detail::threePolygonQ1(W, edges_per_contact)) return *std::move(q);  // it checks the layout
  return computeQ1(W);
}

GraspQuality computeQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W_in) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> W = W_in;  // qhull takes a non-const pointer
  const int n = static_cast<int>(W.cols());
  if (n < 7) return {};  // a 6-D hull needs 7 points

  // Quick rejection: if every wrench has a positive component along their mean, they all lie in an open half
  // space and the origin cannot be inside their hull.
  const Eigen::Matrix<double, 6, 1> mean = W.rowwise().mean();
  if (mean.norm() > 1e-12 && ((mean.transpose() * W).array() > 0).all()) return {};

  GraspQuality result;
  // "Q0" (no pre-merging) is ~3x faster than qhull's default for 6-D input; if it reports a precision problem
  // we retry with the default merging. "Pp": no precision warnings. A degenerate (flat) wrench set makes both
  // fail: its hull has no interior, so the origin is not strictly inside: not force closure.
  for (const char* options_text : {"qhull Q0 Pp", "qhull Pp"}) {
    qhT qh_storage;
    qhT* qh = &qh_storage;
    qh_zero(qh, qhullErrorSink());
    char command[32];
    std::snprintf(command, sizeof(command), "%s", options_text);
    const int exitcode = qh_new_qhull(qh, 6, n, W.data(), False, command, nullptr, qhullErrorSink());
    bool done = exitcode == 0;
    if (done) {
      bool inside = true;
      // The nearest few facets, kept sorted by distance (a tiny insertion list).
      std::vector<std::pair<double, const facetT*>> nearest;
      facetT* facet;
      FORALLfacets {
        // Facet hyperplane: normal·x + offset = 0, normal outward; the origin's signed distance is offset.
        if (facet->offset >= 0) {
          inside = false;
          break;
        }
        const double d = -facet->offset;
        if (static_cast<int>(nearest.size()) < GraspQuality::kWeakDirections || d < nearest.back().first) {
          auto at = std::upper_bound(nearest.begin(), nearest.end(), d,
                                     [](double v, const auto& e) { return v < e.first; });
          nearest.insert(at, {d, facet});
          if (static_cast<int>(nearest.size()) > GraspQuality::kWeakDirections) nearest.pop_back();
        }
      }
      if (inside && !nearest.empty()) {
        result.force_closure = true;
        result.q1 = nearest.front().first;
        for (const auto& [d, fct] : nearest)
          result.weakest_directions.push_back(Eigen::Map<const Eigen::Matrix<double, 6, 1>>(fct->normal));
      }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (done) break;
  }
  return result;
}

}  // namespace tipgrasp::grasping

#include "tipgrasp/grasping/detail/polygon_q1.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <array>
#include <cmath>
#include <utility>

namespace tipgrasp::grasping::detail {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
constexpr int kMaxEdges = 16;

// One contact's polygon in g-coordinates (g = Aᵀu), with what the candidates need precomputed.
struct Polygon {
  Eigen::Matrix<double, 3, kMaxEdges> f;  // vertex forces, in order
  Eigen::Matrix<double, 3, kMaxEdges> v;  // C_i e_j: edge j's normal-cone ray mapped by the range conditions
  Eigen::Matrix<double, 3, kMaxEdges> z;  // v_j × c0
  Eigen::Matrix<double, 6, kMaxEdges> U;  // S⁺ applied to e_j placed in block i
  Eigen::Matrix3d C;                      // the range conditions' block of g_i (columns: C_i e_x, e_y, e_z)
  Eigen::Matrix3d Cz;                     // columns C_i e_x × c0, …
  Eigen::Matrix<double, 6, 3> P;          // S⁺'s block of g_i
  Vec3 a;                                 // a·f_j = 1 on every vertex
  Eigen::Matrix<double, 3, kMaxEdges> e;  // unit e_j ⟂ f_j, f_j+1 with e_j·f_m < 0 at the other vertices
};

// The nearest verified facets, nearest first, and whether one shows the origin outside.
class Facets {
 public:
  Facets(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, double tol) : W_(W), tol_(tol) {}

  /// Offers the hyperplane u·w = h (h signed, u not unit). It counts only if every wrench satisfies it.
  void offer(double h, const Vec6& u) {
    const double norm = u.norm();
    if (!(norm > 0)) return;
    const double d = h / norm;
    if (size_ == kKeep && d >= top_[kKeep - 1].first) return;
    const Vec6 n = u / norm;
    if ((n.transpose() * W_).maxCoeff() > d + tol_) return;  // not supporting: not a facet
    // A facet through the origin (up to rounding): the origin is on the boundary, not strictly inside. Three
    // contacts make this common, not rare: two whole polygons on a hyperplane through the origin whenever the
    // third contact's pyramid lies on one side of the plane of the three contact points.
    if (d <= tol_ * 1e-3) outside_ = true;
    for (int i = 0; i < size_; ++i)
      if (std::abs(top_[i].first - d) <= tol_ && top_[i].second.dot(n) > 1 - 1e-12) return;  // seen
    int at = size_ < kKeep ? size_++ : kKeep - 1;
    for (; at > 0 && top_[at - 1].first > d; --at) top_[at] = top_[at - 1];
    top_[at] = {d, n};
  }

  bool outside() const { return outside_; }
  GraspQuality result() const {
    GraspQuality q;
    if (outside_ || size_ == 0) return q;
    q.force_closure = true;
    q.q1 = top_[0].first;
    for (int i = 0; i < size_; ++i) q.weakest_directions.push_back(top_[i].second);
    return q;
  }
  bool empty() const { return size_ == 0 && !outside_; }

 private:
  static constexpr int kKeep = GraspQuality::kWeakDirections;
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& W_;
  double tol_;
  int size_ = 0;
  bool outside_ = false;
  std::array<std::pair<double, Vec6>, kKeep> top_;
};

// Cone coordinates must all be ≥ 0 after one common sign σ: returns σ, or 0 if no sign works.
int coneSign(double x1, double x2, double x3) {
  const double tol = 1e-10 * std::max({std::abs(x1), std::abs(x2), std::abs(x3)});
  if (!(tol > 0)) return 0;
  if (x1 >= -tol && x2 >= -tol && x3 >= -tol) return 1;
  if (x1 <= tol && x2 <= tol && x3 <= tol) return -1;
  return 0;
}

// Contact i's polygon from its k pyramid edges in W: the plane a·f = 1 through its vertex forces, the
// linear map A (w = A f, stored transposed into S's rows 3i..3i+2) and the outward edge normals. False for
// a degenerate contact (the caller falls back to a general hull).
bool buildPolygon(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, int i, int k, double scale, Polygon& p,
                  Eigen::Matrix<double, 9, 6>& S) {
  const auto Wi = W.middleCols(static_cast<Eigen::Index>(i) * k, k);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> F = Wi.topRows<3>();
  p.f.leftCols(k) = F;
  const Eigen::LLT<Eigen::Matrix3d> G(F * F.transpose());
  if (G.info() != Eigen::Success) return false;
  p.a = G.solve(F * Eigen::VectorXd::Ones(k));
  if (!p.a.allFinite() || ((F.transpose() * p.a).array() - 1.0).abs().maxCoeff() > 1e-9) return false;
  const Eigen::Matrix<double, 6, 3> A = (G.solve(F * Wi.transpose())).transpose();
  if (!A.allFinite() || (A * F - Wi).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  S.middleRows<3>(3 * i) = A.transpose();
  // Edge normals, oriented outward; a convex polygon in order has every other vertex strictly behind.
  for (int j = 0; j < k; ++j) {
    const Vec3 fj = F.col(j), fn = F.col((j + 1) % k);
    Vec3 e = fj.cross(fn);
    const double len = e.norm();
    if (!(len > 1e-12 * fj.norm() * fn.norm())) return false;
    e /= len;
    if (e.dot(F.col((j + 2) % k)) > 0) e = -e;
    for (int m = 0; m < k; ++m)
      if (m != j && m != (j + 1) % k && !(e.dot(F.col(m)) < -1e-12 * F.col(m).norm())) return false;
    p.e.col(j) = e;
  }
  return true;
}

// The candidate facets of the three polygons' Minkowski sum, offered to `facets`: every way the supporting
// hyperplane can touch edges, vertices and whole polygons. Each step returns true once a facet shows the
// origin outside (the caller then stops).
struct FacetEnumeration {
  const std::array<Polygon, 3>& poly;
  const Vec3& c0;
  const Vec6& Ua;
  int k;
  Facets& facets;

  // The null vector (x1, x2, x3, h) of [b1 b2 b3 c0] by cofactors: h c0 + Σ x_k b_k = 0.
  template <typename U>
  void candidate(const Vec3& b1, const Vec3& b2, const Vec3& b3, const Vec3& z2, const Vec3& z3, const U& U1,
                 const U& U2, const U& U3) {
    const Vec3 bc = b2.cross(b3);
    const double h = b1.dot(bc), x1 = -c0.dot(bc), x2 = b1.dot(z3), x3 = -b1.dot(z2);
    const int s = coneSign(x1, x2, x3);
    if (s == 0) return;
    facets.offer(s * h, Vec6(s * (h * Ua + x1 * U1 + x2 * U2 + x3 * U3)));
  }

  bool edgeEdgeEdge() {
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        for (int c = 0; c < k; ++c) {
          candidate(poly[0].v.col(a), poly[1].v.col(b), poly[2].v.col(c), poly[1].z.col(b), poly[2].z.col(c),
                    poly[0].U.col(a), poly[1].U.col(b), poly[2].U.col(c));
          if (facets.outside()) return true;
        }
    return false;
  }

  // Whole polygon (the third contact), an edge of q, a vertex of r (between its edges l−1 and l).
  bool polygonEdgeVertex() {
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        if (q == r) continue;
        const Polygon &Pq = poly[q], &Pr = poly[r];
        for (int j = 0; j < k; ++j)
          for (int l = 0; l < k; ++l) {
            const int lp = (l + k - 1) % k;
            candidate(Pq.v.col(j), Pr.v.col(lp), Pr.v.col(l), Pr.z.col(lp), Pr.z.col(l), Pq.U.col(j),
                      Pr.U.col(lp), Pr.U.col(l));
            if (facets.outside()) return true;
          }
      }
    return false;
  }

  // Two whole polygons; the third r untouched: δ_r free with δ_r·f ≤ 0 at its every vertex.
  bool twoPolygons() {
    for (int r = 0; r < 3; ++r) {
      const Polygon& Pr = poly[r];
      const Vec3 bc = Pr.C.col(1).cross(Pr.C.col(2));
      const double h = Pr.C.col(0).dot(bc);
      const Vec3 delta(-c0.dot(bc), Pr.C.col(0).dot(Pr.Cz.col(2)), -Pr.C.col(0).dot(Pr.Cz.col(1)));
      const Eigen::Matrix<double, 1, Eigen::Dynamic> reach = delta.transpose() * Pr.f.leftCols(k);
      const double tol = 1e-10 * delta.norm() * Pr.f.leftCols(k).colwise().norm().maxCoeff();
      const int s = reach.maxCoeff() <= tol ? 1 : reach.minCoeff() >= -tol ? -1 : 0;
      if (s == 0 || !(tol > 0)) continue;
      facets.offer(s * h, Vec6(s * (h * Ua + Pr.P * delta)));
      if (facets.outside()) return true;
    }
    return false;
  }
};

}  // namespace

std::optional<GraspQuality> threePolygonQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, int k) {
  if (k < 3 || k > kMaxEdges || W.cols() != 3 * k || !W.allFinite()) return std::nullopt;
  const double scale = W.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return std::nullopt;
  std::array<Polygon, 3> poly;
  Eigen::Matrix<double, 9, 6> S;
  for (int i = 0; i < 3; ++i)
    if (!buildPolygon(W, i, k, scale, poly[i], S)) return std::nullopt;
  // g = S u ranges over a 6-D subspace of R⁹: C g = 0 (C's rows: an orthonormal basis of its complement).
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 9, 6>> qr(S);
  // Rank below 6: some u ≠ 0 has Aᵢᵀu = 0 for every contact (identical or collinear contacts), so every
  // wrench lies on the hyperplane u·w = 0 through the origin: not force closure.
  if (qr.rank() < 6) return GraspQuality{};
  const Eigen::Matrix<double, 9, 9> Q = qr.householderQ();
  const Eigen::Matrix<double, 6, 9> Pinv = qr.solve(Eigen::Matrix<double, 9, 9>::Identity());
  if (!Pinv.allFinite()) return std::nullopt;
  Vec3 c0 = Vec3::Zero();
  Eigen::Matrix<double, 9, 1> a_all;
  for (int i = 0; i < 3; ++i) {
    poly[i].C = Q.block<3, 3>(3 * i, 6).transpose();
    poly[i].P = Pinv.middleCols<3>(3 * i);
    c0 += poly[i].C * poly[i].a;
    a_all.segment<3>(3 * i) = poly[i].a;
  }
  // c0 = 0: a is in the range of S, so u = S⁺a puts every wrench on the hyperplane u·w = 1, which misses the
  // origin: not force closure (three contacts sharing one normal, e.g. on one face of a box or a key).
  if (!(c0.norm() > 1e-12)) return GraspQuality{};
  const Vec6 Ua = Pinv * a_all;
  for (auto& p : poly) {
    p.v.leftCols(k) = p.C * p.e.leftCols(k);
    for (int j = 0; j < k; ++j) p.z.col(j) = p.v.col(j).cross(c0);
    p.U.leftCols(k) = p.P * p.e.leftCols(k);
    for (int c = 0; c < 3; ++c) p.Cz.col(c) = p.C.col(c).cross(c0);
  }
  Facets facets(W, 1e-9 * scale);
  FacetEnumeration enumeration{poly, c0, Ua, k, facets};
  if (enumeration.edgeEdgeEdge() || enumeration.polygonEdgeVertex() || enumeration.twoPolygons())
    return facets.result();
  if (facets.empty()) return std::nullopt;
  return facets.result();
}

}  // namespace tipgrasp::grasping::detail

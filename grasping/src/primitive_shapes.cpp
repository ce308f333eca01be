#include "tipgrasp/grasping/primitive_shapes.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {
namespace {

TriangleMesh build(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3i>& t) {
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.col(static_cast<Eigen::Index>(i)) = t[i];
  return m;
}

void requirePositive(double x, const char* what) {
  if (!(x > 0) || !std::isfinite(x))
    throw InvalidArgument(describeMismatch(what, "a positive finite length in metres", std::to_string(x)));
}

}  // namespace

TriangleMesh makeBox(const Eigen::Vector3d& size) {
  for (int i = 0; i < 3; ++i) requirePositive(size[i], "makeBox size");
  const Eigen::Vector3d h = 0.5 * size;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  // Faces as quads (CCW from outside), split into two triangles.
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Eigen::Vector3i> t;
  for (const auto& f : q) {
    t.emplace_back(f[0], f[1], f[2]);
    t.emplace_back(f[0], f[2], f[3]);
  }
  return build(v, t);
}

TriangleMesh makeFrustum(double r_bottom, double r_top, double height, int segments) {
  requirePositive(r_bottom, "makeFrustum r_bottom");
  requirePositive(r_top, "makeFrustum r_top");
  requirePositive(height, "makeFrustum height");
  if (segments < 3)
    throw InvalidArgument(describeMismatch("makeFrustum segments", "at least 3", std::to_string(segments)));
  std::vector<Eigen::Vector3d> v;
  const double z0 = -0.5 * height, z1 = 0.5 * height;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * std::numbers::pi * i / segments;
    v.emplace_back(r_bottom * std::cos(a), r_bottom * std::sin(a), z0);
    v.emplace_back(r_top * std::cos(a), r_top * std::sin(a), z1);
  }
  const int cb = static_cast<int>(v.size());
  v.emplace_back(0, 0, z0);
  const int ct = static_cast<int>(v.size());
  v.emplace_back(0, 0, z1);
  std::vector<Eigen::Vector3i> t;
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    t.emplace_back(b0, b1, t1);
    t.emplace_back(b0, t1, t0);
    t.emplace_back(cb, b1, b0);
    t.emplace_back(ct, t0, t1);
  }
  return build(v, t);
}

TriangleMesh makeSphere(double radius, int subdivisions) {
  requirePositive(radius, "makeSphere radius");
  const double p = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0},
                                    {0, -1, p}, {0, 1, p}, {0, -1, -p}, {0, 1, -p},
                                    {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<Eigen::Vector3i> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& f : t) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.emplace_back(f[0], a, c);
      next.emplace_back(f[1], b, a);
      next.emplace_back(f[2], c, b);
      next.emplace_back(a, b, c);
    }
    t.swap(next);
  }
  for (auto& x : v) x *= radius;
  return build(v, t);
}

TriangleMesh makeTriangularPrism(double side, double length) {
  requirePositive(side, "makeTriangularPrism side");
  requirePositive(length, "makeTriangularPrism length");
  const double h = side * std::sqrt(3.0) / 2;
  // Triangle in xz centred on its centroid; extruded along y.
  const Eigen::Vector2d c[3] = {{-side / 2, -h / 3}, {side / 2, -h / 3}, {0, 2 * h / 3}};
  std::vector<Eigen::Vector3d> v;
  for (int e = 0; e < 2; ++e)
    for (const auto& p : c) v.emplace_back(p.x(), e == 0 ? -length / 2 : length / 2, p.y());
  std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {3, 5, 4}};  // end caps
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    t.emplace_back(i, i + 3, j + 3);
    t.emplace_back(i, j + 3, j);
  }
  return build(v, t);
}

}  // namespace tipgrasp::grasping

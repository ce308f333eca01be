#pragma once
// 2-D convex hull (Andrew's monotone chain) and the distance of a point outside it; internal to perception.

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

namespace tipgrasp::perception::detail {

/// Hull vertices counter-clockwise, no repeated first vertex. Fewer than 3 distinct points: those points.
inline std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// 0 inside (or on) the hull, else the distance to it. An empty hull: infinity.
inline double distanceOutsideHull(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q) {
  if (h.empty()) return std::numeric_limits<double>::infinity();
  if (h.size() == 1) return (q - h[0]).norm();
  bool inside = h.size() >= 3;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d a = h[i], b = h[(i + 1) % h.size()];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * ab - q).norm());
    if (ab.x() * (q.y() - a.y()) - ab.y() * (q.x() - a.x()) < 0) inside = false;
  }
  return inside ? 0.0 : best;
}

}  // namespace tipgrasp::perception::detail

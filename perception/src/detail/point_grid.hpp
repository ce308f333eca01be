#pragma once
// A uniform grid over 3-D points for fixed-radius neighbour queries (cell = radius: a query visits 27 cells);
// internal to perception. Clustering, normals and pixel assignment on a 640x480 frame's few thousand
// downsampled points: measured 3-5x faster than PCL's kd-tree radius searches there (bench_perception).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace tipgrasp::perception::detail {

class PointGrid {
 public:
  PointGrid(const Eigen::Matrix3Xd& points, double cell) : points_(&points), inv_cell_(1.0 / cell) {
    cells_.reserve(static_cast<std::size_t>(points.cols()));
    for (Eigen::Index i = 0; i < points.cols(); ++i)
      cells_[key(points.col(i))].push_back(static_cast<int>(i));
  }

  /// Calls f(index, squared distance) for every point within `radius` (≤ the cell size) of q.
  template <typename F>
  void forEachWithin(const Eigen::Vector3d& q, double radius, F&& f) const {
    const double r2 = radius * radius;
    const long cx = coord(q.x()), cy = coord(q.y()), cz = coord(q.z());
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (int j : it->second) {
            const double d2 = (points_->col(j) - q).squaredNorm();
            if (d2 <= r2) f(j, d2);
          }
        }
  }

 private:
  long coord(double v) const { return static_cast<long>(std::floor(v * inv_cell_)); }
  static std::uint64_t pack(long x, long y, long z) {
    auto u = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & 0x1fffff; };
    return u(x) | (u(y) << 21) | (u(z) << 42);
  }
  std::uint64_t key(const Eigen::Vector3d& p) const { return pack(coord(p.x()), coord(p.y()), coord(p.z())); }

  const Eigen::Matrix3Xd* points_;
  double inv_cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

}  // namespace tipgrasp::perception::detail

#include "detail/box_fit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace tipgrasp::perception::detail {
namespace {

// The q-quantile (q in [0, 1]) of v, by partial sort of a copy.
double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// The edge direction's angle in the table's basis (e1, e2), in [0, π/2): the circular mean of four times the
// side faces' horizontal normal angles (a box's side normals are a quarter turn apart), weighted by their
// horizontal length; NaN when fewer than 30 points face sideways or their angles do not agree.
double angleFromSideNormals(const Eigen::Matrix3Xd& normals, const Eigen::Vector3d& up,
                            const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  double c = 0.0, s = 0.0, weight = 0.0;
  int sideways = 0;
  for (Eigen::Index i = 0; i < normals.cols(); ++i) {
    const Eigen::Vector3d n = normals.col(i);
    if (std::abs(n.dot(up)) >= 0.5) continue;
    const double x = n.dot(e1), y = n.dot(e2), w = std::hypot(x, y);
    const double phi = std::atan2(y, x);
    c += w * std::cos(4.0 * phi);
    s += w * std::sin(4.0 * phi);
    weight += w;
    ++sideways;
  }
  if (sideways < 30 || std::hypot(c, s) < 0.3 * weight) return std::numeric_limits<double>::quiet_NaN();
  const double theta = 0.25 * std::atan2(s, c);
  return theta < 0.0 ? theta + 0.5 * std::numbers::pi : theta;
}

// The angle in [0, π/2), 1° apart, whose footprint rectangle (the points' full extent) has the least area.
double leastAreaAngle(const Eigen::Matrix2Xd& q) {
  double best = 0.0, least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 90; ++k) {
    const double theta = k * std::numbers::pi / 180.0;
    const Eigen::Vector2d u(std::cos(theta), std::sin(theta)), v(-u.y(), u.x());
    const Eigen::VectorXd a = u.transpose() * q, b = v.transpose() * q;
    const double area = (a.maxCoeff() - a.minCoeff()) * (b.maxCoeff() - b.minCoeff());
    if (area < least) {
      least = area;
      best = theta;
    }
  }
  return best;
}

// Where the face with outward normal `out` lies along it (`along`: each point's coordinate along `out`, or
// along its opposite for an outward normal that points the other way): the median coordinate of the points
// whose normal is within 30° of `out` where at least 30 face it (a face's noise is symmetric about it),
// else the points' `q` quantile of `along` (a face nobody saw ends where the points end).
double facePosition(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& normals,
                    const Eigen::Vector3d& out, const std::vector<double>& along, double q) {
  std::vector<double> facing;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (normals.col(i).dot(out) > std::cos(std::numbers::pi / 6))
      facing.push_back(along[static_cast<std::size_t>(i)]);
  if (facing.size() >= 30) return quantile(facing, 0.5);
  return quantile(along, q);
}

// Distance of p_B (box frame: origin at the bottom face's centre, half extents h, height h.z() * 2 above it)
// to the box's surface, the bottom face excepted.
double distanceToSurface(const Eigen::Vector3d& p_B, const Eigen::Vector3d& half) {
  const Eigen::Vector3d c(p_B.x(), p_B.y(), p_B.z() - half.z());  // about the box's centre
  const Eigen::Vector3d outside = (c.cwiseAbs() - half).cwiseMax(0.0);
  if (outside.squaredNorm() > 0.0) return outside.norm();
  return std::min({half.x() - std::abs(c.x()), half.y() - std::abs(c.y()), half.z() - c.z()});
}

// Share of the top face's cells holding a point of `points_B` (box frame) on the top: within 1 cm of its
// height, normal within 37° of up. The cells are a fifth of the shorter side, 6 to 10 mm (the cluster's
// points are 4 mm apart).
double topCoverage(const Eigen::Matrix3Xd& points_B, const Eigen::Matrix3Xd& normals_B,
                   const Eigen::Vector3d& size) {
  const double cell = std::clamp(std::min(size.x(), size.y()) / 5.0, 0.006, 0.01);
  const int nx = std::max(1, static_cast<int>(std::ceil(size.x() / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil(size.y() / cell)));
  std::vector<char> seen(static_cast<std::size_t>(nx * ny), 0);
  for (Eigen::Index i = 0; i < points_B.cols(); ++i) {
    const Eigen::Vector3d p = points_B.col(i);
    if (p.z() < size.z() - 0.01 || normals_B(2, i) < 0.8) continue;
    const int ix = static_cast<int>(std::floor((p.x() + 0.5 * size.x()) / cell));
    const int iy = static_cast<int>(std::floor((p.y() + 0.5 * size.y()) / cell));
    if (ix >= 0 && iy >= 0 && ix < nx && iy < ny) seen[static_cast<std::size_t>(iy * nx + ix)] = 1;
  }
  return static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / static_cast<double>(seen.size());
}

// The points of a cloud hashed by cubic cells `radius` m wide, for "is any point within `radius`" queries.
class PointsNear {
 public:
  PointsNear(const Eigen::Matrix3Xd& points, double radius) : points_(points), radius_(radius) {
    for (Eigen::Index i = 0; i < points.cols(); ++i) cells_[key(index(points.col(i)))].push_back(i);
  }
  // Whether a point lies within `radius` of p.
  bool any(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = index(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const Eigen::Index i : it->second)
            if ((points_.col(i) - p).squaredNorm() < radius_ * radius_) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i index(const Eigen::Vector3d& p) const { return (p / radius_).array().floor().cast<int>(); }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    const auto part = [](int v) {
      return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v) & 0x1FFFFFu);
    };
    return part(c.x()) | (part(c.y()) << 21) | (part(c.z()) << 42);
  }
  const Eigen::Matrix3Xd& points_;
  double radius_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Index>> cells_;
};

}  // namespace

BoxFit fitBox(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& normals, const TablePlane& table) {
  BoxFit box;
  const Eigen::Index n = points.cols();
  if (n < 20) return box;
  const Eigen::Vector3d up = table.normal.normalized(), e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  Eigen::Matrix2Xd q(2, n);
  for (Eigen::Index i = 0; i < n; ++i)
    q.col(i) = Eigen::Vector2d(e1.dot(points.col(i)), e2.dot(points.col(i)));
  double theta = angleFromSideNormals(normals, up, e1, e2);
  if (!std::isfinite(theta)) theta = leastAreaAngle(q);
  const Eigen::Vector3d u = std::cos(theta) * e1 + std::sin(theta) * e2, v = up.cross(u);
  std::vector<double> a(static_cast<std::size_t>(n)), b(a.size()), h(a.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    a[static_cast<std::size_t>(i)] = u.dot(points.col(i));
    b[static_cast<std::size_t>(i)] = v.dot(points.col(i));
    h[static_cast<std::size_t>(i)] = table.distance(points.col(i));
  }
  const double a0 = facePosition(points, normals, -u, a, 0.005),
               a1 = facePosition(points, normals, u, a, 0.995);
  const double b0 = facePosition(points, normals, -v, b, 0.005),
               b1 = facePosition(points, normals, v, b, 0.995);
  const double top = facePosition(points, normals, up, h, 0.995);
  if (!(a1 > a0 && b1 > b0 && top > 0.0)) return box;
  box.axes_C.col(0) = u;
  box.axes_C.col(1) = v;
  box.axes_C.col(2) = up;
  box.size = Eigen::Vector3d(a1 - a0, b1 - b0, top);
  // The bottom's centre: on the table (distance 0) under the footprint's middle.
  const Eigen::Vector3d mid = 0.5 * (a0 + a1) * u + 0.5 * (b0 + b1) * v;
  box.bottom_center_C = mid - table.distance(mid) * up;

  const Eigen::Matrix3Xd points_B = box.axes_C.transpose() * (points.colwise() - box.bottom_center_C);
  const Eigen::Matrix3Xd normals_B = box.axes_C.transpose() * normals;
  std::vector<double> squared(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = distanceToSurface(points_B.col(i), 0.5 * box.size);
    squared[static_cast<std::size_t>(i)] = d * d;
  }
  std::sort(squared.begin(), squared.end());
  const auto kept = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n)));
  double sum = 0.0;
  for (std::size_t i = 0; i < kept; ++i) sum += squared[i];
  box.rms = std::sqrt(sum / static_cast<double>(kept));
  box.top_coverage = topCoverage(points_B, normals_B, box.size);
  box.valid = true;
  return box;
}

void sampleUnseenBoxSurface(const BoxFit& box, double spacing, const Eigen::Matrix3Xd& observed,
                            double clearance, Eigen::Matrix3Xd& points, Eigen::Matrix3Xd& normals) {
  const PointsNear near_observed(observed, clearance);
  std::vector<Eigen::Vector3d> p_out, n_out;
  const Eigen::Vector3d half = 0.5 * box.size;
  // Faces: outward axis k with sign s (the bottom, −z, excepted).
  for (int k = 0; k < 3; ++k)
    for (int sign = -1; sign <= 1; sign += 2) {
      if (k == 2 && sign < 0) continue;
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const int ni = std::max(1, static_cast<int>(std::ceil(box.size(i) / spacing)));
      const int nj = std::max(1, static_cast<int>(std::ceil(box.size(j) / spacing)));
      Eigen::Vector3d normal_B = Eigen::Vector3d::Zero();
      normal_B(k) = sign;
      for (int a = 0; a < ni; ++a)
        for (int b = 0; b < nj; ++b) {
          Eigen::Vector3d c;  // about the box's centre
          c(k) = sign * half(k);
          c(i) = -half(i) + (a + 0.5) * box.size(i) / ni;
          c(j) = -half(j) + (b + 0.5) * box.size(j) / nj;
          const Eigen::Vector3d p_C =
              box.bottom_center_C + box.axes_C * (c + Eigen::Vector3d(0, 0, half.z()));
          if (near_observed.any(p_C)) continue;
          p_out.push_back(p_C);
          n_out.push_back(box.axes_C * normal_B);
        }
    }
  const Eigen::Index first = points.cols(), added = static_cast<Eigen::Index>(p_out.size());
  points.conservativeResize(3, first + added);
  normals.conservativeResize(3, first + added);
  for (Eigen::Index m = 0; m < added; ++m) {
    points.col(first + m) = p_out[static_cast<std::size_t>(m)];
    normals.col(first + m) = n_out[static_cast<std::size_t>(m)];
  }
}

}  // namespace tipgrasp::perception::detail

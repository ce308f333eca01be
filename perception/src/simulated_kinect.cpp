#include "tipgrasp/perception/simulated_kinect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"

namespace tipgrasp::perception {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Surface {
  float z = kInf;      // camera-frame depth
  int owner = -1;      // −1 nothing, 0 table, k object k − 1
  float cos_view = 1;  // |cos| of the angle between the viewing ray and the surface normal
};

// Rasterizes one mesh (vertices already in the camera frame) into the z-buffer, perspective-correct depth.
void rasterize(const Eigen::Matrix3Xd& V_C, const Eigen::Matrix3Xi& T, int owner, const CameraIntrinsics& k,
               std::vector<Surface>& zbuf) {
  const double near = 0.05;
  for (Eigen::Index t = 0; t < T.cols(); ++t) {
    const Eigen::Vector3d a = V_C.col(T(0, t)), b = V_C.col(T(1, t)), c = V_C.col(T(2, t));
    if (a.z() < near || b.z() < near || c.z() < near) continue;
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    const double ua = k.fx * a.x() / a.z() + k.cx, va = k.fy * a.y() / a.z() + k.cy;
    const double ub = k.fx * b.x() / b.z() + k.cx, vb = k.fy * b.y() / b.z() + k.cy;
    const double uc = k.fx * c.x() / c.z() + k.cx, vc = k.fy * c.y() / c.z() + k.cy;
    const double area = (ub - ua) * (vc - va) - (uc - ua) * (vb - va);
    if (std::abs(area) < 1e-12) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({ua, ub, uc}))));
    const int u1 = std::min(k.width - 1, static_cast<int>(std::floor(std::max({ua, ub, uc}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({va, vb, vc}))));
    const int v1 = std::min(k.height - 1, static_cast<int>(std::floor(std::max({va, vb, vc}))));
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        // Pixel centres at integer coordinates (u, v) as in the back-projection (u − cx) z / fx.
        const double pu = u, pv = v;
        const double w0 = ((ub - pu) * (vc - pv) - (uc - pu) * (vb - pv)) / area;
        const double w1 = ((uc - pu) * (va - pv) - (ua - pu) * (vc - pv)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double inv_z = w0 / a.z() + w1 / b.z() + w2 / c.z();
        const float z = static_cast<float>(1.0 / inv_z);
        Surface& s = zbuf[static_cast<std::size_t>(v) * k.width + u];
        if (z >= s.z) continue;
        const Eigen::Vector3d ray = Eigen::Vector3d((pu - k.cx) / k.fx, (pv - k.cy) / k.fy, 1.0).normalized();
        s.z = z;
        s.owner = owner;
        s.cos_view = static_cast<float>(std::abs(n.dot(ray)));
      }
  }
}

Eigen::Matrix3Xd toCamera(const Pose& X_CW, const Pose& X_WO, const Eigen::Matrix3Xd& V_O) {
  const Pose X_CO = X_CW * X_WO;
  return (X_CO.linear() * V_O).colwise() + X_CO.translation();
}

}  // namespace

Pose lookAtCamera(const Eigen::Vector3d& target, double distance, double elevation, double azimuth) {
  const Eigen::Vector3d eye =
      target + distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose X_WC = Pose::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

RenderedFrame renderKinect(const SimulatedScene& scene, const CameraIntrinsics& k, const Pose& X_WC,
                           const KinectNoiseOptions& noise, Rng& rng) {
  k.validate("renderKinect");
  if (scene.objects.size() > 254)
    throw InvalidArgument(describeMismatch("renderKinect", "at most 254 objects (8-bit labels)",
                                           std::to_string(scene.objects.size())));
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  std::vector<Surface> zbuf(n);
  const Pose X_CW = X_WC.inverse();
  // Table: a slab whose top is z = 0.
  {
    TriangleMesh table = grasping::makeBox({scene.table_length, scene.table_width, scene.table_thickness});
    Pose X_WT = Pose::Identity();
    X_WT.translation() = Eigen::Vector3d(0, 0, -0.5 * scene.table_thickness);
    rasterize(toCamera(X_CW, X_WT, table.vertices), table.triangles, 0, k, zbuf);
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& o = scene.objects[i];
    if (!o.mesh || o.mesh->numTriangles() == 0)
      throw InvalidArgument(
          describeMismatch("renderKinect object '" + o.id + "'", "a mesh with triangles", "none"));
    if (!o.mesh->vertices.allFinite())
      throw InvalidArgument(
          describeMismatch("renderKinect object '" + o.id + "'", "finite vertices", "NaN or inf"));
    rasterize(toCamera(X_CW, o.X_WO, o.mesh->vertices), o.mesh->triangles, static_cast<int>(i) + 1, k, zbuf);
  }

  RenderedFrame out;
  out.depth = DepthImage{k.width, k.height, 1, std::vector<std::uint16_t>(n, 0)};
  out.color = ColorImage{k.width, k.height, 3, std::vector<std::uint8_t>(3 * n, 0)};
  out.labels = LabelImage{k.width, k.height, 1, std::vector<std::uint8_t>(n, 0)};
  out.true_depth.assign(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(zbuf[i].z)) out.true_depth[i] = zbuf[i].z;

  auto at = [&](int u, int v) -> const Surface* {
    if (u < 0 || v < 0 || u >= k.width || v >= k.height) return nullptr;
    return &zbuf[static_cast<std::size_t>(v) * k.width + u];
  };
  const double half_pi = 0.5 * M_PI;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      const Surface& s0 = zbuf[i];
      // Colour: Lambertian shading under a light at the camera, a little sensor noise.
      if (s0.owner >= 0) {
        const auto& base = s0.owner == 0 ? scene.table_color : scene.objects[s0.owner - 1].color;
        const double shade = 0.35 + 0.65 * s0.cos_view;
        for (int c = 0; c < 3; ++c) {
          const double val = base[c] * shade + (noise.enabled ? 2.0 * rng.normal() : 0.0);
          out.color.data[3 * i + c] = static_cast<std::uint8_t>(std::clamp(val, 0.0, 255.0));
        }
      }
      const Surface* s = &s0;
      double theta = std::acos(std::clamp(static_cast<double>(s0.cos_view), 0.0, 1.0));
      if (noise.enabled && s0.owner >= 0) {
        // Lateral noise: the return comes from a pixel displaced by N(0, σ_L(θ)).
        const double sigma_l = noise.lateral_sigma_px + 0.035 * theta / std::max(half_pi - theta, 1e-3);
        const int du = static_cast<int>(std::lround(sigma_l * rng.normal()));
        const int dv = static_cast<int>(std::lround(sigma_l * rng.normal()));
        s = at(u + du, v + dv);
        if (!s) continue;
        theta = std::acos(std::clamp(static_cast<double>(s->cos_view), 0.0, 1.0));
      }
      if (s->owner < 0 || !std::isfinite(s->z)) continue;
      double z = s->z;
      if (z < noise.min_range || z > noise.max_range) continue;
      if (noise.enabled) {
        if (theta > noise.grazing_angle) continue;
        if (theta > noise.grazing_start &&
            rng.uniform01() < (theta - noise.grazing_start) / (noise.grazing_angle - noise.grazing_start))
          continue;
        bool edge = false;
        for (const auto& [a, b] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
          const Surface* nb = at(u + a, v + b);
          if (nb && (!std::isfinite(nb->z) || std::abs(nb->z - s0.z) > noise.edge_jump)) edge = true;
        }
        if (edge && rng.uniform01() < noise.edge_dropout_probability) continue;
        const double sigma_z = noise.axial_a + noise.axial_b * (z - noise.axial_z0) * (z - noise.axial_z0);
        z += sigma_z * rng.normal();
        const double fb = k.fx * noise.baseline;
        const double disparity = std::round(fb / z / noise.disparity_step_px) * noise.disparity_step_px;
        if (!(disparity > 0)) continue;
        z = fb / disparity;
      }
      const long mm = std::lround(1000.0 * z);
      if (mm <= 0 || mm > 65535) continue;
      out.depth.data[i] = static_cast<std::uint16_t>(mm);
      out.labels.data[i] = static_cast<std::uint8_t>(s->owner);
    }
  return out;
}

}  // namespace tipgrasp::perception

#include "tipgrasp/kinematics/self_collision.hpp"

#include <algorithm>

#include "tipgrasp/kinematics/fcl_geometry.hpp"

namespace tipgrasp::kinematics {
namespace {

struct ShapeGeometry {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Pose X_LS;
  Eigen::Vector3d centre_S;  ///< centre of a sphere bounding the shape, in S
  double radius = 0.0;       ///< its radius
};

ShapeGeometry makeGeometry(const CollisionShape& s) {
  ShapeGeometry g;
  g.X_LS = s.X_LS;
  g.centre_S.setZero();
  g.geometry = makeFclGeometry(s);
  switch (s.type) {
    case CollisionShape::Type::Box:
      g.radius = 0.5 * s.size.norm();
      break;
    case CollisionShape::Type::Cylinder:
      g.radius = std::hypot(s.size[0], 0.5 * s.size[1]);
      break;
    case CollisionShape::Type::Sphere:
      g.radius = s.size[0];
      break;
    case CollisionShape::Type::Mesh: {
      const Eigen::Vector3d lo = s.mesh->vertices.rowwise().minCoeff(),
                            hi = s.mesh->vertices.rowwise().maxCoeff();
      g.centre_S = 0.5 * (lo + hi);
      g.radius = 0.5 * (hi - lo).norm();
      break;
    }
  }
  return g;
}

}  // namespace

struct SelfCollisionChecker::Impl {
  std::vector<std::vector<ShapeGeometry>> shapes;  // per link
  std::vector<std::pair<int, int>> pairs;          // checked link pairs

  bool pairCollides(const HandData& data, int a, int b) const {
    const Pose& X_HA = data.X_HL[a];
    const Pose& X_HB = data.X_HL[b];
    for (const auto& sa : shapes[a]) {
      const Pose X_HSa = X_HA * sa.X_LS;
      const Eigen::Vector3d ca = X_HSa * sa.centre_S;
      for (const auto& sb : shapes[b]) {
        const Pose X_HSb = X_HB * sb.X_LS;
        const Eigen::Vector3d cb = X_HSb * sb.centre_S;
        const double r = sa.radius + sb.radius;
        if ((ca - cb).squaredNorm() > r * r) continue;  // bounding spheres apart
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        if (fcl::collide(sa.geometry.get(), X_HSa, sb.geometry.get(), X_HSb, request, result) > 0)
          return true;
      }
    }
    return false;
  }
};

SelfCollisionChecker::SelfCollisionChecker(const HandModel& model) : impl_(std::make_unique<Impl>()) {
  const auto& links = model.links();
  impl_->shapes.resize(links.size());
  for (std::size_t i = 0; i < links.size(); ++i)
    for (const auto& s : links[i].collision) impl_->shapes[i].push_back(makeGeometry(s));
  const auto& excluded = model.excludedCollisionPairs();
  for (int a = 0; a < static_cast<int>(links.size()); ++a) {
    if (impl_->shapes[a].empty()) continue;
    for (int b = a + 1; b < static_cast<int>(links.size()); ++b) {
      if (impl_->shapes[b].empty()) continue;
      if (std::binary_search(excluded.begin(), excluded.end(), std::make_pair(a, b))) continue;
      impl_->pairs.emplace_back(a, b);
    }
  }
}

SelfCollisionChecker::~SelfCollisionChecker() = default;
SelfCollisionChecker::SelfCollisionChecker(SelfCollisionChecker&&) noexcept = default;
SelfCollisionChecker& SelfCollisionChecker::operator=(SelfCollisionChecker&&) noexcept = default;

bool SelfCollisionChecker::inCollision(const HandData& data) const {
  for (const auto& [a, b] : impl_->pairs)
    if (impl_->pairCollides(data, a, b)) return true;
  return false;
}

std::vector<std::pair<int, int>> SelfCollisionChecker::collidingPairs(const HandData& data) const {
  std::vector<std::pair<int, int>> out;
  for (const auto& [a, b] : impl_->pairs)
    if (impl_->pairCollides(data, a, b)) out.emplace_back(a, b);
  return out;
}

std::size_t SelfCollisionChecker::numCheckedPairs() const {
  return impl_->pairs.size();
}

}  // namespace tipgrasp::kinematics

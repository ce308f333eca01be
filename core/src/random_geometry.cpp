#include "tipgrasp/core/random_geometry.hpp"

namespace tipgrasp {

Eigen::Vector3d normalVector3(Rng& rng) {
  const double x = rng.normal();
  const double y = rng.normal();
  const double z = rng.normal();
  return {x, y, z};
}

Eigen::Vector3d uniformVector3(Rng& rng, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double x = rng.uniform(lo.x(), hi.x());
  const double y = rng.uniform(lo.y(), hi.y());
  const double z = rng.uniform(lo.z(), hi.z());
  return {x, y, z};
}

Eigen::Vector3d uniformVector3(Rng& rng, double lo, double hi) {
  return uniformVector3(rng, Eigen::Vector3d::Constant(lo), Eigen::Vector3d::Constant(hi));
}

Eigen::Quaterniond uniformRotation(Rng& rng) {
  const double w = rng.normal();
  const double x = rng.normal();
  const double y = rng.normal();
  const double z = rng.normal();
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

}  // namespace tipgrasp

#pragma once
/// Random vectors and rotations drawn from an Rng in a fixed order.
///
/// Two draws must never be the arguments of one call (`Eigen::Vector3d(rng.normal(), rng.normal(), ...)`):
/// C++ leaves the order in which arguments are evaluated unspecified, GCC evaluates them right to left and
/// clang left to right, and the same seed would give different vectors (and plans, forests, scenes) with
/// each compiler. These helpers draw x, then y, then z.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tipgrasp/core/rng.hpp"

namespace tipgrasp {

/// Three standard normals, drawn in the order x, y, z.
Eigen::Vector3d normalVector3(Rng& rng);

/// A vector uniform in the box [lo, hi) (per axis), drawn in the order x, y, z.
Eigen::Vector3d uniformVector3(Rng& rng, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// A vector uniform in the cube [lo, hi)³, drawn in the order x, y, z.
Eigen::Vector3d uniformVector3(Rng& rng, double lo, double hi);

/// A rotation uniform on SO(3): the unit quaternion of four standard normals drawn in the order w, x, y, z.
Eigen::Quaterniond uniformRotation(Rng& rng);

}  // namespace tipgrasp

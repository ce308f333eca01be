#pragma once
/// Closed triangle meshes of simple shapes, centred at the origin, counter-clockwise seen from outside,
/// metres. Used for catalog objects that have no scan (box, pen, ball, ...).

#include "tipgrasp/core/types.hpp"

namespace tipgrasp::grasping {

/// Axis-aligned box with full side lengths (x, y, z).
TriangleMesh makeBox(const Eigen::Vector3d& size);
/// Frustum of a cone along z from z = −h/2 (radius r_bottom) to +h/2 (radius r_top); a cylinder when equal.
TriangleMesh makeFrustum(double r_bottom, double r_top, double height, int segments = 48);
/// Sphere of radius r (an icosphere with `subdivisions` refinements).
TriangleMesh makeSphere(double radius, int subdivisions = 3);
/// Prism along y over an equilateral triangle of side `side` in the xz-plane (the Toblerone shape).
TriangleMesh makeTriangularPrism(double side, double length);

}  // namespace tipgrasp::grasping

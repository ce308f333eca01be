#pragma once
/// The convex hull of points in 3-D (qhull), and how faithfully an object's convex hull stands for the
/// object: MuJoCo collides a mesh as its convex hull, so a contact the planner put on a concave part of the
/// surface is touched in the simulation where the hull is, not where the mesh is. Units: metres.

#include <Eigen/Core>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::grasping {

struct ConvexHull3d {
  /// Facet planes (n, d): unit outward normal n, and n·x + d ≤ 0 for x in the hull.
  std::vector<Eigen::Vector4d> planes;
  double volume = 0.0;  ///< m³
  /// Distance from x to the hull's surface, m: > 0 inside, < 0 outside (then a lower bound of the
  /// distance, the largest facet violation).
  double depthInside(const Eigen::Vector3d& x) const;
};

/// The hull of `points` (at least 4, not coplanar). Throws InvalidArgument otherwise.
ConvexHull3d convexHull(const Eigen::Matrix3Xd& points);

/// How far an object's surface lies inside its convex hull, m: the depth below the hull of each surface
/// sample, over all of them (max and mean) and of the volume (the hull's volume over the mesh's, ≥ 1 for a
/// watertight mesh; 1 for a convex one). {"hull_volume_m3", "mesh_volume_m3", "volume_ratio",
/// "max_depth_m", "mean_depth_m", "samples_deeper_than_1mm"}. Mesh objects only (throws InvalidArgument for
/// a cloud).
Json hullFidelity(const ObjectModel& object);

/// The deepest of `contacts` below the object's convex hull, m (0 for contacts on it): how far the
/// simulation's fingertips stop short of where the planner put them.
double contactsBelowHull(const ConvexHull3d& hull, const std::vector<Contact>& contacts);

}  // namespace tipgrasp::grasping

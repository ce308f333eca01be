#include "tipgrasp/grasping/convex_hull.hpp"

#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <cstdio>
#include <limits>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {
namespace {

// qhull's messages on degenerate input go nowhere (the failure is reported by the exception).
FILE* quietSink() {
  static FILE* sink = std::fopen("/dev/null", "w");
  return sink;
}

// The divergence-theorem volume of a closed, outward-oriented mesh, m³.
double meshVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t)
    v += m.vertices.col(m.triangles(0, t))
             .dot(m.vertices.col(m.triangles(1, t)).cross(m.vertices.col(m.triangles(2, t)))) /
         6.0;
  return v;
}

}  // namespace

double ConvexHull3d::depthInside(const Eigen::Vector3d& x) const {
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& p : planes) depth = std::min(depth, -(p.head<3>().dot(x) + p[3]));
  return depth;
}

ConvexHull3d convexHull(const Eigen::Matrix3Xd& points_in) {
  if (points_in.cols() < 4 || !points_in.allFinite())
    throw InvalidArgument(describeMismatch("convexHull", "at least 4 finite points",
                                           std::to_string(points_in.cols()) + " points"));
  Eigen::Matrix3Xd points = points_in;  // qhull takes a non-const pointer
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, quietSink());
  char command[] = "qhull Qt FA Pp";  // triangulated facets, total volume
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.cols()), points.data(), False, command,
                                    nullptr, quietSink());
  ConvexHull3d hull;
  if (exitcode == 0) {
    qh_getarea(qh, qh->facet_list);  // sets totvol
    facetT* facet;
    FORALLfacets {
      hull.planes.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2], facet->offset);
    }
    hull.volume = qh->totvol;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (exitcode != 0)
    throw InvalidArgument(
        describeMismatch("convexHull", "points spanning a volume",
                         "coplanar or degenerate points (qhull exit " + std::to_string(exitcode) + ")"));
  return hull;
}

Json hullFidelity(const ObjectModel& object) {
  if (!object.hasMesh())
    throw InvalidArgument(
        describeMismatch("hullFidelity of '" + object.name() + "'", "a mesh object", "a cloud"));
  const auto hull = convexHull(object.mesh().vertices);
  const auto& samples = object.surfacePoints();
  double max_depth = 0.0, sum = 0.0;
  long deep = 0;
  for (Eigen::Index i = 0; i < samples.cols(); ++i) {
    const double d = std::max(0.0, hull.depthInside(samples.col(i)));
    max_depth = std::max(max_depth, d);
    sum += d;
    deep += d > 1e-3;
  }
  const double mesh_volume = meshVolume(object.mesh());
  return Json{{"hull_volume_m3", hull.volume},
              {"mesh_volume_m3", mesh_volume},
              {"volume_ratio", mesh_volume > 0 ? hull.volume / mesh_volume : 0.0},
              {"max_depth_m", max_depth},
              {"mean_depth_m", samples.cols() ? sum / static_cast<double>(samples.cols()) : 0.0},
              {"samples_deeper_than_1mm", deep},
              {"samples", samples.cols()}};
}

double contactsBelowHull(const ConvexHull3d& hull, const std::vector<Contact>& contacts) {
  double deepest = 0.0;
  for (const auto& c : contacts) deepest = std::max(deepest, hull.depthInside(c.p));
  return deepest;
}

}  // namespace tipgrasp::grasping

#include "tipgrasp/grasping/object_model.hpp"

#include <fcl/fcl.h>
#include <octomap/octomap.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include "detail/obb_tree_cache.hpp"
#include "detail/surface_index.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/kinematics/fcl_geometry.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"

namespace tipgrasp::grasping {
namespace {

// ObjectModelOptions::mass: none, or finite and > 0 (kg).
std::optional<double> checkedMass(const std::string& name, const std::optional<double>& mass) {
  if (mass && !(std::isfinite(*mass) && *mass > 0.0))
    throw ModelError(
        describeMismatch("object '" + name + "' mass", "kg, finite and > 0", formatValue(*mass)));
  return mass;
}

std::string formatSize(const Eigen::Vector3d& s, double factor, const char* unit) {
  std::ostringstream o;
  o.precision(4);
  o << s.x() * factor << " x " << s.y() * factor << " x " << s.z() * factor << " " << unit;
  return o.str();
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

ObjectModel ObjectModel::fromFile(const std::string& name, const std::filesystem::path& file,
                                  const ObjectModelOptions& options) {
  try {
    return fromMesh(name, kinematics::loadTriangleMesh(file), options);
  } catch (const FileError& e) {
    // No triangles: a point cloud, if it carries normals.
    if (std::string(e.what()).find("no triangles") == std::string::npos) throw;
    const auto cloud = kinematics::loadPointCloud(file);
    if (cloud.normals.cols() == 0)
      throw FileError(describeMismatch(file.string(),
                                       "a mesh with triangles, or a point cloud with normals (nx, ny, nz)",
                                       "points without normals"));
    return fromCloud(name, cloud.points, cloud.normals, options);
  }
}

namespace {

// RMS distance of the samples to their local planes (PCA of each one's 10 nearest samples; at most 2 000
// samples, evenly spread over the columns), metres: the noise of a sensed cloud.
double localPlaneRms(const Eigen::Matrix3Xd& points, const detail::SurfaceIndex& index) {
  const Eigen::Index n = points.cols(), stride = std::max<Eigen::Index>(1, n / 2000);
  double sum = 0.0;
  int counted = 0;
  for (Eigen::Index i = 0; i < n; i += stride) {
    const auto near = index.nearestK(points.col(i), 10);
    if (near.size() < 4) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (auto j : near) mean += points.col(static_cast<Eigen::Index>(j));
    mean /= static_cast<double>(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (auto j : near) {
      const Eigen::Vector3d d = points.col(static_cast<Eigen::Index>(j)) - mean;
      cov += d * d.transpose();
    }
    const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    const double dist = normal.dot(points.col(i) - mean);
    sum += dist * dist;
    ++counted;
  }
  return counted ? std::sqrt(sum / counted) : 0.0;
}

}  // namespace

ObjectModel ObjectModel::fromCloud(const std::string& name, const Eigen::Matrix3Xd& points_in,
                                   const Eigen::Matrix3Xd& normals_in, const ObjectModelOptions& options) {
  const std::string where = "object '" + name + "' (point cloud)";
  if (points_in.cols() != normals_in.cols())
    throw InvalidArgument(describeMismatch(
        where, "one normal per point",
        std::to_string(points_in.cols()) + " points, " + std::to_string(normals_in.cols()) + " normals"));
  const double scale = options.unit_scale * options.extra_scale;
  if (!(scale > 0))
    throw InvalidArgument(describeMismatch(where, "a positive unit scale", std::to_string(scale)));
  if (!options.observed.empty() && options.observed.size() != static_cast<std::size_t>(points_in.cols()))
    throw InvalidArgument(describeMismatch(
        where, "one observed flag per point (or none)",
        std::to_string(points_in.cols()) + " points, " + std::to_string(options.observed.size()) + " flags"));
  ObjectModel m;
  m.name_ = name;
  std::vector<Eigen::Vector3d> pts, nrm;
  std::vector<char> seen;
  for (Eigen::Index i = 0; i < points_in.cols(); ++i) {
    if (!points_in.col(i).allFinite()) {
      ++m.repair_.invalid_points_removed;
      continue;
    }
    const Eigen::Vector3d n = normals_in.col(i);
    const double len = n.norm();
    if (!n.allFinite() || !(len > 1e-9))
      throw InvalidArgument(describeMismatch(where + " point " + std::to_string(i),
                                             "a finite non-zero normal",
                                             n.allFinite() ? "a zero normal" : "NaN or inf in its normal"));
    pts.push_back(scale * points_in.col(i));
    nrm.push_back(n / len);
    seen.push_back(options.observed.empty() || options.observed[static_cast<std::size_t>(i)]);
  }
  if (pts.empty())
    throw ModelError(describeMismatch(where, "at least one point with finite coordinates",
                                      points_in.cols() == 0 ? "an empty cloud" : "only NaN points"));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo, centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    centroid += p;
  }
  centroid /= double(pts.size());
  const Eigen::Vector3d size = hi - lo;
  if (size.maxCoeff() > options.max_plausible_size)
    throw ModelError(describeMismatch(
        where, "a graspable object no larger than " + std::to_string(options.max_plausible_size) + " m",
        formatSize(size, 1.0, "m") + ". If the cloud is in millimetres, load it with unit mm"));
  if (size.maxCoeff() < options.min_plausible_size)
    throw ModelError(describeMismatch(
        where, "an object at least " + std::to_string(options.min_plausible_size) + " m across",
        formatSize(size, 1.0, "m")));
  // Samples: all points, or a seeded random subset.
  std::vector<std::size_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0);
  const std::size_t n = std::min(pts.size(), std::max<std::size_t>(options.num_surface_samples, 1));
  Rng rng(options.sampling_seed);
  for (std::size_t i = 0; i < n; ++i) std::swap(idx[i], idx[i + rng.uniformIndex(idx.size() - i)]);
  auto points = std::make_shared<Eigen::Matrix3Xd>(3, static_cast<Eigen::Index>(n));
  auto normals = std::make_shared<Eigen::Matrix3Xd>(3, static_cast<Eigen::Index>(n));
  auto observed = std::make_shared<std::vector<char>>(n);
  for (std::size_t i = 0; i < n; ++i) {
    points->col(static_cast<Eigen::Index>(i)) = pts[idx[i]];
    normals->col(static_cast<Eigen::Index>(i)) = nrm[idx[i]];
    (*observed)[i] = seen[idx[i]];
    m.num_inferred_ += !seen[idx[i]];
  }
  if (m.num_inferred_ > 0) m.observed_ = observed;
  m.points_ = points;
  m.normals_ = normals;
  m.surface_index_ = std::make_shared<const detail::SurfaceIndex>(m.points_);
  m.mesh_ = std::make_shared<TriangleMesh>();
  m.com_ = options.com ? *options.com : centroid;
  m.mass_ = checkedMass(name, options.mass);
  m.rests_flat_ = options.rests_flat;
  m.bbox_min_ = lo;
  m.bbox_max_ = hi;
  for (const auto& p : pts) m.max_radius_ = std::max(m.max_radius_, (p - m.com_).norm());
  m.repair_.components = 0;
  auto tree = std::make_shared<octomap::OcTree>(options.cloud_voxel_size);
  for (const auto& p : pts)
    tree->updateNode(octomap::point3d(float(p.x()), float(p.y()), float(p.z())), true);
  tree->updateInnerOccupancy();
  std::promise<std::shared_ptr<fcl::CollisionGeometryd>> octree;
  octree.set_value(std::make_shared<fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree)));
  m.bvh_ = octree.get_future().share();
  m.collision_margin_ = 2.0 * localPlaneRms(*points, *m.surface_index_);
  m.cloud_voxel_size_ = options.cloud_voxel_size;
  std::uint64_t h = kFnvOffsetBasis;
  h = fnv1a(points->data(), sizeof(double) * static_cast<std::size_t>(points->size()), h);
  h = fnv1a(normals->data(), sizeof(double) * static_cast<std::size_t>(normals->size()), h);
  h = fnv1a(m.com_.data(), sizeof(double) * 3, h);
  m.hash_ = h;
  return m;
}

namespace {

// A mesh as fromMesh repairs it: vertices (m) and triangles indexing them.
struct MeshSoup {
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> tris;
};

void checkMeshInput(const std::string& where, const TriangleMesh& mesh, const ObjectModelOptions& options) {
  if (!(options.unit_scale > 0) || !(options.extra_scale > 0))
    throw InvalidArgument(
        describeMismatch(where, "positive unit and extra scales",
                         std::to_string(options.unit_scale) + ", " + std::to_string(options.extra_scale)));
  if (mesh.numTriangles() == 0 || mesh.numVertices() == 0)
    throw ModelError(describeMismatch(where, "a mesh with triangles", "an empty mesh"));
  if (!mesh.vertices.allFinite())
    throw ModelError(describeMismatch(where, "finite vertex coordinates", "NaN or inf"));
  const int nv = static_cast<int>(mesh.numVertices());
  if (mesh.triangles.minCoeff() < 0 || mesh.triangles.maxCoeff() >= nv)
    throw ModelError(describeMismatch(where, "triangle indices within the vertex list",
                                      "an index outside [0, " + std::to_string(nv) + ")"));
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds(const std::vector<Eigen::Vector3d>& verts) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& v : verts) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

// Scales the vertices, merges those at identical positions (STL stores every triangle's corners
// separately), drops degenerate triangles and then unreferenced vertices.
MeshSoup repairMesh(const std::string& where, const TriangleMesh& mesh, double scale, MeshRepairReport& rep) {
  MeshSoup soup;
  std::map<std::array<double, 3>, int> unique;
  std::vector<int> remap(static_cast<std::size_t>(mesh.numVertices()));
  for (int i = 0; i < static_cast<int>(mesh.numVertices()); ++i) {
    const Eigen::Vector3d v = mesh.vertices.col(i) * scale;
    const auto [it, inserted] =
        unique.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(soup.verts.size()));
    if (inserted) soup.verts.push_back(v);
    remap[i] = it->second;
  }
  const auto [lo, hi] = bounds(soup.verts);
  const double diag = (hi - lo).norm();
  const auto& verts = soup.verts;
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
    const Eigen::Vector3i tri(remap[mesh.triangles(0, t)], remap[mesh.triangles(1, t)],
                              remap[mesh.triangles(2, t)]);
    const double twice_area = (verts[tri[1]] - verts[tri[0]]).cross(verts[tri[2]] - verts[tri[0]]).norm();
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || !(twice_area > 1e-12 * diag * diag)) {
      ++rep.degenerate_triangles_removed;
      continue;
    }
    soup.tris.push_back(tri);
  }
  if (soup.tris.empty())
    throw ModelError(describeMismatch(where, "a mesh with non-degenerate triangles",
                                      std::to_string(mesh.numTriangles()) + " triangles, all of zero area"));
  std::vector<int> used(soup.verts.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& tri : soup.tris)
    for (int c = 0; c < 3; ++c) {
      if (used[tri[c]] < 0) {
        used[tri[c]] = static_cast<int>(kept.size());
        kept.push_back(soup.verts[tri[c]]);
      }
      tri[c] = used[tri[c]];
    }
  rep.unreferenced_vertices_removed = soup.verts.size() - kept.size();
  soup.verts.swap(kept);
  return soup;
}

// Refuses a size outside the plausible range, naming the unit that would fix it.
void checkPlausibleSize(const std::string& where, const Eigen::Vector3d& size,
                        const ObjectModelOptions& options) {
  const double largest = size.maxCoeff();
  if (largest > options.max_plausible_size) {
    const double per_mm = 1.0 / (0.001 / options.unit_scale);
    throw ModelError(describeMismatch(
        where, "a graspable object no larger than " + std::to_string(options.max_plausible_size) + " m",
        formatSize(size, 1.0, "m") + " read with a unit of " + std::to_string(options.unit_scale) +
            " m. If the file is in millimetres, load it with unit mm (--unit mm), which makes it " +
            formatSize(size, 1.0 / per_mm, "m")));
  }
  if (largest < options.min_plausible_size)
    throw ModelError(describeMismatch(
        where, "an object at least " + std::to_string(options.min_plausible_size) + " m across",
        formatSize(size, 1.0, "m") + ". If the file is in metres, do not load it with unit mm"));
}

// Connected components and watertightness into `rep`; each component oriented outward (its signed volume
// about the surface centroid positive). Returns the area-weighted surface centroid.
Eigen::Vector3d orientComponents(MeshSoup& soup, MeshRepairReport& rep) {
  const auto& verts = soup.verts;
  UnionFind uf(static_cast<int>(verts.size()));
  std::unordered_map<std::uint64_t, int> edge_count;
  for (const auto& tri : soup.tris)
    for (int c = 0; c < 3; ++c) {
      const int a = tri[c], b = tri[(c + 1) % 3];
      uf.unite(a, b);
      ++edge_count[(static_cast<std::uint64_t>(std::min(a, b)) << 32) |
                   static_cast<std::uint64_t>(std::max(a, b))];
    }
  rep.watertight =
      std::all_of(edge_count.begin(), edge_count.end(), [](const auto& e) { return e.second == 2; });
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double area_total = 0;
  for (const auto& tri : soup.tris) {
    const double a = 0.5 * (verts[tri[1]] - verts[tri[0]]).cross(verts[tri[2]] - verts[tri[0]]).norm();
    centroid += a * (verts[tri[0]] + verts[tri[1]] + verts[tri[2]]) / 3.0;
    area_total += a;
  }
  centroid /= area_total;
  std::map<int, double> component_volume;
  for (const auto& tri : soup.tris)
    component_volume[uf.find(tri[0])] +=
        (verts[tri[0]] - centroid).dot((verts[tri[1]] - centroid).cross(verts[tri[2]] - centroid));
  rep.components = component_volume.size();
  for (auto& tri : soup.tris)
    if (component_volume[uf.find(tri[0])] < 0) std::swap(tri[1], tri[2]);
  for (const auto& [c, v] : component_volume) rep.components_flipped += v < 0;
  return centroid;
}

// The solid's centre of mass (uniform density) if watertight, else the surface centroid.
Eigen::Vector3d centreOfMass(const MeshSoup& soup, bool watertight, const Eigen::Vector3d& surface_centroid) {
  if (!watertight) return surface_centroid;
  const auto& verts = soup.verts;
  double vol = 0;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (const auto& tri : soup.tris) {
    const double v6 = verts[tri[0]].dot(verts[tri[1]].cross(verts[tri[2]]));
    vol += v6;
    acc += v6 * (verts[tri[0]] + verts[tri[1]] + verts[tri[2]]) / 4.0;
  }
  return std::abs(vol) > 0 ? Eigen::Vector3d(acc / vol) : surface_centroid;
}

// `n` area-weighted surface samples with their faces' outward normals, seeded.
void sampleSurface(const MeshSoup& soup, Eigen::Index n, std::uint64_t seed, Eigen::Matrix3Xd& points,
                   Eigen::Matrix3Xd& normals) {
  const auto& verts = soup.verts;
  const auto& tris = soup.tris;
  std::vector<double> cdf(tris.size());
  std::vector<Eigen::Vector3d> face_normal(tris.size());
  double acc = 0;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const Eigen::Vector3d c =
        (verts[tris[t][1]] - verts[tris[t][0]]).cross(verts[tris[t][2]] - verts[tris[t][0]]);
    acc += 0.5 * c.norm();
    cdf[t] = acc;
    face_normal[t] = c.normalized();
  }
  Rng rng(seed);
  points.resize(3, n);
  normals.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = rng.uniform01() * acc;
    const auto t = static_cast<std::size_t>(
        std::min<std::ptrdiff_t>(std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin(),
                                 static_cast<std::ptrdiff_t>(cdf.size()) - 1));
    double u = rng.uniform01(), v = rng.uniform01();
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const auto& tri = tris[t];
    points.col(i) = verts[tri[0]] + u * (verts[tri[1]] - verts[tri[0]]) + v * (verts[tri[2]] - verts[tri[0]]);
    normals.col(i) = face_normal[t];
  }
}

}  // namespace

ObjectModel ObjectModel::fromMesh(const std::string& name, TriangleMesh mesh,
                                  const ObjectModelOptions& options) {
  const std::string where = "object '" + name + "'";
  checkMeshInput(where, mesh, options);
  ObjectModel m;
  m.name_ = name;
  MeshSoup soup = repairMesh(where, mesh, options.unit_scale * options.extra_scale, m.repair_);
  const auto [lo, hi] = bounds(soup.verts);
  checkPlausibleSize(where, hi - lo, options);
  const Eigen::Vector3d centroid = orientComponents(soup, m.repair_);
  auto out = std::make_shared<TriangleMesh>();
  out->vertices.resize(3, static_cast<Eigen::Index>(soup.verts.size()));
  for (std::size_t i = 0; i < soup.verts.size(); ++i)
    out->vertices.col(static_cast<Eigen::Index>(i)) = soup.verts[i];
  out->triangles.resize(3, static_cast<Eigen::Index>(soup.tris.size()));
  for (std::size_t t = 0; t < soup.tris.size(); ++t)
    out->triangles.col(static_cast<Eigen::Index>(t)) = soup.tris[t];
  // The BVH (FCL's OBB tree) builds on its own thread while the samples, their index and, in a caller, the
  // heuristic and the search proceed; the first collision query waits for it.
  m.bvh_ = std::async(std::launch::async, [mesh = std::shared_ptr<const TriangleMesh>(out),
                                           dir = options.obb_tree_cache_dir] {
             return detail::loadOrBuildObbTree(*mesh, dir);
           }).share();
  m.com_ = options.com ? *options.com : centreOfMass(soup, m.repair_.watertight, centroid);
  m.mass_ = checkedMass(name, options.mass);
  m.rests_flat_ = options.rests_flat;
  auto points = std::make_shared<Eigen::Matrix3Xd>();
  auto normals = std::make_shared<Eigen::Matrix3Xd>();
  sampleSurface(soup, static_cast<Eigen::Index>(std::max<std::size_t>(options.num_surface_samples, 1)),
                options.sampling_seed, *points, *normals);
  m.points_ = points;
  m.normals_ = normals;
  m.surface_index_ = std::make_shared<const detail::SurfaceIndex>(m.points_);
  m.bbox_min_ = lo;
  m.bbox_max_ = hi;
  m.max_radius_ = 0;
  for (const auto& v : soup.verts) m.max_radius_ = std::max(m.max_radius_, (v - m.com_).norm());
  std::uint64_t h = kFnvOffsetBasis;
  h = fnv1a(out->vertices.data(), sizeof(double) * static_cast<std::size_t>(out->vertices.size()), h);
  h = fnv1a(out->triangles.data(), sizeof(int) * static_cast<std::size_t>(out->triangles.size()), h);
  h = fnv1a(m.com_.data(), sizeof(double) * 3, h);
  h = fnv1a(&options.num_surface_samples, sizeof(options.num_surface_samples), h);
  h = fnv1a(&options.sampling_seed, sizeof(options.sampling_seed), h);
  m.hash_ = h;
  m.mesh_ = out;
  return m;
}

Eigen::Index ObjectModel::nearestSurfaceSample(const Eigen::Vector3d& p_O) const {
  return surface_index_->nearest(p_O);
}

double ObjectModel::deepestSurfaceSample(const Eigen::Vector3d& center_O, double radius,
                                         const std::function<double(const Eigen::Vector3d&)>& depth,
                                         double stop_above) const {
  return surface_index_->deepest(center_O, radius, depth, stop_above);
}

Json ObjectModel::describe() const {
  return Json{{"name", name_},
              {"size_m", toJson(size())},
              {"com", toJson(com_)},
              {"max_radius_m", max_radius_},
              {"triangles", mesh_->numTriangles()},
              {"surface_samples", points_->cols()},
              {"inferred_samples", num_inferred_},
              {"repair",
               {{"unreferenced_vertices_removed", repair_.unreferenced_vertices_removed},
                {"degenerate_triangles_removed", repair_.degenerate_triangles_removed},
                {"components", repair_.components},
                {"components_flipped", repair_.components_flipped},
                {"watertight", repair_.watertight},
                {"invalid_points_removed", repair_.invalid_points_removed}}}};
}

std::array<Eigen::Vector3d, 8> boundingBoxCorners(const ObjectModel& object) {
  const Eigen::Vector3d lo = object.boundingBoxMin(), hi = object.boundingBoxMax();
  std::array<Eigen::Vector3d, 8> corners;
  for (int c = 0; c < 8; ++c)
    corners[c] =
        Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  return corners;
}

}  // namespace tipgrasp::grasping

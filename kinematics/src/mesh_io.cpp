#include "tipgrasp/kinematics/mesh_io.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <functional>
#include <vector>

#include "detail/mesh_formats.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/file_io.hpp"

namespace tipgrasp::kinematics {
namespace {

TriangleMesh toTriangleMesh(const detail::MeshData& d, const Eigen::Vector3d& scale) {
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(d.vertices.size()));
  for (std::size_t i = 0; i < d.vertices.size(); ++i)
    m.vertices.col(static_cast<Eigen::Index>(i)) = d.vertices[i].cwiseProduct(scale);
  m.triangles.resize(3, static_cast<Eigen::Index>(d.triangles.size()));
  for (std::size_t i = 0; i < d.triangles.size(); ++i)
    m.triangles.col(static_cast<Eigen::Index>(i)) = d.triangles[i];
  return m;
}

void requireTrianglesAndFinite(const TriangleMesh& m, const std::filesystem::path& file) {
  if (m.numTriangles() == 0)
    throw FileError(describeMismatch(file.string(), "a mesh with triangles", "no triangles"));
  if (!m.vertices.allFinite())
    throw FileError(describeMismatch(file.string(), "finite vertex coordinates", "NaN or inf"));
}

}  // namespace

TriangleMesh loadTriangleMesh(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FileError(
        describeMismatch(file.string(), "an existing mesh file (STL, PLY, OBJ, DAE)", "no such file"));
  if (const auto format = detail::ownMeshFormat(file)) {
    const TriangleMesh m =
        toTriangleMesh(detail::parseMesh(readFileBytes(file, "mesh"), *format, file.string()), scale);
    requireTrianglesAndFinite(m, file);
    return m;
  }
  Assimp::Importer importer;
  // Keep the file's own coordinates: no pre-transform beyond the node hierarchy, no re-centring.
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw FileError(describeMismatch(file.string(), "a mesh Assimp can read",
                                     std::string("an error: ") + importer.GetErrorString()));

  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> tris;
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node,
                                                                     const aiMatrix4x4& parent) {
    const aiMatrix4x4 T = parent * node->mTransformation;
    for (unsigned mi = 0; mi < node->mNumMeshes; ++mi) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[mi]];
      const int base = static_cast<int>(verts.size());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = T * mesh->mVertices[v];
        verts.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());  // scaled here
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines
        tris.emplace_back(base + static_cast<int>(face.mIndices[0]),
                          base + static_cast<int>(face.mIndices[1]),
                          base + static_cast<int>(face.mIndices[2]));
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  const TriangleMesh m = toTriangleMesh({verts, {}, tris}, Eigen::Vector3d::Ones());
  requireTrianglesAndFinite(m, file);
  return m;
}

}  // namespace tipgrasp::kinematics

namespace tipgrasp::kinematics {

PointCloudWithNormals loadPointCloud(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FileError(
        describeMismatch(file.string(), "an existing point-cloud file (PLY with normals)", "no such file"));
  if (const auto format = detail::ownMeshFormat(file)) {
    const auto d = detail::parseMesh(readFileBytes(file, "mesh"), *format, file.string());
    if (d.vertices.empty())
      throw FileError(describeMismatch(file.string(), "a point cloud with points", "no vertices"));
    PointCloudWithNormals out;
    out.points = Eigen::Map<const Eigen::Matrix3Xd>(d.vertices.data()->data(), 3,
                                                    static_cast<Eigen::Index>(d.vertices.size()));
    if (!d.normals.empty())
      out.normals = Eigen::Map<const Eigen::Matrix3Xd>(d.normals.data()->data(), 3,
                                                       static_cast<Eigen::Index>(d.normals.size()));
    return out;
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(file.string(), 0);
  if (!scene || !scene->mRootNode)
    throw FileError(describeMismatch(file.string(), "a point cloud Assimp can read",
                                     std::string("an error: ") + importer.GetErrorString()));
  std::vector<Eigen::Vector3d> p, n;
  bool all_normals = true;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    all_normals = all_normals && mesh->HasNormals();
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      p.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
      if (mesh->HasNormals()) n.emplace_back(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z);
    }
  }
  if (p.empty()) throw FileError(describeMismatch(file.string(), "a point cloud with points", "no vertices"));
  PointCloudWithNormals out;
  out.points.resize(3, static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) out.points.col(static_cast<Eigen::Index>(i)) = p[i];
  if (all_normals && n.size() == p.size()) {
    out.normals.resize(3, static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i) out.normals.col(static_cast<Eigen::Index>(i)) = n[i];
  }
  return out;
}

}  // namespace tipgrasp::kinematics

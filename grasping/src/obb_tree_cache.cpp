#include "detail/obb_tree_cache.hpp"

#include <optional>
#include <sstream>

#include "tipgrasp/grasping/detail/binary_io.hpp"

namespace tipgrasp::grasping::detail {

namespace {

constexpr std::uint32_t kMagic = 0x424f4754;  // "TGOB"
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kDoublesPerBox = 15;  // axis (3 × 3, column-major), To (3), extent (3)

// The mesh's content (vertices, triangles) and FCL's version: a record is replayed only on the mesh and the
// FCL it was made with.
std::uint64_t contentKey(const TriangleMesh& mesh) {
  std::uint64_t h =
      wordChecksum(mesh.vertices.data(), sizeof(double) * static_cast<std::size_t>(mesh.vertices.size()));
  h = fnv1a(
      &h, sizeof(h),
      wordChecksum(mesh.triangles.data(), sizeof(int) * static_cast<std::size_t>(mesh.triangles.size())));
  return fnv1a(std::string_view(FCL_VERSION), h ^ kVersion);
}

void putBox(BinaryWriter& w, const fcl::OBBd& b) {
  w.putBytes(b.axis.data(), 9 * sizeof(double));
  w.putBytes(b.To.data(), 3 * sizeof(double));
  w.putBytes(b.extent.data(), 3 * sizeof(double));
}

bool getBox(BinaryReader& r, fcl::OBBd& b) {
  return r.getBytes(b.axis.data(), 9 * sizeof(double)) && r.getBytes(b.To.data(), 3 * sizeof(double)) &&
         r.getBytes(b.extent.data(), 3 * sizeof(double));
}

// The record in `file` if it is whole and made for `key`, else nothing.
std::optional<kinematics::ObbTreeRecord> readRecord(const std::filesystem::path& file, std::uint64_t key) {
  BinaryReader r(file, Checksum::Words);
  std::uint32_t magic = 0, version = 0;
  std::uint64_t stored_key = 0, num_boxes = 0, num_sides = 0;
  if (!r.get(magic) || !r.get(version) || !r.get(stored_key) || !r.get(num_boxes) || !r.get(num_sides) ||
      magic != kMagic || version != kVersion || stored_key != key)
    return std::nullopt;
  // The counts are checked against the bytes left before anything is allocated.
  if (num_boxes > r.remaining() / (kDoublesPerBox * sizeof(double)) ||
      num_sides != r.remaining() - num_boxes * kDoublesPerBox * sizeof(double))
    return std::nullopt;
  kinematics::ObbTreeRecord record;
  record.boxes.resize(num_boxes);
  for (auto& b : record.boxes)
    if (!getBox(r, b)) return std::nullopt;
  record.sides.resize(num_sides);
  if (!r.getBytes(record.sides.data(), num_sides) || !r.atEnd()) return std::nullopt;
  return record;
}

void writeRecord(const std::filesystem::path& file, std::uint64_t key,
                 const kinematics::ObbTreeRecord& record) {
  BinaryWriter w(Checksum::Words);
  w.put(kMagic);
  w.put(kVersion);
  w.put(key);
  w.put(static_cast<std::uint64_t>(record.boxes.size()));
  w.put(static_cast<std::uint64_t>(record.sides.size()));
  for (const auto& b : record.boxes) putBox(w, b);
  w.putBytes(record.sides.data(), record.sides.size());
  w.commit(file);
}

std::filesystem::path fileFor(std::uint64_t key, const std::filesystem::path& cache_dir) {
  std::ostringstream name;
  name << "obbtree-" << std::hex << key << ".bin";
  return cache_dir / name.str();
}

}  // namespace

std::shared_ptr<fcl::CollisionGeometryd> loadOrBuildObbTree(const TriangleMesh& mesh,
                                                            const std::filesystem::path& cache_dir) {
  if (cache_dir.empty() || mesh.numTriangles() < kMinCachedObbTreeTriangles)
    return kinematics::makeFclMesh(mesh);
  const std::uint64_t key = contentKey(mesh);
  const auto file = fileFor(key, cache_dir);
  if (const auto record = readRecord(file, key))
    if (auto bvh = kinematics::replayFclMesh(mesh, *record)) return bvh;
  kinematics::ObbTreeRecord record;
  auto bvh = kinematics::makeFclMesh(mesh, record);
  writeRecord(file, key, record);
  return bvh;
}

}  // namespace tipgrasp::grasping::detail

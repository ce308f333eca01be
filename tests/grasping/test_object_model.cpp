#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "temp_dir.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/fcl_geometry.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

const std::filesystem::path kObjects = std::filesystem::path(TIPGRASP_DATA_DIR) / "objects";

const ObjectCatalog& catalog() {
  static const ObjectCatalog c = ObjectCatalog::load(kObjects / "catalog.json");
  return c;
}

template <class E, class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

TEST(ObjectModel, BoxSamplesLieOnItsFacesWithOutwardAxisNormals) {
  const Eigen::Vector3d size(0.05, 0.07, 0.10);
  const auto box = ObjectModel::fromMesh("box", makeBox(size));
  EXPECT_TRUE(box.repairReport().watertight);
  EXPECT_EQ(box.repairReport().components, 1u);
  EXPECT_EQ(box.repairReport().components_flipped, 0u);  // generated CCW from outside
  EXPECT_LT(box.centerOfMass().norm(), 1e-15);
  EXPECT_NEAR(box.maxRadius(), 0.5 * size.norm(), 1e-15);
  const auto& P = box.surfacePoints();
  const auto& N = box.surfaceNormals();
  // Area-weighted: the share of samples on the ±z faces is their share of the area.
  const double area_z = 2 * size.x() * size.y(),
               area = 2 * (size.x() * size.y() + size.y() * size.z() + size.x() * size.z());
  int on_z = 0;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const Eigen::Vector3d p = P.col(i), n = N.col(i);
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(n[axis]), 1.0, 1e-12);
    EXPECT_NEAR(p[axis] * (n[axis] > 0 ? 1 : -1), 0.5 * size[axis], 1e-12)
        << "point off its face or normal inward";
    on_z += axis == 2;
  }
  const double share = double(on_z) / double(P.cols()), expected = area_z / area;
  // Binomial sd = sqrt(p(1-p)/N) ≈ 0.0066 for N = 5000.
  EXPECT_NEAR(share, expected, 4 * std::sqrt(expected * (1 - expected) / double(P.cols())));
}

TEST(ObjectModel, FrustumCentreOfMassInClosedForm) {
  // Centroid height above the base: h (R² + 2Rr + 3r²) / (4 (R² + Rr + r²)); exact for the polygonal frustum
  // too, since its cross-sections scale like the circular ones.
  const double R = 0.05, r = 0.04, h = 0.16;
  const auto jug = ObjectModel::fromMesh("jug", makeFrustum(R, r, h));
  EXPECT_TRUE(jug.repairReport().watertight);
  const double z = h * (R * R + 2 * R * r + 3 * r * r) / (4 * (R * R + R * r + r * r)) - h / 2;
  EXPECT_NEAR(jug.centerOfMass().z(), z, 1e-12);
  EXPECT_NEAR(jug.centerOfMass().head<2>().norm(), 0.0, 1e-12);
}

TEST(ObjectModel, SphereSamplesAreOnTheSphereWithRadialNormals) {
  const auto ball = ObjectModel::fromMesh("ball", makeSphere(0.0335));
  for (Eigen::Index i = 0; i < ball.surfacePoints().cols(); ++i) {
    const Eigen::Vector3d p = ball.surfacePoints().col(i);
    EXPECT_LE(p.norm(), 0.0335 + 1e-12);
    EXPECT_GT(p.norm(), 0.0335 * 0.98);  // chord sag of a 3-times-subdivided icosphere
    EXPECT_GT(p.normalized().dot(ball.surfaceNormals().col(i)), 0.98);
  }
}

TEST(ObjectModel, InwardWoundMeshIsReorientedOutward) {
  TriangleMesh m = makeBox(Eigen::Vector3d(0.04, 0.04, 0.04));
  m.triangles.row(1).swap(m.triangles.row(2));
  const auto box = ObjectModel::fromMesh("flipped", m);
  EXPECT_EQ(box.repairReport().components_flipped, 1u);
  for (Eigen::Index i = 0; i < box.surfacePoints().cols(); ++i)
    EXPECT_GT(box.surfacePoints().col(i).dot(box.surfaceNormals().col(i)), 0.0);
}

TEST(ObjectModel, RigidTransformMovesComAndKeepsShape) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X.translation() << 0.3, -0.1, 0.2;
  TriangleMesh m = makeFrustum(0.05, 0.03, 0.1);
  const auto a = ObjectModel::fromMesh("a", m);
  for (Eigen::Index i = 0; i < m.vertices.cols(); ++i)
    m.vertices.col(i) = X * Eigen::Vector3d(m.vertices.col(i));
  const auto b = ObjectModel::fromMesh("b", m);
  EXPECT_LT((b.centerOfMass() - X * a.centerOfMass()).norm(), 1e-12);
  EXPECT_NEAR(b.maxRadius(), a.maxRadius(), 1e-12);
}

TEST(ObjectModel, RivellaScanIsRepairedAndFacesOutward) {
  const auto rivella = catalog().loadObject("rivella");
  const auto& rep = rivella.repairReport();
  // The file's 12 stray vertices at the origin reference no triangle: they must not enter the bounding box.
  EXPECT_GT((rivella.mesh().vertices.colwise().norm()).minCoeff(), 0.01);
  EXPECT_GT(rivella.boundingBoxMin().cwiseAbs().maxCoeff(), 0.01);
  EXPECT_GT(rep.components, 100u);
  EXPECT_FALSE(rep.watertight);
  // 0.068 x 0.227 x 0.071 m lying along y, away from the origin.
  EXPECT_NEAR(rivella.size().y(), 0.227, 0.005);
  EXPECT_GT(rivella.centerOfMass().norm(), 0.05);
  // A bottle is nearly convex: almost every sample's normal points away from the centre of mass.
  int outward = 0;
  const auto n = rivella.surfacePoints().cols();
  for (Eigen::Index i = 0; i < n; ++i)
    outward +=
        (rivella.surfacePoints().col(i) - rivella.centerOfMass()).dot(rivella.surfaceNormals().col(i)) > 0;
  EXPECT_GT(double(outward) / double(n), 0.9);
}

TEST(ObjectModel, GlueInMillimetresIsRefusedAsMetresWithTheFix) {
  const std::string m = messageOf<ModelError>(
      [] { ObjectModel::fromFile("glue", kObjects / "glue_mm.stl", ObjectModelOptions{}); });
  EXPECT_NE(m.find("millimetres"), std::string::npos) << m;
  EXPECT_NE(m.find("--unit mm"), std::string::npos) << m;
  const auto glue = catalog().loadObject("glue");  // the catalog says mm
  EXPECT_NEAR(glue.size().maxCoeff(), 0.145, 0.003);
}

TEST(ObjectModel, MetreFileReadAsMillimetresIsRefused) {
  ObjectModelOptions o;
  o.unit_scale = 0.001;
  const std::string m =
      messageOf<ModelError>([&] { ObjectModel::fromFile("crayola", kObjects / "crayola.ply", o); });
  EXPECT_NE(m.find("do not load it with unit mm"), std::string::npos) << m;
}

TEST(ObjectModel, EveryCatalogObjectLoadsWithAPlausibleSize) {
  for (const auto& e : catalog().entries()) {
    SCOPED_TRACE(e.name);
    const auto o = catalog().loadObject(e.name);
    EXPECT_GT(o.size().maxCoeff(), 0.01);
    EXPECT_LT(o.size().maxCoeff(), 1.0);
    EXPECT_EQ(o.surfacePoints().cols(), 5000);
    EXPECT_TRUE(o.surfaceNormals().allFinite());
  }
  EXPECT_NEAR(catalog().loadObject("rivellabig").size().y(), 2.5 * catalog().loadObject("rivella").size().y(),
              1e-9);
}

// A known mass (the catalog's mass_kg) is kept as given and does not change the content hash; an unknown
// one stays unknown; a non-positive or NaN mass is refused with the value.
TEST(ObjectModel, AKnownMassIsKeptAndABadOneRefused) {
  EXPECT_EQ(catalog().loadObject("cheezit").mass(), 0.411);
  EXPECT_FALSE(catalog().loadObject("rivella").mass().has_value());
  ObjectModelOptions o;
  const auto without = ObjectModel::fromMesh("b", makeBox({0.05, 0.07, 0.1}), o);
  o.mass = 0.2;
  const auto with = ObjectModel::fromMesh("b", makeBox({0.05, 0.07, 0.1}), o);
  EXPECT_EQ(with.mass(), 0.2);
  EXPECT_EQ(with.contentHash(), without.contentHash());
  for (const double bad : {0.0, -1.0, std::nan("")}) {
    o.mass = bad;
    EXPECT_NE(messageOf<ModelError>([&] {
                ObjectModel::fromMesh("b", makeBox({0.05, 0.07, 0.1}), o);
              }).find("mass"),
              std::string::npos)
        << bad;
  }
}

TEST(ObjectModel, BadMeshesGiveClearErrors) {
  EXPECT_NE(messageOf<ModelError>([] { ObjectModel::fromMesh("e", TriangleMesh{}); }).find("empty"),
            std::string::npos);
  TriangleMesh flat;
  flat.vertices = Eigen::Matrix3Xd::Zero(3, 3);
  flat.vertices.col(1) << 0.1, 0, 0;
  flat.vertices.col(2) << 0.2, 0, 0;  // collinear: zero area
  flat.triangles = Eigen::Matrix3Xi(3, 1);
  flat.triangles << 0, 1, 2;
  EXPECT_NE(messageOf<ModelError>([&] { ObjectModel::fromMesh("f", flat); }).find("zero area"),
            std::string::npos);
  TriangleMesh bad = makeBox(Eigen::Vector3d(0.05, 0.05, 0.05));
  bad.triangles(0, 0) = 99;
  EXPECT_NE(messageOf<ModelError>([&] { ObjectModel::fromMesh("b", bad); }).find("index"), std::string::npos);
  bad = makeBox(Eigen::Vector3d(0.05, 0.05, 0.05));
  bad.vertices(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ObjectModel::fromMesh("n", bad), ModelError);
  EXPECT_THROW(catalog().find("unicorn"), InvalidArgument);
  EXPECT_THROW(ObjectModel::fromFile("x", kObjects / "missing.ply"), FileError);
}

TEST(ObjectModel, UnreferencedVerticesAreDroppedAndCounted) {
  TriangleMesh m = makeBox(Eigen::Vector3d(0.05, 0.05, 0.05));
  m.vertices.conservativeResize(3, m.vertices.cols() + 3);
  m.vertices.rightCols(3).setZero();   // like rivella.ply: stray vertices at the origin
  m.vertices.rightCols(1) << 5, 5, 5;  // one far away, which would blow up the bounding box
  const auto box = ObjectModel::fromMesh("box", m);
  EXPECT_EQ(box.repairReport().unreferenced_vertices_removed,
            2u);  // the two at the origin merge into one first
  EXPECT_NEAR(box.size().maxCoeff(), 0.05, 1e-15);
}

TEST(ObjectModel, NonManifoldMeshLoadsAsNotWatertight) {
  // A box with a fin: one extra triangle on an existing edge makes that edge shared by three triangles.
  TriangleMesh m = makeBox(Eigen::Vector3d(0.05, 0.05, 0.05));
  m.vertices.conservativeResize(3, m.vertices.cols() + 1);
  m.vertices.col(m.vertices.cols() - 1) << 0.0, -0.06, -0.025;
  m.triangles.conservativeResize(3, m.triangles.cols() + 1);
  m.triangles.col(m.triangles.cols() - 1) << 0, 1, static_cast<int>(m.vertices.cols() - 1);
  const auto o = ObjectModel::fromMesh("finned", m);
  EXPECT_FALSE(o.repairReport().watertight);
  EXPECT_TRUE(o.surfaceNormals().allFinite());
  EXPECT_TRUE(o.centerOfMass().allFinite());
}

TEST(ObjectModel, DegenerateTrianglesAreDroppedAndCounted) {
  TriangleMesh m = makeBox(Eigen::Vector3d(0.05, 0.05, 0.05));
  m.triangles.conservativeResize(3, m.triangles.cols() + 2);
  m.triangles.col(m.triangles.cols() - 2) << 0, 0, 1;  // repeated vertex
  m.triangles.col(m.triangles.cols() - 1) << 2, 2, 2;
  const auto box = ObjectModel::fromMesh("box", m);
  EXPECT_EQ(box.repairReport().degenerate_triangles_removed, 2u);
  EXPECT_EQ(box.mesh().numTriangles(), 12u);
}

TEST(ObjectModel, SamplingIsSeeded) {
  const auto a = ObjectModel::fromMesh("a", makeSphere(0.03)),
             b = ObjectModel::fromMesh("b", makeSphere(0.03));
  EXPECT_EQ(a.surfacePoints(), b.surfacePoints());
  ObjectModelOptions o;
  o.sampling_seed = 2;
  EXPECT_NE(ObjectModel::fromMesh("c", makeSphere(0.03), o).surfacePoints(), a.surfacePoints());
  EXPECT_NE(ObjectModel::fromMesh("c", makeSphere(0.03), o).contentHash(), a.contentHash());
}

// The surface index against brute force (the nearest sample by scanning all of them).
TEST(ObjectModel, NearestSurfaceSampleIsExact) {
  const double R = 0.04;
  const auto ball = ObjectModel::fromMesh("ball", makeSphere(R, 4));
  const auto& P = ball.surfacePoints();
  Rng rng(8);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p = tipgrasp::uniformVector3(rng, -0.06, 0.06);
    Eigen::Index brute = 0;
    (P.colwise() - p).colwise().squaredNorm().minCoeff(&brute);
    const auto fast = ball.nearestSurfaceSample(p);
    EXPECT_NEAR((P.col(fast) - p).norm(), (P.col(brute) - p).norm(), 1e-12);
  }
}

// The collision tree of a mesh read back from its record in the cache folder: FCL's own tree (every node's
// box and children), the record written once and then read; a damaged record is rebuilt whole, and a mesh
// FCL builds faster than a file is read gets none.
std::uint64_t treeFingerprint(const ObjectModel& m) {
  const auto& bvh = dynamic_cast<const fcl::BVHModel<fcl::OBBd>&>(*m.collisionGeometry());
  std::uint64_t h = fnv1a(&bvh.num_tris, sizeof(int));
  for (int i = 0; i < bvh.getNumBVs(); ++i) {
    const auto& node = bvh.getBV(i);
    h = fnv1a(node.bv.axis.data(), 9 * sizeof(double), h);
    h = fnv1a(node.bv.To.data(), 3 * sizeof(double), h);
    h = fnv1a(node.bv.extent.data(), 3 * sizeof(double), h);
    const int ints[3] = {node.first_child, node.first_primitive, node.num_primitives};
    h = fnv1a(ints, sizeof(ints), h);
  }
  return h;
}

std::vector<std::filesystem::path> treeRecords(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  for (const auto& f : std::filesystem::directory_iterator(dir))
    if (f.path().filename().string().rfind("obbtree-", 0) == 0) out.push_back(f.path());
  return out;
}

std::string bytesOf(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ObjectModel, CollisionTreeReadFromItsRecordIsTheBuiltOne) {
  const test::TempDir dir("obbtree");
  ObjectModelOptions cached;
  cached.obb_tree_cache_dir = dir.path();
  const std::uint64_t built = treeFingerprint(catalog().loadObject("glue"));  // 5 256 triangles
  EXPECT_EQ(treeFingerprint(catalog().loadObject("glue", cached)), built);
  const auto records = treeRecords(dir.path());
  ASSERT_EQ(records.size(), 1u);
  const auto written = std::filesystem::last_write_time(records[0]);
  const std::string bytes = bytesOf(records[0]);
  EXPECT_GT(bytes.size(), 5256u * 15 * sizeof(double));  // a box per node, about 2 nodes per triangle
  EXPECT_EQ(treeFingerprint(catalog().loadObject("glue", cached)), built);
  EXPECT_EQ(std::filesystem::last_write_time(records[0]), written);  // read, not written again
  EXPECT_EQ(treeRecords(dir.path()).size(), 1u);
}

TEST(ObjectModel, ADamagedCollisionTreeRecordIsRebuiltWhole) {
  const test::TempDir dir("obbtree_damaged");
  ObjectModelOptions cached;
  cached.obb_tree_cache_dir = dir.path();
  const std::uint64_t built = treeFingerprint(catalog().loadObject("glue"));
  catalog().loadObject("glue", cached);
  const auto file = treeRecords(dir.path()).at(0);
  const std::string whole = bytesOf(file);
  std::string flipped = whole;
  flipped[whole.size() / 2] = static_cast<char>(flipped[whole.size() / 2] ^ 0x10);
  for (const std::string& damaged : {whole.substr(0, whole.size() / 2), flipped, std::string()}) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << damaged;
    EXPECT_EQ(treeFingerprint(catalog().loadObject("glue", cached)), built);
    EXPECT_EQ(bytesOf(file), whole);  // the same record written again
  }
}

TEST(ObjectModel, ASmallMeshLeavesNoCollisionTreeRecord) {
  const test::TempDir dir("obbtree_small");
  ObjectModelOptions cached;
  cached.obb_tree_cache_dir = dir.path();
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.07, 0.1)), cached);
  EXPECT_EQ(treeFingerprint(box),
            treeFingerprint(ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.07, 0.1)))));
  EXPECT_TRUE(treeRecords(dir.path()).empty());
}

}  // namespace

// The STL, OBJ and PLY readers (kinematics/src/mesh_formats.cpp, ply_format.cpp) against Assimp, the
// loader they replace for these formats, on every bundled mesh; each format's encodings against each
// other; and malformed files, the fuzzer's findings among them, refused with a message.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"

namespace fs = std::filesystem;
using namespace tipgrasp;

namespace {

// Triangle k's three corners, in order, as Assimp reads the file (its own flags as mesh_io.cpp used them).
std::vector<Eigen::Matrix3d> assimpTriangles(const fs::path& file) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  EXPECT_TRUE(scene) << importer.GetErrorString();
  std::vector<Eigen::Matrix3d> out;
  if (!scene) return out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      if (mesh->mFaces[f].mNumIndices != 3) continue;
      Eigen::Matrix3d t;
      for (int c = 0; c < 3; ++c) {
        const aiVector3D& p = mesh->mVertices[mesh->mFaces[f].mIndices[c]];
        t.col(c) = Eigen::Vector3d(p.x, p.y, p.z);
      }
      out.push_back(t);
    }
  }
  return out;
}

std::vector<Eigen::Matrix3d> triangles(const TriangleMesh& m) {
  std::vector<Eigen::Matrix3d> out;
  for (Eigen::Index k = 0; k < m.triangles.cols(); ++k) {
    Eigen::Matrix3d t;
    for (int c = 0; c < 3; ++c) t.col(c) = m.vertices.col(m.triangles(c, k));
    out.push_back(t);
  }
  return out;
}

// A folder of this test program's own, removed when it exits.
struct ScratchFolder {
  fs::path dir = fs::temp_directory_path() / ("tipgrasp_mesh_formats_" + std::to_string(::getpid()));
  ScratchFolder() { fs::create_directories(dir); }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

fs::path scratch(const std::string& name) {
  static const ScratchFolder folder;
  return folder.dir / name;
}

fs::path writeFile(const std::string& name, const std::string& bytes) {
  const auto file = scratch(name);
  std::ofstream(file, std::ios::binary) << bytes;
  return file;
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The FileError's message, or "" if the load did not throw one.
std::string refusal(const fs::path& file) {
  try {
    kinematics::loadTriangleMesh(file);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Every bundled mesh reads as Assimp reads it: the same triangles, corner by corner, in the same order
// (binary files bit for bit; ASCII numbers within float rounding, which Assimp applies and we do not).
TEST(MeshFormats, EveryBundledMeshReadsAsAssimpReadsIt) {
  const fs::path data = TIPGRASP_DATA_DIR;
  for (const fs::path& file : {data / "objects" / "cheezit.stl", data / "objects" / "glue_mm.stl",
                               data / "objects" / "crayola.ply", data / "objects" / "rivella.ply",
                               fs::path(TIPGRASP_TEST_DATA_DIR) / "hands" / "four_finger" / "cube.stl"}) {
    SCOPED_TRACE(file.string());
    const auto ours = triangles(kinematics::loadTriangleMesh(file));
    const auto theirs = assimpTriangles(file);
    ASSERT_EQ(ours.size(), theirs.size());
    ASSERT_GT(ours.size(), 0u);
    std::size_t differing = 0;
    // Binary files: the same floats; ASCII ones: read as doubles, where Assimp rounds to float.
    for (std::size_t k = 0; k < ours.size(); ++k)
      differing += ((ours[k] - theirs[k]).array().abs() > 1e-7 * (1.0 + theirs[k].array().abs())).any();
    EXPECT_EQ(differing, 0u);
  }
}

// One box in every encoding: binary and ASCII STL, OBJ with quads and negative indices, PLY in ASCII and
// in both byte orders: the same 12 triangles (a quad fanned from its first corner), the box's area.
TEST(MeshFormats, EachEncodingOfABoxGivesTheSameTriangles) {
  const double a = 0.03, b = 0.02, c = 0.05;  // half sides, m
  Eigen::Matrix<double, 3, 8> v;
  for (int i = 0; i < 8; ++i) v.col(i) << (i & 4 ? a : -a), (i & 2 ? b : -b), (i & 1 ? c : -c);
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  std::vector<Eigen::Matrix3d> expected;
  for (const auto& q : quads)
    for (int k : {1, 2}) {
      Eigen::Matrix3d t;
      t << v.col(q[0]), v.col(q[k]), v.col(q[k + 1]);
      expected.push_back(t);
    }
  // OBJ: quads, the last face by negative (relative) indices.
  std::string obj = "# a box\no box\n";
  for (int i = 0; i < 8; ++i)
    obj +=
        "v " + std::to_string(v(0, i)) + " " + std::to_string(v(1, i)) + " " + std::to_string(v(2, i)) + "\n";
  for (int f = 0; f < 6; ++f) {
    obj += "f";
    for (int k = 0; k < 4; ++k) {
      obj += ' ';
      obj += f == 5 ? std::to_string(quads[f][k] - 8) : std::to_string(quads[f][k] + 1) + "//1";
    }
    obj += "\n";
  }
  // STL: the fanned triangles; ASCII and binary.
  std::string ascii = "solid box\n", binary(80, ' ');
  const auto n = static_cast<std::uint32_t>(expected.size());
  binary.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : expected) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    float tri[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      ascii += "   vertex " + std::to_string(t(0, k)) + " " + std::to_string(t(1, k)) + " " +
               std::to_string(t(2, k)) + "\n";
      for (int j = 0; j < 3; ++j) tri[3 + 3 * k + j] = static_cast<float>(t(j, k));
    }
    ascii += "  endloop\n endfacet\n";
    binary.append(reinterpret_cast<const char*>(tri), sizeof(tri));
    binary.append(2, '\0');
  }
  ascii += "endsolid box\n";
  // PLY: ASCII, then binary in both orders (float vertices, uchar/int lists).
  auto ply = [&](const std::string& format) {
    std::string s = "ply\nformat " + format +
                    " 1.0\ncomment a box\nelement vertex 8\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
    auto put = [&](const void* p, int bytes) {
      std::string raw(static_cast<const char*>(p), static_cast<std::size_t>(bytes));
      if (format == "binary_big_endian") std::reverse(raw.begin(), raw.end());
      s += raw;
    };
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 3; ++j) {
        if (format == "ascii") {
          s += std::to_string(v(j, i)) + (j == 2 ? "\n" : " ");
        } else {
          const float x = static_cast<float>(v(j, i));
          put(&x, 4);
        }
      }
    for (const auto& q : quads) {
      if (format == "ascii") {
        s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
             std::to_string(q[3]) + "\n";
        continue;
      }
      const unsigned char four = 4;
      s += static_cast<char>(four);
      for (int k = 0; k < 4; ++k) put(&q[k], 4);
    }
    return s;
  };
  for (const auto& [name, bytes] :
       std::vector<std::pair<std::string, std::string>>{{"box.obj", obj},
                                                        {"box_ascii.stl", ascii},
                                                        {"box_binary.stl", binary},
                                                        {"box_ascii.ply", ply("ascii")},
                                                        {"box_le.ply", ply("binary_little_endian")},
                                                        {"box_be.ply", ply("binary_big_endian")}}) {
    SCOPED_TRACE(name);
    const auto m = kinematics::loadTriangleMesh(writeFile(name, bytes));
    const auto got = triangles(m);
    ASSERT_EQ(got.size(), expected.size());
    double area = 0.0;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_LT((got[k] - expected[k]).cwiseAbs().maxCoeff(), 1e-6)
          << k;  // std::to_string: 6 decimals; floats
      area += 0.5 * (got[k].col(1) - got[k].col(0)).cross(got[k].col(2) - got[k].col(0)).norm();
    }
    EXPECT_NEAR(area, 8 * (a * b + b * c + a * c), 1e-6);
    EXPECT_EQ(m.numVertices(), 8u);  // joined at identical corners
  }
}

// A face-less PLY with normals is a cloud: its vertices and normals in file order.
TEST(MeshFormats, AFacelessPlyIsACloudWithItsNormalsInFileOrder) {
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nend_header\n"
      "0.1 0 0 1 0 0 255\n0 0.2 0 0 1 0 0\n0.1 0 0 0 0 1 7\n";
  const auto file = writeFile("cloud.ply", s);
  EXPECT_NE(refusal(file).find("no triangles"), std::string::npos);
  const auto cloud = kinematics::loadPointCloud(file);
  ASSERT_EQ(cloud.points.cols(), 3);
  ASSERT_EQ(cloud.normals.cols(), 3);
  EXPECT_EQ(cloud.points.col(1), Eigen::Vector3d(0, 0.2, 0));
  EXPECT_EQ(cloud.points.col(2), Eigen::Vector3d(0.1, 0, 0));  // a repeated point stays (file order)
  EXPECT_EQ(cloud.normals.col(2), Eigen::Vector3d(0, 0, 1));
}

// Malformed files are refused with a FileError that names the file and what was expected.
TEST(MeshFormats, MalformedFilesAreRefusedWithWhatWasExpected) {
  const std::string ply_head = "ply\nformat binary_little_endian 1.0\nelement vertex ";
  const std::string props = "\nproperty float x\nproperty float y\nproperty float z\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases{
      {"truncated.stl", std::string(80, ' ') + std::string("\x02\0\0\0", 4) + std::string(60, '\0'),
       "a binary STL of 84 + 50 × 2 bytes"},
      {"bad_number.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n",
       "a number in an ASCII STL"},
      {"no_endloop.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendfacet\n",
       "'vertex' or 'endloop'"},
      {"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "a non-zero integer"},
      {"forward_index.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "among the 2 vertices before it"},
      {"bad_vertex.obj", "v 0 0\n", "a vertex 'v x y z'"},
      {"huge_count.ply", ply_head + "4000000000" + props + "end_header\n" + std::string(24, '\0'),
       "of at most 3 rows"},
      {"no_end_header.ply", ply_head + "1" + props, "a PLY header ending in 'end_header'"},
      {"no_xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
       "with x, y and z"},
      {"index_out_of_range.ply",
       "ply\nformat ascii 1.0\nelement vertex 3" + props +
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 "
           "7\n",
       "face corners among the 3 vertices"},
      {"huge_list.ply",
       "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uint int "
       "vertex_indices\nend_header\n" +
           std::string("\xff\xff\xff\xff", 4),
       "a list length, an integer within the file"},
      {"empty_element.ply", "ply\nformat ascii 1.0\nelement nothing 1000000000000\nend_header\n",
       "an element with properties"},
      {"unknown_statement.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n",
       "format, element, property"},
      {"short_body.ply", "ply\nformat ascii 1.0\nelement vertex 2" + props + "end_header\n0 0 0\n1 0\n",
       "a PLY body as long as its header says"},
      {"nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "finite vertex coordinates"},
      {"empty.stl", "", "not starting with 'solid'"}};
  for (const auto& [name, bytes, expected] : cases) {
    const auto file = writeFile(name, bytes);
    const std::string why = refusal(file);
    EXPECT_NE(why.find(file.string()), std::string::npos) << name << ": " << why;
    EXPECT_NE(why.find(expected), std::string::npos) << name << ": " << why;
  }
}

// The inputs on which fuzz/targets/mesh_file.cpp found Assimp 5.2.5 crashing (a binary PLY's header) and
// hanging (PLY headers): refused with a message, at once. Each file is the
// fuzzer's input: a format byte (value mod 3: STL, OBJ, PLY), then the file.
TEST(MeshFormats, TheFuzzerFindingsAreRefusedWithAMessage) {
  static constexpr const char* kExt[] = {".stl", ".obj", ".ply"};
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(TIPGRASP_TEST_DATA_DIR) / "fuzz" / "mesh_file")) {
    const std::string bytes = readFile(entry.path());
    ASSERT_FALSE(bytes.empty());
    const auto file = writeFile(
        entry.path().filename().string() + kExt[static_cast<unsigned char>(bytes[0]) % 3], bytes.substr(1));
    EXPECT_NE(refusal(file), "") << entry.path();
    ++cases;
  }
  EXPECT_GE(cases, 3);
}

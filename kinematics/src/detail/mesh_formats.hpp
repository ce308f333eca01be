#pragma once
// Readers of the three formats a user's object arrives in: STL (binary and ASCII), OBJ, and PLY (ASCII,
// binary little- and big-endian). Debian 12's Assimp 5.2.5 crashes and hangs on malformed PLY and STL files
// (fuzz/targets/mesh_file.cpp found both; docs/design.md "Dependencies"), so files in these formats never
// reach it; other formats (DAE, ...) still do.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tipgrasp::kinematics::detail {

/// A file's geometry as a soup joined at identical vertices, in the order of first use by a face (as
/// Assimp's JoinIdenticalVertices orders them): vertices in file units, per-vertex normals (empty unless the
/// file gives every vertex one), triangles (polygons fanned from their first corner; faces of fewer than
/// three corners dropped). A file without faces (a PLY cloud) keeps its vertices in file order.
struct MeshData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3i> triangles;
};

/// A file's geometry as written: vertices and normals (file order; normals empty unless every vertex has
/// one) and its faces as corner indices into them (face k: corners[begin_k .. begin_k + face_sizes[k])),
/// each index checked to be within the vertices.
struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3d> normals;
  std::vector<int> corners;
  std::vector<int> face_sizes;
};

/// The PLY reader (ply_format.cpp); the same errors as parseMesh.
RawMesh parsePly(std::string_view bytes, const std::string& where);

/// Throws FileError "<where>: expected <expected>, got <got>".
[[noreturn]] void failMesh(const std::string& where, const std::string& expected, const std::string& got);

/// Up to 40 characters of a file's text at a failure, quoted, unprintable ones as '?': for messages.
std::string excerpt(std::string_view text);

/// Whitespace-separated tokens of a text, in order: the one tokenizer of the text formats.
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  /// The next token; empty at the end.
  std::string_view next();
  /// Characters consumed so far.
  std::size_t position() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

/// A number as written in a text format (decimal or exponent form, "nan", "inf", a leading '+'); false if
/// the token is not one.
bool parseNumber(std::string_view token, double& value);

/// "stl", "obj" or "ply" for a file these readers take (its extension, any case); nullopt otherwise.
std::optional<std::string> ownMeshFormat(const std::filesystem::path& file);

/// Parses a file's bytes in `format` ("stl", "obj" or "ply"). Throws FileError "<where>: expected ..., got
/// ..." for anything malformed: a header, a number, a count its bytes cannot hold, an index out of range,
/// a truncated body. Never allocates more than a small multiple of the input's size.
MeshData parseMesh(std::string_view bytes, const std::string& format, const std::string& where);

}  // namespace tipgrasp::kinematics::detail

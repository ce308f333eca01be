#include "detail/mesh_formats.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"

namespace tipgrasp::kinematics::detail {

void failMesh(const std::string& where, const std::string& expected, const std::string& got) {
  throw FileError(describeMismatch(where, expected, got));
}

std::string excerpt(std::string_view text) {
  std::string out(text.substr(0, 40));
  for (char& c : out)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  out.insert(out.begin(), '\'');  // (not "'" + out + "'": GCC 12's -Wrestrict false positive)
  out.push_back('\'');
  return out;
}

std::string_view Tokens::next() {
  while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  const std::size_t begin = pos_;
  while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  return text_.substr(begin, pos_ - begin);
}

bool parseNumber(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

namespace {

// A corner's position and normal as bits, -0 taken as +0 (so that the two are one coordinate): corners with
// equal keys are one vertex.
struct CornerKey {
  std::array<std::uint64_t, 6> bits{};
  bool operator==(const CornerKey&) const = default;
};

struct CornerKeyHash {
  std::size_t operator()(const CornerKey& k) const { return fnv1a(k.bits.data(), sizeof(k.bits)); }
};

CornerKey cornerKey(const Eigen::Vector3d& p, const Eigen::Vector3d* n) {
  CornerKey key;
  for (int i = 0; i < 3; ++i) {
    key.bits[static_cast<std::size_t>(i)] = std::bit_cast<std::uint64_t>(p[i] == 0.0 ? 0.0 : p[i]);
    if (n)
      key.bits[static_cast<std::size_t>(i) + 3] =
          std::bit_cast<std::uint64_t>((*n)[i] == 0.0 ? 0.0 : (*n)[i]);
  }
  return key;
}

// The faces' corners as a soup joined at identical vertices (position, and normal where the file has
// them), numbered in the order of first use.
MeshData joinCorners(const RawMesh& raw) {
  MeshData out;
  const bool normals = !raw.normals.empty();
  std::unordered_map<CornerKey, int, CornerKeyHash> index;
  index.reserve(std::min(raw.corners.size(), raw.vertices.size()));
  // The joined number of each file vertex, looked up once per vertex rather than once per corner (an indexed
  // PLY or OBJ names each vertex in ~6 corners); -1: not used yet.
  std::vector<int> of_vertex(raw.vertices.size(), -1);
  std::vector<int> joined(raw.corners.size());
  for (std::size_t k = 0; k < raw.corners.size(); ++k) {
    const auto v = static_cast<std::size_t>(raw.corners[k]);
    if (of_vertex[v] < 0) {
      const auto [it, added] = index.emplace(cornerKey(raw.vertices[v], normals ? &raw.normals[v] : nullptr),
                                             static_cast<int>(out.vertices.size()));
      if (added) {
        out.vertices.push_back(raw.vertices[v]);
        if (normals) out.normals.push_back(raw.normals[v]);
      }
      of_vertex[v] = it->second;
    }
    joined[k] = of_vertex[v];
  }
  std::size_t begin = 0;
  for (const int n : raw.face_sizes) {
    for (int c = 2; c < n; ++c)
      out.triangles.emplace_back(joined[begin], joined[begin + static_cast<std::size_t>(c) - 1],
                                 joined[begin + static_cast<std::size_t>(c)]);
    begin += static_cast<std::size_t>(n);
  }
  return out;
}

float littleEndianFloat(const char* p) {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  return std::bit_cast<float>(u);
}

// A binary STL: 80-byte header, triangle count, 50 bytes per triangle (normal, three corners, attribute).
RawMesh parseBinaryStl(std::string_view b) {
  RawMesh raw;
  const std::size_t n = (b.size() - 84) / 50;
  raw.vertices.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t) {
    const char* p = b.data() + 84 + 50 * t + 12;
    for (int c = 0; c < 3; ++c, p += 12) {
      raw.corners.push_back(static_cast<int>(raw.vertices.size()));
      raw.vertices.emplace_back(littleEndianFloat(p), littleEndianFloat(p + 4), littleEndianFloat(p + 8));
    }
    raw.face_sizes.push_back(3);
  }
  return raw;
}

// An ASCII STL: solid name (facet normal x y z outer loop (vertex x y z)+ endloop endfacet)* endsolid name,
// one or more solids.
RawMesh parseAsciiStl(std::string_view b, const std::string& where) {
  RawMesh raw;
  Tokens t(b);
  auto expect = [&](std::string_view want) {
    const auto got = t.next();
    if (got != want) failMesh(where, excerpt(want) + " in an ASCII STL", excerpt(got));
  };
  auto number = [&] {
    const auto tok = t.next();
    double v;
    if (!parseNumber(tok, v)) failMesh(where, "a number in an ASCII STL", excerpt(tok));
    return v;
  };
  expect("solid");
  std::string_view tok = t.next();
  while (!tok.empty() && tok != "facet" && tok != "endsolid") tok = t.next();  // the solid's name
  while (!tok.empty()) {
    if (tok == "endsolid") {
      while (!tok.empty() && tok != "solid") tok = t.next();  // its name, then perhaps another solid
      if (tok == "solid") {
        tok = t.next();
        while (!tok.empty() && tok != "facet" && tok != "endsolid") tok = t.next();
      }
      continue;
    }
    if (tok != "facet") failMesh(where, "'facet' or 'endsolid' in an ASCII STL", excerpt(tok));
    expect("normal");
    for (int k = 0; k < 3; ++k) number();
    expect("outer");
    expect("loop");
    int corners = 0;
    for (tok = t.next(); tok == "vertex"; tok = t.next(), ++corners) {
      const double x = number(), y = number(), z = number();
      raw.corners.push_back(static_cast<int>(raw.vertices.size()));
      raw.vertices.emplace_back(x, y, z);
    }
    if (tok != "endloop") failMesh(where, "'vertex' or 'endloop' in an ASCII STL", excerpt(tok));
    expect("endfacet");
    raw.face_sizes.push_back(corners);
    tok = t.next();
  }
  return raw;
}

RawMesh parseStl(std::string_view b, const std::string& where) {
  if (b.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, b.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
    if (84 + 50 * static_cast<std::uint64_t>(n) == b.size()) return parseBinaryStl(b);
  }
  std::size_t first = 0;
  while (first < b.size() && std::isspace(static_cast<unsigned char>(b[first]))) ++first;
  if (b.substr(first, 5) == "solid") return parseAsciiStl(b, where);
  if (b.size() < 84)
    failMesh(where, "an STL: ASCII ('solid ...') or binary (84 bytes of header and count, 50 per triangle)",
             std::to_string(b.size()) + " bytes, not starting with 'solid'");
  std::uint32_t n;
  std::memcpy(&n, b.data() + 80, 4);
  failMesh(where, "a binary STL of 84 + 50 × " + std::to_string(n) + " bytes (its header's triangle count)",
           std::to_string(b.size()) + " bytes");
}

// One OBJ face corner "v", "v/t", "v//n" or "v/t/n": v counts from 1, or back from the last vertex if < 0.
int objCorner(std::string_view tok, std::size_t vertices, const std::string& where, std::size_t line) {
  const std::string_view v = tok.substr(0, tok.find('/'));
  long long i = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), i);
  if (ec != std::errc() || end != v.data() + v.size() || i == 0)
    failMesh(where + " line " + std::to_string(line), "a face corner 'v[/t][/n]' with v a non-zero integer",
             excerpt(tok));
  const long long index = i > 0 ? i - 1 : static_cast<long long>(vertices) + i;
  if (index < 0 || index >= static_cast<long long>(vertices))
    failMesh(where + " line " + std::to_string(line),
             "a face corner among the " + std::to_string(vertices) + " vertices before it", excerpt(tok));
  return static_cast<int>(index);
}

// An OBJ: "v x y z [w]" vertices and "f c1 c2 c3 ..." faces; every other statement (vn, vt, o, g, s,
// usemtl, mtllib, ...) ignored.
RawMesh parseObj(std::string_view b, const std::string& where) {
  RawMesh raw;
  std::size_t line_no = 0;
  for (std::size_t begin = 0; begin < b.size();) {
    std::size_t end = b.find('\n', begin);
    if (end == std::string_view::npos) end = b.size();
    std::string_view line = b.substr(begin, end - begin);
    begin = end + 1;
    ++line_no;
    line = line.substr(0, line.find('#'));
    Tokens t(line);
    const auto kind = t.next();
    if (kind == "v") {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        const auto tok = t.next();
        if (!parseNumber(tok, p[k]))
          failMesh(where + " line " + std::to_string(line_no), "a vertex 'v x y z'", excerpt(line));
      }
      raw.vertices.push_back(p);
    } else if (kind == "f") {
      int n = 0;
      for (auto tok = t.next(); !tok.empty(); tok = t.next(), ++n)
        raw.corners.push_back(objCorner(tok, raw.vertices.size(), where, line_no));
      raw.face_sizes.push_back(n);
    }
  }
  return raw;
}

}  // namespace

std::optional<std::string> ownMeshFormat(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".stl" || ext == ".obj" || ext == ".ply") return ext.substr(1);
  return std::nullopt;
}

MeshData parseMesh(std::string_view bytes, const std::string& format, const std::string& where) {
  const RawMesh raw = format == "stl"   ? parseStl(bytes, where)
                      : format == "obj" ? parseObj(bytes, where)
                      : format == "ply"
                          ? parsePly(bytes, where)
                          : (failMesh(where, "a format among stl, obj, ply", format), RawMesh{});
  if (raw.face_sizes.empty()) return MeshData{raw.vertices, raw.normals, {}};
  return joinCorners(raw);
}

}  // namespace tipgrasp::kinematics::detail

// The PLY reader: the header's elements and properties, then an ASCII or binary (either byte order) body.
// Of the elements, "vertex" (x, y, z and, if all three are there, nx, ny, nz) and "face" (a list
// "vertex_indices" or "vertex_index") are kept; every other element is read past.
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "detail/mesh_formats.hpp"

namespace tipgrasp::kinematics::detail {
namespace {

enum class Encoding { Ascii, LittleEndian, BigEndian };

struct ScalarType {
  int bytes = 0;  // 1, 2, 4 or 8
  bool is_float = false, is_signed = false;
};

struct Property {
  std::string name;
  ScalarType type;
  bool is_list = false;
  ScalarType count_type;  // lists only
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  Tokens t(line);
  for (auto w = t.next(); !w.empty(); w = t.next()) out.push_back(w);
  return out;
}

bool scalarType(std::string_view name, ScalarType& t) {
  struct Named {
    const char* a;
    const char* b;
    ScalarType t;
  };
  static constexpr Named kTypes[] = {
      {"char", "int8", {1, false, true}},    {"uchar", "uint8", {1, false, false}},
      {"short", "int16", {2, false, true}},  {"ushort", "uint16", {2, false, false}},
      {"int", "int32", {4, false, true}},    {"uint", "uint32", {4, false, false}},
      {"float", "float32", {4, true, true}}, {"double", "float64", {8, true, true}}};
  for (const auto& n : kTypes)
    if (name == n.a || name == n.b) {
      t = n.t;
      return true;
    }
  return false;
}

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::size_t body = 0;  // offset of the first byte after end_header's line
};

// One header line's statement ("format", "element", "property", "comment", ...), added to `h`.
void headerStatement(const std::vector<std::string_view>& w, Header& h, const std::string& where,
                     std::string_view line) {
  const std::string at = where + " (PLY header)";
  if (w[0] == "format") {
    if (w.size() < 2)
      failMesh(at, "'format ascii|binary_little_endian|binary_big_endian 1.0'", excerpt(line));
    if (w[1] == "ascii")
      h.encoding = Encoding::Ascii;
    else if (w[1] == "binary_little_endian")
      h.encoding = Encoding::LittleEndian;
    else if (w[1] == "binary_big_endian")
      h.encoding = Encoding::BigEndian;
    else
      failMesh(at, "a format ascii, binary_little_endian or binary_big_endian", excerpt(line));
  } else if (w[0] == "element") {
    Element e;
    if (w.size() != 3 ||
        std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count).ptr != w[2].data() + w[2].size())
      failMesh(at, "'element NAME COUNT' with a count ≥ 0", excerpt(line));
    e.name = std::string(w[1]);
    h.elements.push_back(std::move(e));
  } else if (w[0] == "property") {
    if (h.elements.empty()) failMesh(at, "a property after its element", excerpt(line));
    Property p;
    const bool ok = w.size() >= 3 && w[1] == "list" ? w.size() == 5 && scalarType(w[2], p.count_type) &&
                                                          !p.count_type.is_float && scalarType(w[3], p.type)
                                                    : w.size() == 3 && scalarType(w[1], p.type);
    if (!ok)
      failMesh(at, "'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME' (integer count type)",
               excerpt(line));
    p.is_list = w[1] == "list";
    p.name = std::string(w.back());
    h.elements.back().properties.push_back(std::move(p));
  } else if (w[0] != "comment" && w[0] != "obj_info") {
    failMesh(at, "format, element, property, comment, obj_info or end_header", excerpt(line));
  }
}

Header parseHeader(std::string_view b, const std::string& where) {
  Header h;
  std::size_t pos = 0;
  bool first = true;
  for (;;) {
    const std::size_t end = b.find('\n', pos);
    if (end == std::string_view::npos)
      failMesh(where, "a PLY header ending in 'end_header'", "the end of the file inside the header");
    std::string_view line = b.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto w = words(line);
    if (first) {
      if (w.size() != 1 || w[0] != "ply") failMesh(where, "a PLY file (first line 'ply')", excerpt(line));
      first = false;
      continue;
    }
    if (w.empty()) continue;
    if (w[0] == "end_header") break;
    headerStatement(w, h, where, line);
  }
  h.body = pos;
  return h;
}

// The body's values in order, as doubles, from ASCII tokens or binary scalars.
class Values {
 public:
  Values(std::string_view body, Encoding e, std::string where)
      : b_(body), e_(e), where_(std::move(where)), tokens_(body) {}
  std::size_t remaining() const { return b_.size() - (e_ == Encoding::Ascii ? tokens_.position() : pos_); }
  double next(const ScalarType& t) {
    if (e_ == Encoding::Ascii) return nextToken();
    if (remaining() < static_cast<std::size_t>(t.bytes))
      failMesh(where_, "a PLY body as long as its header says", "the end of the file");
    std::uint64_t u = 0;
    unsigned char raw[8];
    std::memcpy(raw, b_.data() + pos_, static_cast<std::size_t>(t.bytes));
    pos_ += static_cast<std::size_t>(t.bytes);
    const bool swap = (e_ == Encoding::BigEndian) != (std::endian::native == std::endian::big);
    for (int k = 0; k < t.bytes; ++k) u |= std::uint64_t(raw[swap ? t.bytes - 1 - k : k]) << (8 * k);
    if (t.is_float)
      return t.bytes == 4 ? std::bit_cast<float>(static_cast<std::uint32_t>(u)) : std::bit_cast<double>(u);
    if (!t.is_signed) return static_cast<double>(u);
    const int shift = 64 - 8 * t.bytes;  // sign-extend
    return static_cast<double>(static_cast<std::int64_t>(u << shift) >> shift);
  }

 private:
  double nextToken() {
    const std::string_view token = tokens_.next();
    if (token.empty()) failMesh(where_, "a PLY body as long as its header says", "the end of the file");
    double v;
    if (!parseNumber(token, v)) failMesh(where_, "a number in the PLY body", excerpt(token));
    return v;
  }
  std::string_view b_;
  Encoding e_;
  std::string where_;
  Tokens tokens_;        // the ASCII body's
  std::size_t pos_ = 0;  // the binary body's next byte
};

// The fewest bytes one row of `e` takes: its properties' sizes (a list: its count), or in ASCII 2 per value.
std::uint64_t minRowBytes(const Element& e, Encoding enc) {
  std::uint64_t n = 0;
  for (const auto& p : e.properties)
    n += enc == Encoding::Ascii ? 2
                                : static_cast<std::uint64_t>(p.is_list ? p.count_type.bytes : p.type.bytes);
  return n;
}

// Where each of x, y, z, nx, ny, nz is among the vertex element's properties (-1: absent).
std::array<int, 6> vertexFields(const Element& e) {
  static constexpr const char* kNames[] = {"x", "y", "z", "nx", "ny", "nz"};
  std::array<int, 6> at{-1, -1, -1, -1, -1, -1};
  for (std::size_t i = 0; i < e.properties.size(); ++i)
    for (int k = 0; k < 6; ++k)
      if (e.properties[i].name == kNames[k] && !e.properties[i].is_list) at[k] = static_cast<int>(i);
  return at;
}

void readElement(const Element& e, Values& v, RawMesh& raw, const std::string& where) {
  if (e.count > 0 && e.properties.empty())
    failMesh(where, "an element with properties",
             "'" + e.name + "' of " + std::to_string(e.count) + " rows and none");
  const bool vertex = e.name == "vertex", face = e.name == "face";
  const auto fields = vertexFields(e);
  const bool normals = fields[3] >= 0 && fields[4] >= 0 && fields[5] >= 0;
  if (vertex && (fields[0] < 0 || fields[1] < 0 || fields[2] < 0))
    failMesh(where, "a vertex element with x, y and z", "one without");
  std::vector<double> values(e.properties.size());
  for (std::uint64_t r = 0; r < e.count; ++r) {
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const auto& p = e.properties[i];
      if (!p.is_list) {
        values[i] = v.next(p.type);
        continue;
      }
      const double n = v.next(p.count_type);
      if (!(n >= 0) || n != std::floor(n) || n > static_cast<double>(v.remaining()))
        failMesh(where, "a list length, an integer within the file",
                 std::to_string(n) + " in element '" + e.name + "'");
      const bool corners = face && (p.name == "vertex_indices" || p.name == "vertex_index");
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const double c = v.next(p.type);
        if (!corners) continue;
        if (!(c >= 0) || c != std::floor(c) || c >= 2147483647.0)
          failMesh(where, "a face's vertex index, an integer ≥ 0", std::to_string(c));
        raw.corners.push_back(static_cast<int>(c));
      }
      if (corners) raw.face_sizes.push_back(static_cast<int>(n));
    }
    if (vertex) {
      raw.vertices.emplace_back(values[static_cast<std::size_t>(fields[0])],
                                values[static_cast<std::size_t>(fields[1])],
                                values[static_cast<std::size_t>(fields[2])]);
      if (normals)
        raw.normals.emplace_back(values[static_cast<std::size_t>(fields[3])],
                                 values[static_cast<std::size_t>(fields[4])],
                                 values[static_cast<std::size_t>(fields[5])]);
    }
  }
}

}  // namespace

RawMesh parsePly(std::string_view bytes, const std::string& where) {
  const Header h = parseHeader(bytes, where);
  Values v(bytes.substr(h.body), h.encoding, where);
  RawMesh raw;
  for (const auto& e : h.elements) {
    // A count the rest of the file cannot hold is refused before anything is read or allocated.
    const std::uint64_t row = minRowBytes(e, h.encoding);
    if (row > 0 && e.count > v.remaining() / row + 1)
      failMesh(where,
               "element '" + e.name + "' of at most " + std::to_string(v.remaining() / row + 1) +
                   " rows (the bytes left)",
               std::to_string(e.count) + " rows");
    if (e.name == "vertex") raw.vertices.reserve(static_cast<std::size_t>(e.count));
    readElement(e, v, raw, where);
  }
  for (const int c : raw.corners)
    if (static_cast<std::size_t>(c) >= raw.vertices.size())
      failMesh(where, "face corners among the " + std::to_string(raw.vertices.size()) + " vertices",
               "index " + std::to_string(c));
  return raw;
}

}  // namespace tipgrasp::kinematics::detail

#include "tipgrasp/perception/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool hasField(const pcl::PCLPointCloud2& c, const std::string& name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// PCL's PCDReader reads on past DATA while the next line (after empty lines and comments) begins with one of
// its header keywords, and such a line, the body's first bytes, redefines the header under the body it
// already located (a binary body starting "FIELDS" segfaults in PCDReader::read: found by
// fuzz/targets/cloud_file.cpp). Refuses that body.
void checkBodyStart(std::istream& in, const std::string& where) {
  static constexpr const char* kKeywords[] = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                              "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string first;
    ls >> first;
    if (!first.empty() && first[0] == '#') continue;
    const bool header_line = std::any_of(std::begin(kKeywords), std::end(kKeywords),
                                         [&](const char* k) { return first.rfind(k, 0) == 0; });
    if (!header_line) return;
    std::string shown = line.substr(0, 40);  // for the message, unprintable bytes as '?'
    for (char& c : shown)
      if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    throw FileError(describeMismatch(where, "the points after DATA", "another header line '" + shown + "'"));
  }
}

// PCL's reader of a compressed PCD body allocates the uncompressed size the body states before comparing it
// with the header's points (a fuzzed file stating 3.96 GB for 192 points: fuzz/targets/cloud_file.cpp). The
// body begins at `offset` with two little-endian 32-bit sizes, compressed then uncompressed: the
// uncompressed one must be POINTS x the point's bytes, the compressed one within the file.
void checkCompressedBody(const std::filesystem::path& file, std::size_t offset, std::size_t expected) {
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  unsigned char b[8] = {};
  in.read(reinterpret_cast<char*>(b), sizeof(b));
  if (!in)
    throw FileError(
        describeMismatch(where, "a compressed body's two sizes after DATA", "the end of the file"));
  auto u32 = [&](int k) {
    return std::uint32_t{b[k]} | std::uint32_t{b[k + 1]} << 8 | std::uint32_t{b[k + 2]} << 16 |
           std::uint32_t{b[k + 3]} << 24;
  };
  const std::uint64_t compressed = u32(0), uncompressed = u32(4),
                      file_bytes = std::filesystem::file_size(file);
  if (uncompressed != expected)
    throw FileError(describeMismatch(
        where,
        "a compressed body of " + std::to_string(expected) + " bytes uncompressed (POINTS x point size)",
        std::to_string(uncompressed) + " bytes"));
  if (offset + 8 + compressed > file_bytes)
    throw FileError(describeMismatch(
        where, "a compressed body of " + std::to_string(compressed) + " bytes",
        "a file that ends " + std::to_string(offset + 8 + compressed - file_bytes) + " bytes early"));
}

// PCL's readers crash on some malformed files (a PCD without FIELDS segfaults in PCDReader::read): check the
// header here first, so bad input is an error that says what was wrong.
void checkPcdHeader(const std::filesystem::path& file) {
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::size_t fields = 0, sizes = 0, types = 0, counts = 0, point_bytes = 0;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::vector<std::size_t> size_list, count_list;
  std::size_t header_bytes = 0;
  while (std::getline(in, line)) {
    header_bytes += line.size() + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    std::vector<std::string> values;
    for (std::string v; ls >> v;) values.push_back(v);
    auto number = [&](const std::string& v) {
      try {
        std::size_t used = 0;
        const long long n = std::stoll(v, &used);
        if (used != v.size() || n < 0) throw std::invalid_argument(v);
        return n;
      } catch (const std::exception&) {
        throw FileError(
            describeMismatch(where, "a PCD header with a non-negative integer " + key, "'" + v + "'"));
      }
    };
    if (key == "VERSION") continue;
    if (key == "FIELDS")
      fields = values.size();
    else if (key == "SIZE") {
      sizes = values.size();
      for (const auto& v : values) size_list.push_back(static_cast<std::size_t>(number(v)));
    } else if (key == "TYPE")
      types = values.size();
    else if (key == "COUNT") {
      counts = values.size();
      for (const auto& v : values) count_list.push_back(static_cast<std::size_t>(number(v)));
    } else if (key == "WIDTH" && values.size() == 1)
      width = number(values[0]);
    else if (key == "HEIGHT" && values.size() == 1)
      height = number(values[0]);
    else if (key == "POINTS" && values.size() == 1)
      points = number(values[0]);
    else if (key == "VIEWPOINT")
      continue;
    else if (key == "DATA" && values.size() == 1) {
      data = values[0];
      checkBodyStart(in, where);
      break;
    } else {
      throw FileError(describeMismatch(where,
                                       "a PCD header (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, "
                                       "VIEWPOINT, POINTS, DATA)",
                                       "the line '" + line.substr(0, 60) + "'"));
    }
  }
  if (fields == 0 || sizes != fields || types != fields || (counts != 0 && counts != fields))
    throw FileError(describeMismatch(where,
                                     "a PCD header with FIELDS, and SIZE and TYPE (and COUNT) for each field",
                                     std::to_string(fields) + " fields, " + std::to_string(sizes) +
                                         " sizes, " + std::to_string(types) + " types"));
  if (width < 0 || points < 0 || data.empty())
    throw FileError(
        describeMismatch(where, "a PCD header with WIDTH, POINTS and DATA", "a header without them"));
  if (width * height != points)
    throw FileError(describeMismatch(
        where, "WIDTH x HEIGHT = POINTS",
        std::to_string(width) + " x " + std::to_string(height) + " != " + std::to_string(points)));
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    throw FileError(describeMismatch(where, "DATA ascii, binary or binary_compressed", "DATA " + data));
  for (std::size_t i = 0; i < fields; ++i) point_bytes += size_list[i] * (counts ? count_list[i] : 1);
  if (data == "binary" &&
      std::filesystem::file_size(file) < header_bytes + static_cast<std::size_t>(points) * point_bytes)
    throw FileError(describeMismatch(
        where, std::to_string(points) + " points of " + std::to_string(point_bytes) + " bytes",
        "a truncated file (" + std::to_string(std::filesystem::file_size(file)) + " bytes)"));
  if (data == "binary_compressed")
    checkCompressedBody(file, header_bytes, static_cast<std::size_t>(points) * point_bytes);
}

// Bytes a PLY scalar type takes in a binary file (0: not a PLY type).
std::size_t plyTypeBytes(const std::string& type) {
  static const std::pair<const char*, std::size_t> kTypes[] = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, bytes] : kTypes)
    if (type == name) return bytes;
  return 0;
}

// PCL's PLY reader crashes or allocates without bound on some headers: a vertex count that is not a
// non-negative integer is read as unsigned (-1: 48 GB allocated, found by fuzz/targets/cloud_file.cpp).
// Checks the header's shape, and that the vertices fit in the file: each takes at least its properties' bytes
// (binary) or two characters a property (ASCII).
void checkPlyHeader(const std::filesystem::path& file) {
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0)
    throw FileError(describeMismatch(where, "a PLY file (first line 'ply')", "'" + line.substr(0, 40) + "'"));
  bool vertex = false, in_vertex = false, binary = false;
  std::uint64_t vertices = 0, vertex_bytes = 0;
  for (int n = 0; std::getline(in, line) && n < 1000; ++n) {
    std::istringstream ls(line);
    std::string key, a, b;
    ls >> key >> a >> b;
    if (key == "format") binary = a != "ascii";
    if (key == "element") {
      in_vertex = a == "vertex";
      if (in_vertex) {
        vertex = true;
        if (b.empty() || b.size() > 12 || b.find_first_not_of("0123456789") != std::string::npos)
          throw FileError(describeMismatch(where, "a PLY vertex count (a non-negative integer)",
                                           "'" + b.substr(0, 20) + "'"));
        vertices = std::stoull(b);
      }
    }
    if (key == "property" && in_vertex)
      vertex_bytes += binary ? (a == "list" ? 1 : std::max<std::size_t>(plyTypeBytes(a), 1)) : 2;
    if (key == "end_header") {
      if (!vertex) throw FileError(describeMismatch(where, "a PLY with an 'element vertex'", "none"));
      const std::uint64_t file_bytes = std::filesystem::file_size(file);
      if (vertices * std::max<std::uint64_t>(vertex_bytes, 1) > file_bytes)
        throw FileError(describeMismatch(
            where,
            std::to_string(vertices) + " vertices of at least " + std::to_string(vertex_bytes) + " bytes",
            "a file of " + std::to_string(file_bytes) + " bytes"));
      return;
    }
  }
  throw FileError(describeMismatch(where, "a PLY header ending in end_header", "no end_header"));
}

}  // namespace

Frame readCloudFile(const std::filesystem::path& file, const CloudFileOptions& options) {
  const std::string where = file.string();
  if (!std::filesystem::is_regular_file(file))
    throw FileError(describeMismatch(where, "a PCD or PLY point-cloud file", "no such file"));
  if (std::filesystem::file_size(file) == 0)
    throw FileError(describeMismatch(where, "a PCD or PLY point-cloud file", "an empty file"));
  const std::string ext = lower(file.extension().string());
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext != ".pcd" && ext != ".ply")
    throw FileError(describeMismatch(where, "a .pcd or .ply file", "extension '" + ext + "'"));
  try {  // PCL's readers throw on some malformed headers (std::out_of_range: fuzz/targets/cloud_file.cpp)
    if (ext == ".pcd") {
      checkPcdHeader(file);
      pcl::PCDReader reader;
      rc = reader.read(file.string(), blob);
    } else {
      checkPlyHeader(file);
      pcl::PLYReader reader;
      rc = reader.read(file.string(), blob);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(describeMismatch(where, "a readable " + ext.substr(1) + " point cloud",
                                     std::string("a file PCL's reader failed on (") + e.what() + ")"));
  }
  if (rc < 0)
    throw FileError(
        describeMismatch(where, "a readable " + ext.substr(1) + " point cloud", "a malformed file"));
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z"))
    throw FileError(describeMismatch(where, "x, y, z fields", "a cloud without them"));
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw FileError(describeMismatch(where, "at least one point", "an empty cloud"));
  if (blob.data.size() < n * blob.point_step)
    throw FileError(describeMismatch(where, std::to_string(n) + " points of data", "a truncated file"));

  Frame f;
  f.origin = where;
  f.width = static_cast<int>(blob.width);
  f.height = static_cast<int>(blob.height);
  f.points_C.resize(3, static_cast<Eigen::Index>(n));
  const bool colour = hasField(blob, "rgb") || hasField(blob, "rgba");
  if (colour) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    f.rgb.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      f.points_C.col(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap();
      f.rgb[3 * i] = cloud[i].r;
      f.rgb[3 * i + 1] = cloud[i].g;
      f.rgb[3 * i + 2] = cloud[i].b;
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    for (std::size_t i = 0; i < n; ++i)
      f.points_C.col(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap();
  }
  // Treat inf like NaN (no return); scale to metres.
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  std::size_t valid = 0;
  for (Eigen::Index i = 0; i < f.points_C.cols(); ++i) {
    auto p = f.points_C.col(i);
    if (!p.allFinite()) {
      p.setConstant(std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    p *= static_cast<float>(options.unit_scale);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    ++valid;
  }
  if (valid > 0) {
    const double extent = (hi - lo).maxCoeff();
    if (extent > options.max_plausible_extent)
      throw FileError(describeMismatch(
          where, "a scene at most " + std::to_string(options.max_plausible_extent) + " m across (metres)",
          std::to_string(extent) + " m: is the cloud in millimetres? Give its unit (--unit mm)"));
  }
  return f;
}

void writePcd(const std::filesystem::path& file, const Frame& frame) {
  const std::size_t n = frame.numPoints();
  if (n != static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height))
    throw InvalidArgument(describeMismatch("writePcd " + file.string(), "width x height points",
                                           std::to_string(n) + " points for " + std::to_string(frame.width) +
                                               "x" + std::to_string(frame.height)));
  int rc = 0;
  if (!frame.rgb.empty()) {
    pcl::PointCloud<pcl::PointXYZRGB> c(static_cast<std::uint32_t>(frame.width),
                                        static_cast<std::uint32_t>(frame.height));
    for (std::size_t i = 0; i < n; ++i) {
      c[i].getVector3fMap() = frame.points_C.col(static_cast<Eigen::Index>(i));
      c[i].r = frame.rgb[3 * i];
      c[i].g = frame.rgb[3 * i + 1];
      c[i].b = frame.rgb[3 * i + 2];
    }
    c.is_dense = frame.numValid() == n;
    rc = pcl::io::savePCDFileBinary(file.string(), c);
  } else {
    pcl::PointCloud<pcl::PointXYZ> c(static_cast<std::uint32_t>(frame.width),
                                     static_cast<std::uint32_t>(frame.height));
    for (std::size_t i = 0; i < n; ++i)
      c[i].getVector3fMap() = frame.points_C.col(static_cast<Eigen::Index>(i));
    c.is_dense = frame.numValid() == n;
    rc = pcl::io::savePCDFileBinary(file.string(), c);
  }
  if (rc < 0)
    throw FileError(describeMismatch(file.string(), "a writable PCD file", "PCL could not write it"));
}

}  // namespace tipgrasp::perception

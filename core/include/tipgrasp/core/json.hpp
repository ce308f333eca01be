#pragma once
/// JSON output of results (nlohmann-json). Vectors as arrays, poses as 4x4 row-major nested arrays, metres.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tipgrasp/core/types.hpp"

namespace tipgrasp {

/// Keys keep their insertion order, so printed results read in a stable, meaningful order.
using Json = nlohmann::ordered_json;

/// Pretty-prints with 2-space indents but keeps arrays of numbers (vectors, matrix rows) on one line.
std::string formatJson(const Json& j);

Json toJson(const Eigen::VectorXd& v);
Json toJson(const Eigen::Vector3d& v);
/// {"p": [x,y,z], "n": [x,y,z]}
Json toJson(const Contact& c);
/// 4x4 row-major: [[r00,r01,r02,tx],[...],[...],[0,0,0,1]]
Json toJson(const Pose& X);

/// Reads a 3-vector; throws InvalidArgument naming `where` if j is not an array of 3 finite numbers.
Eigen::Vector3d vector3FromJson(const Json& j, const std::string& where);
/// Reads {"p": [...], "n": [...]}; n is normalized (throws if it has zero length).
Contact contactFromJson(const Json& j, const std::string& where);
/// Reads a 4x4 row-major rigid transform (as toJson writes it); throws InvalidArgument naming `where` if it
/// is not 4 rows of 4 finite numbers, its last row is not [0,0,0,1], or its rotation is not orthonormal
/// (1e-6).
Pose poseFromJson(const Json& j, const std::string& where);

/// Parses a JSON file; throws FileError naming `what` and the file if it cannot be read or is not JSON.
Json readJsonFile(const std::filesystem::path& file, const std::string& what);

}  // namespace tipgrasp

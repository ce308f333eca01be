#pragma once
// Reading URDF and sidecar pieces shared by the hand and arm loaders (kinematics-internal).

#include <urdf_model/model.h>

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics::detail {

/// A URDF <origin> as a Pose (quaternion normalized).
Pose toPose(const urdf::Pose& p);
/// A mesh URI (file://, package://<pkg>/<rest> relative to base_dir, relative or absolute path).
std::filesystem::path resolveMeshPath(const std::string& uri, const std::filesystem::path& base_dir,
                                      const std::string& where);
/// One URDF collision element as a CollisionShape in the link frame; ModelError for a degenerate shape.
CollisionShape toShape(const urdf::Collision& col, const std::filesystem::path& base_dir,
                       const std::string& where);
/// A JSON array of 3 finite numbers; ModelError naming `where` otherwise.
Eigen::Vector3d readVector3(const nlohmann::json& j, const std::string& where);
/// Throws FileError "<source>: expected links and joints forming a tree, got joint 'J' closing a cycle
/// through link 'L'" when the joints' parent and child links make a cycle, or "... got joint 'J' giving link
/// 'L' a second parent ..." (urdfdom 3.0 leaks the links of a cyclic model: found by
/// fuzz/targets/hand_urdf.cpp), and "<source>: expected a well-formed URDF (XML), got an XML error: ..." for
/// text that is not well-formed XML (tinyxml2's message, with its line). Anything else malformed is left to
/// urdfdom.
void checkJointsFormATree(const std::string& urdf_xml, const std::string& source);
/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names);

}  // namespace tipgrasp::kinematics::detail

#pragma once
/// HandModel: an immutable kinematic and collision model of a multi-fingered hand, loaded from a URDF plus a
/// small sidecar file (`<urdf stem>.hand.json`) that says which links carry the fingertip contact frames.
///
/// Frames: the hand frame H is the URDF root link's frame. Units: metres, radians.
/// Joint values: q ∈ R^d holds the actuated joints only, in the order the sidecar's "actuated_joints" lists
/// them (default: depth-first order from the root). Mimic joints are derived: θ_mimic = multiplier · θ_source
/// + offset.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tipgrasp/core/types.hpp"

namespace tipgrasp::kinematics {

enum class JointType { Fixed, Revolute, Continuous, Prismatic };

/// One collision primitive of a link, in the link frame.
struct CollisionShape {
  enum class Type { Box, Cylinder, Sphere, Mesh };
  Type type = Type::Box;
  /// Box: full side lengths (x, y, z). Cylinder: (radius, length, 0), axis along z. Sphere: (radius, 0, 0).
  /// Mesh: the scale factors that were applied to the loaded vertices.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// The shape's frame S in the link frame L.
  Pose X_LS = Pose::Identity();
  /// Mesh only: vertices in S, metres.
  std::shared_ptr<const TriangleMesh> mesh;
};

struct Link {
  std::string name;
  int parent_joint = -1;  ///< index into HandModel::joints(), -1 for the root
  std::vector<int> child_joints;
  std::vector<CollisionShape> collision;
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  /// Joint frame J in the parent link's frame P (the URDF <origin>).
  Pose X_PJ = Pose::Identity();
  /// Unit axis in J (revolute, continuous, prismatic).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// Own limits (rad or m). Continuous joints get [-π, π].
  double lower = 0.0;
  double upper = 0.0;
  /// The URDF's <limit velocity>, rad/s (m/s); 0 if it gives none.
  double max_velocity = 0.0;
  /// Index into q of the actuated joint that drives this one (itself if actuated), -1 if fixed.
  int source = -1;
  /// θ = multiplier · q[source] + offset (1 and 0 for an actuated joint; mimic chains are composed).
  double multiplier = 1.0;
  double offset = 0.0;
  bool is_mimic = false;
};

/// A fingertip contact frame: the pad's contact point and outward pad normal, fixed in a link.
struct FingertipFrame {
  std::string name;
  int link = -1;
  Eigen::Vector3d p_L = Eigen::Vector3d::Zero();   ///< contact point in the link frame, m
  Eigen::Vector3d n_L = Eigen::Vector3d::UnitX();  ///< unit outward pad normal in the link frame
};

class HandModel {
 public:
  /// Loads `urdf` and its sidecar `<stem>.hand.json` in the same folder (or `sidecar` if given).
  /// Throws FileError (missing, unreadable, malformed) or ModelError (inconsistent model).
  static HandModel fromUrdfFile(const std::filesystem::path& urdf,
                                const std::optional<std::filesystem::path>& sidecar = std::nullopt);
  /// Builds from text; `base_dir` resolves relative mesh file names.
  static HandModel fromUrdfString(const std::string& urdf_xml, const std::string& sidecar_json,
                                  const std::filesystem::path& base_dir = {},
                                  const std::string& source = "<string>");

  const std::string& name() const { return name_; }
  /// Where the model was loaded from (for messages).
  const std::string& source() const { return source_; }
  /// d: number of actuated joints.
  int numActuated() const { return static_cast<int>(actuated_.size()); }
  /// f: number of fingertips.
  int numFingertips() const { return static_cast<int>(fingertips_.size()); }

  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  /// Joint indices in traversal order (every joint after the joint of its parent link).
  const std::vector<int>& jointOrder() const { return joint_order_; }
  /// Joint index of each actuated coordinate q[k].
  const std::vector<int>& actuatedJoints() const { return actuated_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const std::vector<FingertipFrame>& fingertips() const { return fingertips_; }
  /// The "open" configuration named in the sidecar (default: zero clamped into the limits).
  const Eigen::VectorXd& openConfiguration() const { return open_; }
  /// Each actuated coordinate's speed limit, rad/s: the sidecar's axis_limits.velocity_rad_s, else the URDF's
  /// <limit velocity> (1 rad/s if it has none).
  const Eigen::VectorXd& velocityLimits() const { return max_velocity_; }
  /// Each actuated coordinate's acceleration limit, rad/s²: the sidecar's axis_limits.acceleration_rad_s2,
  /// else velocityLimits() / 0.5 s.
  const Eigen::VectorXd& accelerationLimits() const { return max_acceleration_; }
  /// Link pairs (a < b) that the self-collision check skips: adjacent links plus the sidecar's list.
  const std::vector<std::pair<int, int>>& excludedCollisionPairs() const { return excluded_pairs_; }
  /// 64-bit FNV-1a hash of the URDF and sidecar text: a changed model never matches an old cache.
  std::uint64_t contentHash() const { return content_hash_; }

  /// Index of a link by name, or -1.
  int linkIndex(const std::string& name) const;
  /// Index of a joint by name, or -1.
  int jointIndex(const std::string& name) const;

  /// Throws InvalidArgument unless q has d finite entries within [lower − tol, upper + tol].
  void checkConfiguration(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

 private:
  friend struct UrdfHandLoader;  // fromUrdfString's steps (hand_model.cpp)
  HandModel() = default;

  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> joint_order_;
  std::vector<int> actuated_;
  Eigen::VectorXd lower_, upper_, open_, max_velocity_, max_acceleration_;
  std::vector<FingertipFrame> fingertips_;
  std::vector<std::pair<int, int>> excluded_pairs_;
  std::uint64_t content_hash_ = 0;
};

}  // namespace tipgrasp::kinematics

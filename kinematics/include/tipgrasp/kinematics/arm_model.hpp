#pragma once
/// ArmModel: an immutable kinematic and collision model of a serial arm, loaded from a URDF plus a sidecar
/// (`<urdf stem>.arm.json`) naming the chain's base and tip links, the acceleration limits the URDF cannot
/// carry, and (optionally) the arm's ortho-parallel parameters for the analytic inverse kinematics.
///
/// Frames: B is the chain's base link frame, T the tip link frame (for the KR5: base_link and tool0).
/// Body k (k = 0 the base, k = 1..n the body moved by joint k) has frame L_k. Units: metres, radians,
/// seconds. Joint values q ∈ R^n: the chain's movable joints from base to tip.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/opw_kinematics.hpp"

namespace tipgrasp::kinematics {

/// One movable joint of the chain.
struct ArmJoint {
  std::string name;
  /// Revolute or Prismatic (continuous joints are revolute with limits [-π, π]).
  JointType type = JointType::Revolute;
  /// The joint frame J in the previous body's frame (fixed joints between them composed in).
  Pose X_PJ = Pose::Identity();
  /// Unit axis in J.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0.0, upper = 0.0;  ///< rad (m for prismatic)
  double max_velocity = 0.0;        ///< rad/s (m/s), from the URDF <limit velocity>
  double max_acceleration = 0.0;    ///< rad/s² (m/s²), from the sidecar
};

/// One rigid body of the chain: the links rigidly attached to it and their collision shapes in its frame.
struct ArmBody {
  std::vector<std::string> link_names;  ///< the first is the body's own link
  std::vector<Pose> X_LLink;            ///< each link's frame in the body's frame (link_names order)
  std::vector<CollisionShape> collision;
};

class ArmModel {
 public:
  /// Loads `urdf` and its sidecar `<stem>.arm.json` in the same folder (or `sidecar` if given).
  /// Throws FileError (missing, unreadable, malformed) or ModelError (no chain between the links, a bad
  /// limit, OPW parameters that do not reproduce the URDF's forward kinematics).
  static ArmModel fromUrdfFile(const std::filesystem::path& urdf,
                               const std::optional<std::filesystem::path>& sidecar = std::nullopt);
  /// Builds from text; `base_dir` resolves relative mesh file names.
  static ArmModel fromUrdfString(const std::string& urdf_xml, const std::string& sidecar_json,
                                 const std::filesystem::path& base_dir = {},
                                 const std::string& source = "<string>");

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  /// n: the number of movable joints of the chain.
  int numJoints() const { return static_cast<int>(joints_.size()); }
  const std::vector<ArmJoint>& joints() const { return joints_; }
  /// n + 1 bodies: bodies()[0] is the base, bodies()[k] is moved by joints()[k - 1].
  const std::vector<ArmBody>& bodies() const { return bodies_; }
  /// The tip link frame T in the last body's frame.
  const Pose& X_LnT() const { return X_LnT_; }
  const std::string& baseLink() const { return base_link_; }
  const std::string& tipLink() const { return tip_link_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const Eigen::VectorXd& velocityLimits() const { return max_velocity_; }
  const Eigen::VectorXd& accelerationLimits() const { return max_acceleration_; }
  /// The sidecar's home configuration (default: zero clamped into the limits).
  const Eigen::VectorXd& homeConfiguration() const { return home_; }
  /// The ortho-parallel parameters, when the sidecar gives them (then numJoints() == 6).
  const std::optional<OpwParameters>& opw() const { return opw_; }
  /// The URDF tip frame T in the OPW tool frame: X_BT(q) = opwForward(q) · X_OT for every q (checked at
  /// load).
  const Pose& X_OT() const { return X_OT_; }
  /// 64-bit FNV-1a hash of the URDF and sidecar text.
  std::uint64_t contentHash() const { return content_hash_; }

  /// The body that carries link `name` and the link's frame in that body's frame; body -1 if the arm has no
  /// such link.
  std::pair<int, Pose> findLink(const std::string& name) const;

  /// Throws InvalidArgument unless q has n finite entries within [lower − tol, upper + tol].
  void checkConfiguration(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

 private:
  friend struct UrdfArmLoader;  // fromUrdfString's steps (arm_model.cpp)
  ArmModel() = default;

  std::string name_, source_, base_link_, tip_link_;
  std::vector<ArmJoint> joints_;
  std::vector<ArmBody> bodies_;
  Pose X_LnT_ = Pose::Identity();
  Eigen::VectorXd lower_, upper_, max_velocity_, max_acceleration_, home_;
  std::optional<OpwParameters> opw_;
  Pose X_OT_ = Pose::Identity();
  std::uint64_t content_hash_ = 0;
};

/// Every body's frame L_k in B for the joint values q (bodies() order). Throws InvalidArgument for a q of the
/// wrong length or with NaN; limits are not checked.
void armBodyPoses(const ArmModel& arm, const Eigen::VectorXd& q, std::vector<Pose>& X_BL);
/// The tip frame T in B for the joint values q.
Pose armTipPose(const ArmModel& arm, const Eigen::VectorXd& q);

}  // namespace tipgrasp::kinematics

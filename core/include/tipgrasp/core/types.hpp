#pragma once
/// Geometric types shared by every module. Units: metres; normals are unit vectors.

#include <Eigen/Geometry>
#include <vector>

namespace tipgrasp {

/// A rigid transform. Name instances after their frames: X_AB maps points from frame B into frame A
/// (p_A = X_AB * p_B).
using Pose = Eigen::Isometry3d;

/// A point contact: position p and unit outward normal n, both in one stated frame.
struct Contact {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
};

/// Applies a rigid transform to a contact (p is moved, n is rotated).
Contact transform(const Pose& X_AB, const Contact& c_B);

/// A fingertip grasp γ = (c_1..c_f): one contact per fingertip, in the order of the hand's fingertips,
/// object frame, outward surface normals.
struct FingertipGrasp {
  std::vector<Contact> contacts;

  std::size_t numFingertips() const { return contacts.size(); }
};

}  // namespace tipgrasp

namespace tipgrasp {

/// A triangle mesh in one stated frame, metres. Triangles index columns of `vertices`, counter-clockwise seen
/// from outside.
struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  Eigen::Matrix3Xi triangles;

  std::size_t numVertices() const { return static_cast<std::size_t>(vertices.cols()); }
  std::size_t numTriangles() const { return static_cast<std::size_t>(triangles.cols()); }
};

}  // namespace tipgrasp

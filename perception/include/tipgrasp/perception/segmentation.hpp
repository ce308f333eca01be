#pragma once
/// Tabletop segmentation (PCL): crop, NaN removal, voxel downsampling, RANSAC table plane, Euclidean
/// clustering of what stands above the plane, and normals oriented away from each object's inside.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/perception/camera.hpp"

namespace tipgrasp::perception {

/// A cell's workspace: a box in the world frame W (its centre frame and full side lengths, metres), and the
/// camera's pose in W for frames that do not carry their own (Frame::X_WC).
struct WorkspaceBox {
  Pose X_WBox = Pose::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Pose X_WC = Pose::Identity();
};

struct SegmentationOptions {
  /// Crop box in the camera frame, metres (the Kinect's range along z).
  Eigen::Vector3d crop_min{-2.0, -2.0, 0.3};
  Eigen::Vector3d crop_max{2.0, 2.0, 4.0};
  /// Voxel-grid leaf size, metres.
  double voxel_size = 0.004;
  /// RANSAC: inlier distance to the table plane and iterations.
  double plane_distance = 0.008;
  int plane_iterations = 300;
  /// A plane is the table only if it holds this share of the cropped points and faces the camera within
  /// plane_max_tilt of the viewing direction to its centroid (radians, 80°).
  double min_table_share = 0.15;
  double plane_max_tilt = 1.396;
  /// Points nearer the plane than this (metres) belong to the table.
  double min_height = 0.008;
  /// Points higher than this above the plane are ignored (metres).
  double max_height = 0.5;
  /// Euclidean clustering: neighbour distance and cluster sizes in downsampled points.
  double cluster_tolerance = 0.012;
  int min_cluster_points = 40;
  int max_cluster_points = 200000;
  /// Clusters whose points lie only in the table's convex hull margin are kept; clusters whose centroid
  /// projects outside the table's extent by more than this are dropped (metres).
  double outside_table_margin = 0.05;
  /// The workspace: clusters whose centroid lies farther than this from where the camera's optical axis
  /// meets the support plane (measured along the plane) are clutter and dropped, metres; ≤ 0 keeps every
  /// cluster. Default 0.4 (a camera aimed at the work area; the real Kinect frames' chairs and boxes in the
  /// background lie 0.5–0.8 m off its axis, the laptop and box 0.2 m).
  double workspace_radius = 0.4;
  /// The cell's workspace (e.g. the space over its table: apps::cellWorkspace). With it, returns outside the
  /// box are cropped before anything else and workspace_radius is not applied; without it (the default) the
  /// camera-frame crop and workspace_radius bound the workspace.
  std::optional<WorkspaceBox> workspace;
  /// Normal estimation radius, metres.
  double normal_radius = 0.012;
  /// Flying pixels (organized frames): a return with one of its 8 neighbours nearer and one farther than it
  /// by more than flying_pixel_jump × its depth hangs between an object and what lies behind it (a mixed
  /// pixel at a depth edge) and is dropped. Default 0.02 (2 cm at 1 m; a surface at 78° to the ray steps ~1
  /// cm per pixel there); ≤ 0 keeps every return.
  double flying_pixel_jump = 0.02;
};

/// Plane n·p + d = 0 in the camera frame, n unit and pointing toward the camera (up from the table).
struct TablePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

struct Cluster {
  /// Downsampled points and unit normals (pointing away from the object's inside, toward the camera for a
  /// single view), camera frame, metres.
  Eigen::Matrix3Xd points_C;
  Eigen::Matrix3Xd normals_C;
  /// Organized frames: the full-resolution pixels (v·width + u) of the cluster.
  std::vector<int> pixels;
};

enum class SegmentationStatus { Ok, NoValidPoints, NoTable };
const char* toString(SegmentationStatus s);

struct SegmentationResult {
  SegmentationStatus status = SegmentationStatus::Ok;
  /// Why the result is empty, for a status other than Ok.
  std::string reason;
  std::optional<TablePlane> table;
  /// Downsampled table inliers, camera frame.
  Eigen::Matrix3Xd table_points_C;
  std::vector<Cluster> clusters;
  std::size_t input_points = 0, valid_points = 0, downsampled_points = 0;
  /// Valid returns dropped as flying pixels, and outside the workspace box.
  std::size_t flying_points = 0, outside_workspace_points = 0;
  /// Seconds per stage: crop (with NaN removal), downsample, plane, cluster, normals (with the table-hull
  /// check and the full-resolution pixels).
  std::vector<std::pair<std::string, double>> stage_seconds;
};

/// Segments one frame. Never throws for bad data: a frame without valid points or without a table gives an
/// empty result with the status and a reason. Throws InvalidArgument for inconsistent options.
SegmentationResult segmentTabletop(const Frame& frame, const SegmentationOptions& options = {});

}  // namespace tipgrasp::perception

#pragma once
/// Completing the shape of an object seen from one side, for grasping objects nobody modelled: the observed
/// points mirrored about a symmetry plane perpendicular to the support plane, the plane chosen by how well
/// the mirrored points agree with the free space the sensor saw (Bohg, Johnson-Roberson, León, Felip, Gratal,
/// Bergström, Kragic, Morales, "Mind the gap — robotic grasping under incomplete observation", ICRA 2011).
///
/// Frames: C the camera's optical frame (x right, y down, z forward), metres. The camera is at C's origin.

#include <Eigen/Core>
#include <limits>
#include <string>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/perception/camera.hpp"
#include "tipgrasp/perception/segmentation.hpp"

namespace tipgrasp::perception {

struct ShapeCompletionOptions {
  /// Orientations of the symmetry plane's normal tried in the support plane, evenly over half a turn (≥ 1).
  /// Default 36 (5° apart).
  int orientations = 36;
  /// Offsets of the plane tried along its normal, this far apart, m (> 0). Default 0.002.
  double offset_step = 0.002;
  /// A mirrored point counts against the plane where the sensor saw more than this beyond it along its
  /// pixel's ray (that space is free), m (> 0). Default 0.01 (the Kinect's depth noise at 1 m is 3–4 mm).
  double free_space_tolerance = 0.01;
  /// Of the planes whose share of contradicted points is within this of the least, the one that makes the
  /// object deepest (its unseen side farthest from the camera) is chosen, in [0, 1]. Default 0.02.
  double violation_slack = 0.02;
  /// ... except for a thin object standing (a plate, a book, a laptop lid): where the seen top (normals
  /// within 37° of up, 30 points or more) spans along the plane's normal less than this share of the
  /// cluster's width across it, the shallowest such plane is chosen (the object as deep as its top), in
  /// [0, 1]. Default 0.3; 0: always the deepest.
  double thin_top_ratio = 0.3;
  /// Points scored per plane: every k-th point of the cluster, this many at most (≥ 10). Default 600.
  int scored_points = 600;
  /// The primitive alternative for round objects: a body of revolution about an axis perpendicular to the
  /// support plane (a bottle, a can, a jug, a ball), the observed points turned by a third and two thirds of
  /// a turn about it. Used instead of the mirror when the points' distance to the fitted axis varies by at
  /// most revolution_rms (RMS within 1 cm height bands, m; default 0.0025, the Kinect's noise at 1 m is
  /// 1.5–2 mm and a 5 cm box corner-on deviates ~5 mm), they span at least revolution_arc of a turn around
  /// it (radians; default 1.75, 100°), and the sensor contradicts at most revolution_contradicted of the
  /// turned points (default 0.12: an axis fitted to ±2 mm puts a few turned points just outside the
  /// silhouette; round objects scored 1–9% on the bench's scenes) or no more than the mirrored ones (within
  /// violation_slack). Off: revolution_rms = 0.
  double revolution_rms = 0.0025;
  double revolution_arc = 1.75;
  double revolution_contradicted = 0.12;
  /// The primitive alternative for boxes (a carton, a book on its side): a box standing on the support
  /// plane, its edges along the side faces' normals, its extents the points' (fitBox), its unseen faces
  /// sampled box_sample_spacing apart where no observed point lies within box_clearance. Used instead of the
  /// mirror when the points lie within box_rms of its surface (RMS with the worst 5% left out, m; default
  /// 0.004: the Kinect's noise at 1 m is 1.5–2 mm per face, rounded edges add to it), the sensor saw at
  /// least box_top_coverage of its top face (default 0.75: the top's extent is the box's unseen depth; a
  /// prism's triangle fills half of its box), and it contradicts at most box_contradicted of the unseen
  /// faces' samples (default 0.1) or no more than the mirrored points (within violation_slack). Tried after
  /// the revolution. Off: box_rms = 0.
  double box_rms = 0.004;
  double box_top_coverage = 0.75;
  double box_contradicted = 0.1;
  /// m, > 0. Defaults 0.004 (the segmentation's voxel) and 0.006.
  double box_sample_spacing = 0.004;
  double box_clearance = 0.006;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkShapeCompletionOptions(const ShapeCompletionOptions& options);

enum class CompletionMethod {
  Mirrored,  ///< mirrored about the chosen plane
  Revolved,  ///< a body of revolution about a vertical axis (a bottle, a can): the points turned about it
  Box,       ///< a box standing on the support plane: its faces sampled where the sensor did not see them
  Observed,  ///< not completed: the frame has no pixel grid to test free space against (an unorganized cloud
             ///< without intrinsics) and the cluster stays as seen
};
const char* toString(CompletionMethod method);

/// A box standing on the support plane, camera frame: its axes (columns: two horizontal edge directions and
/// the support plane's up), the centre of its bottom face on the plane, and its edge lengths along those
/// axes, m.
struct BoxFit {
  Eigen::Matrix3d axes_C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bottom_center_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// RMS distance of the observed points to the box's surface (its bottom excepted), the worst 5% left
  /// out, m.
  double rms = std::numeric_limits<double>::infinity();
  /// Share of the top face's 1 cm cells holding an observed point of the top, in [0, 1].
  double top_coverage = 0.0;
  /// False when no box was fitted (too few points, or another method was chosen before it was tried).
  bool valid = false;
};

struct CompletedShape {
  CompletionMethod method = CompletionMethod::Observed;
  /// The observed points first (columns 0 .. num_observed − 1), then the inferred ones; unit outward
  /// normals; camera frame, metres.
  Eigen::Matrix3Xd points_C, normals_C;
  Eigen::Index num_observed = 0;
  /// The symmetry plane n·p + d = 0 (camera frame; n in the support plane, pointing to the inferred side).
  Eigen::Vector3d plane_normal_C = Eigen::Vector3d::UnitX();
  double plane_d = 0.0;
  /// Revolved: a point on the axis and its direction (the support plane's normal), camera frame; the RMS of
  /// the points' distance to the axis about each height band's mean, m; the arc they span, radians.
  Eigen::Vector3d axis_point_C = Eigen::Vector3d::Zero(), axis_direction_C = Eigen::Vector3d::UnitZ();
  double radial_rms = 0.0, arc = 0.0;
  /// The box fitted to the points (used when method is Box).
  BoxFit box;
  /// Share of the scored inferred points the sensor contradicts (it saw through them), in [0, 1].
  double contradicted_share = 0.0;
  /// Planes scored.
  int planes_tried = 0;
  double time_s = 0.0;

  bool observed(Eigen::Index column) const { return column < num_observed; }
  Eigen::Index numInferred() const { return points_C.cols() - num_observed; }
};

/// Completes `cluster` (a segmentation cluster: points and outward normals in C) standing on `table` in
/// `frame` (the organized frame it came from; its intrinsics, else the Kinect v1's for a 640 × 480 frame):
/// mirrored, or revolved or a box where a body of revolution or a box explains it better
/// (ShapeCompletionOptions). Throws
/// InvalidArgument for an empty cluster or bad options.
CompletedShape completeByMirroring(const Cluster& cluster, const TablePlane& table, const Frame& frame,
                                   const ShapeCompletionOptions& options = {});

/// {"method", "observed_points", "inferred_points", "plane": {"normal", "d"}, "axis" (revolved: {"point",
/// "direction"}, else null), "revolution_fit": {"radial_rms_m", "arc_rad"}, "box_fit" ({"axes",
/// "bottom_center", "size_m", "rms_m", "top_coverage"} when fitted, else null), "contradicted_share",
/// "planes_tried", "time_s"}; camera frame.
Json toJson(const CompletedShape& shape);

}  // namespace tipgrasp::perception

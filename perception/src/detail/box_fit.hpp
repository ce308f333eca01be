#pragma once
// The box primitive of shape completion: a box standing on the support plane fitted to a cluster seen from
// one side, and samples of the faces the sensor did not see; internal to perception.

#include <Eigen/Core>

#include "tipgrasp/perception/shape_completion.hpp"

namespace tipgrasp::perception::detail {

/// Fits a box standing on `table` to `points` (unit outward normals `normals`, camera frame): the edge
/// directions from the side faces' normals (their angle modulo a quarter turn), else the least-area
/// footprint; the extents from the points' 0.5% to 99.5% range along them, the height from the table to the
/// points' 99.5% height. Not valid for fewer than 20 points.
BoxFit fitBox(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& normals, const TablePlane& table);

/// Samples of the box's faces (the bottom excepted) on a grid `spacing` m apart, with their outward
/// normals, that lie farther than `clearance` m from every point of `observed` (camera frame): the box's
/// surface the cluster does not already show. Appends to `points` and `normals` (3 × N each).
void sampleUnseenBoxSurface(const BoxFit& box, double spacing, const Eigen::Matrix3Xd& observed,
                            double clearance, Eigen::Matrix3Xd& points, Eigen::Matrix3Xd& normals);

}  // namespace tipgrasp::perception::detail

#pragma once
// The free space an organized frame shows: per pixel, the depth of its return along the pixel's ray (NaN
// where none); internal to perception. Shape completion scores inferred points against it, recognition the
// model surface a claim puts in the scene.

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "tipgrasp/perception/camera.hpp"

namespace tipgrasp::perception::detail {

/// The frame's intrinsics: its own when they match its size, a Kinect v1's for a 640 × 480 frame without
/// any, none for an unorganized cloud.
inline std::optional<CameraIntrinsics> intrinsicsOf(const Frame& frame) {
  if (!frame.organized()) return std::nullopt;
  if (frame.intrinsics && frame.intrinsics->width == frame.width && frame.intrinsics->height == frame.height)
    return frame.intrinsics;
  const CameraIntrinsics kinect = CameraIntrinsics::kinectV1();
  if (frame.width == kinect.width && frame.height == kinect.height) return kinect;
  return std::nullopt;
}

class FreeSpace {
 public:
  /// `frame` must outlive this and be organized with `k`'s size.
  FreeSpace(const Frame& frame, const CameraIntrinsics& k) : frame_(frame), k_(k) {}

  /// Whether the sensor contradicts an inferred surface point at p (camera frame, m): it saw more than
  /// `tolerance` m beyond p along p's pixel ray (that space is free), p is outside its view (an unseen side
  /// is inferred only where the sensor could not have seen it), or p's pixel and every pixel within 3 of it
  /// have no return (a hole that wide is space beyond the sensor's range). A pixel without a return next to
  /// ones with a return says nothing: the Kinect drops the pixels at depth edges, where an object's far
  /// silhouette is.
  bool contradicts(const Eigen::Vector3d& p, double tolerance) const {
    int u = 0, v = 0;
    if (!project(p, u, v)) return true;
    const float z = depth(u, v);
    if (std::isfinite(z)) return z > p.z() + tolerance;
    constexpr int kHole = 3;
    for (int dv = -kHole; dv <= kHole; ++dv)
      for (int du = -kHole; du <= kHole; ++du)
        if (inside(u + du, v + dv) && std::isfinite(depth(u + du, v + dv))) return false;
    return true;
  }

  /// Whether the sensor saw through a claimed surface point at p (camera frame, m): p is in view and the
  /// pixel's return and those of every pixel within `radius_px` of it lie more than `tolerance` m beyond
  /// p. Pixels without a return, and out of view, say nothing (a claim's unseen parts are not evidence);
  /// the neighbourhood forgives a pose a few millimetres off at the silhouette, where depth jumps.
  bool seenThrough(const Eigen::Vector3d& p, double tolerance, int radius_px) const {
    int u = 0, v = 0;
    if (!project(p, u, v)) return false;
    const double limit = p.z() + tolerance;
    bool any = false;
    for (int dv = -radius_px; dv <= radius_px; ++dv)
      for (int du = -radius_px; du <= radius_px; ++du) {
        if (!inside(u + du, v + dv)) continue;
        const float z = depth(u + du, v + dv);
        if (!std::isfinite(z)) continue;
        if (z <= limit) return false;
        any = true;
      }
    return any;
  }

  /// Whether p (camera frame) projects into the image.
  bool inView(const Eigen::Vector3d& p) const {
    int u = 0, v = 0;
    return project(p, u, v);
  }

 private:
  bool project(const Eigen::Vector3d& p, int& u, int& v) const {
    if (!(p.z() > 0.0)) return false;
    u = static_cast<int>(std::lround(k_.fx * p.x() / p.z() + k_.cx));
    v = static_cast<int>(std::lround(k_.fy * p.y() / p.z() + k_.cy));
    return inside(u, v);
  }
  bool inside(int u, int v) const { return u >= 0 && v >= 0 && u < frame_.width && v < frame_.height; }
  float depth(int u, int v) const {
    return frame_.points_C(2, static_cast<Eigen::Index>(v) * frame_.width + u);
  }
  const Frame& frame_;
  CameraIntrinsics k_;
};

}  // namespace tipgrasp::perception::detail

#include "tipgrasp/perception/camera.hpp"

#include <cmath>
#include <limits>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {

void CameraIntrinsics::validate(const std::string& where) const {
  auto bad = [](double x) { return !(x > 0) || !std::isfinite(x); };
  if (width <= 0 || height <= 0 || bad(fx) || bad(fy) || !std::isfinite(cx) || !std::isfinite(cy))
    throw InvalidArgument(describeMismatch(
        where, "intrinsics with positive width, height, fx, fy and finite cx, cy", toJson().dump()));
}

Json CameraIntrinsics::toJson() const {
  return Json{{"width", width}, {"height", height}, {"fx", fx}, {"fy", fy}, {"cx", cx}, {"cy", cy}};
}

CameraIntrinsics CameraIntrinsics::fromJson(const Json& j, const std::string& where) {
  const std::string expected = "{\"width\", \"height\", \"fx\", \"fy\", \"cx\", \"cy\"} (pixels)";
  if (!j.is_object()) throw InvalidArgument(describeMismatch(where, expected, j.dump()));
  for (const char* key : {"width", "height", "fx", "fy", "cx", "cy"})
    if (!j.contains(key) || !j[key].is_number())
      throw InvalidArgument(describeMismatch(where + "." + key, "a number (" + expected + ")", j.dump()));
  CameraIntrinsics k;
  k.width = j["width"].get<int>();
  k.height = j["height"].get<int>();
  k.fx = j["fx"].get<double>();
  k.fy = j["fy"].get<double>();
  k.cx = j["cx"].get<double>();
  k.cy = j["cy"].get<double>();
  k.validate(where);
  return k;
}

std::size_t Frame::numValid() const {
  std::size_t n = 0;
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) n += points_C.col(i).allFinite() ? 1 : 0;
  return n;
}

Frame depthToFrame(const std::vector<std::uint16_t>& depth_mm, const CameraIntrinsics& k,
                   const std::vector<std::uint8_t>& rgb) {
  k.validate("depthToFrame");
  const std::size_t n = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  if (depth_mm.size() != n)
    throw InvalidArgument(describeMismatch(
        "depthToFrame",
        std::to_string(k.width) + "x" + std::to_string(k.height) + " depth pixels (the intrinsics' size)",
        std::to_string(depth_mm.size())));
  if (!rgb.empty() && rgb.size() != 3 * n)
    throw InvalidArgument(describeMismatch(
        "depthToFrame", std::to_string(3 * n) + " colour bytes (3 per pixel)", std::to_string(rgb.size())));
  Frame f;
  f.width = k.width;
  f.height = k.height;
  f.intrinsics = k;
  f.rgb = rgb;
  f.points_C.resize(3, static_cast<Eigen::Index>(n));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      const auto col = static_cast<Eigen::Index>(i);
      if (depth_mm[i] == 0) {
        f.points_C.col(col).setConstant(nan);
        continue;
      }
      const double z = 0.001 * depth_mm[i];
      f.points_C(0, col) = static_cast<float>((u - k.cx) * z / k.fx);
      f.points_C(1, col) = static_cast<float>((v - k.cy) * z / k.fy);
      f.points_C(2, col) = static_cast<float>(z);
    }
  return f;
}

}  // namespace tipgrasp::perception

#include "tipgrasp/perception/rgbd_io.hpp"

#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

cv::Mat readImage(const std::filesystem::path& file, int flags, const std::string& expected) {
  if (!std::filesystem::is_regular_file(file))
    throw FileError(describeMismatch(file.string(), expected, "no such file"));
  cv::Mat m;
  try {
    m = cv::imread(file.string(), flags);
  } catch (const cv::Exception& e) {
    throw FileError(
        describeMismatch(file.string(), expected, std::string("an unreadable image: ") + e.what()));
  }
  if (m.empty()) throw FileError(describeMismatch(file.string(), expected, "an unreadable or empty image"));
  return m;
}

void writeImage(const std::filesystem::path& file, const cv::Mat& m) {
  bool ok = false;
  try {
    ok = cv::imwrite(file.string(), m);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok)
    throw FileError(describeMismatch(file.string(), "a writable image file", "OpenCV could not write it"));
}

template <typename T>
void checkImage(const Image<T>& im, int channels, const std::string& where) {
  if (im.width <= 0 || im.height <= 0 || im.channels != channels ||
      im.data.size() != static_cast<std::size_t>(im.width) * im.height * channels)
    throw InvalidArgument(
        describeMismatch(where, std::to_string(channels) + "-channel image data of width x height",
                         std::to_string(im.data.size()) + " values for " + std::to_string(im.width) + "x" +
                             std::to_string(im.height) + "x" + std::to_string(im.channels)));
}

}  // namespace

DepthImage readDepthPng(const std::filesystem::path& file) {
  const std::string expected = "a 16-bit single-channel depth PNG in millimetres";
  const cv::Mat m = readImage(file, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR, expected);
  if (m.type() != CV_16UC1)
    throw FileError(describeMismatch(file.string(), expected,
                                     std::to_string(m.channels()) + " channel(s) of " +
                                         (m.depth() == CV_8U ? "8-bit" : "other") + " values"));
  DepthImage d;
  d.width = m.cols;
  d.height = m.rows;
  d.data.resize(static_cast<std::size_t>(m.total()));
  for (int r = 0; r < m.rows; ++r)
    std::memcpy(d.data.data() + static_cast<std::size_t>(r) * m.cols, m.ptr<std::uint16_t>(r),
                m.cols * sizeof(std::uint16_t));
  return d;
}

void writeDepthPng(const std::filesystem::path& file, const DepthImage& depth) {
  checkImage(depth, 1, "writeDepthPng " + file.string());
  cv::Mat m(depth.height, depth.width, CV_16UC1, const_cast<std::uint16_t*>(depth.data.data()));
  writeImage(file, m);
}

ColorImage readColorImage(const std::filesystem::path& file) {
  const cv::Mat bgr = readImage(file, cv::IMREAD_COLOR, "a colour image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ColorImage c;
  c.width = rgb.cols;
  c.height = rgb.rows;
  c.channels = 3;
  c.data.resize(static_cast<std::size_t>(rgb.total()) * 3);
  for (int r = 0; r < rgb.rows; ++r)
    std::memcpy(c.data.data() + static_cast<std::size_t>(r) * rgb.cols * 3, rgb.ptr(r), rgb.cols * 3);
  return c;
}

void writeColorPng(const std::filesystem::path& file, const ColorImage& color) {
  checkImage(color, 3, "writeColorPng " + file.string());
  cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<std::uint8_t*>(color.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeImage(file, bgr);
}

LabelImage readLabelPng(const std::filesystem::path& file) {
  const std::string expected = "an 8-bit single-channel label PNG";
  const cv::Mat m = readImage(file, cv::IMREAD_UNCHANGED, expected);
  if (m.type() != CV_8UC1) throw FileError(describeMismatch(file.string(), expected, "another pixel type"));
  LabelImage l;
  l.width = m.cols;
  l.height = m.rows;
  l.data.resize(static_cast<std::size_t>(m.total()));
  for (int r = 0; r < m.rows; ++r)
    std::memcpy(l.data.data() + static_cast<std::size_t>(r) * m.cols, m.ptr(r), m.cols);
  return l;
}

void writeLabelPng(const std::filesystem::path& file, const LabelImage& labels) {
  checkImage(labels, 1, "writeLabelPng " + file.string());
  cv::Mat m(labels.height, labels.width, CV_8UC1, const_cast<std::uint8_t*>(labels.data.data()));
  writeImage(file, m);
}

Frame readRgbdFrame(const std::filesystem::path& depth_png, const std::filesystem::path& color_file,
                    const CameraIntrinsics& intrinsics) {
  const DepthImage d = readDepthPng(depth_png);
  if (d.width != intrinsics.width || d.height != intrinsics.height)
    throw FileError(describeMismatch(depth_png.string(),
                                     "a " + std::to_string(intrinsics.width) + "x" +
                                         std::to_string(intrinsics.height) +
                                         " depth image (the intrinsics' size)",
                                     std::to_string(d.width) + "x" + std::to_string(d.height)));
  std::vector<std::uint8_t> rgb;
  if (!color_file.empty()) {
    const ColorImage c = readColorImage(color_file);
    if (c.width != d.width || c.height != d.height)
      throw FileError(describeMismatch(color_file.string(),
                                       "a colour image the size of its depth image (" +
                                           std::to_string(d.width) + "x" + std::to_string(d.height) + ")",
                                       std::to_string(c.width) + "x" + std::to_string(c.height)));
    rgb = c.data;
  }
  Frame f = depthToFrame(d.data, intrinsics, rgb);
  f.origin = depth_png.string();
  return f;
}

}  // namespace tipgrasp::perception

#pragma once
/// RGB-D images through OpenCV: 16-bit depth PNGs in millimetres (0 = no return, as Kinect drivers and the
/// TUM/Freiburg datasets write them), colour PNG/JPEG, 8-bit label PNGs.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "tipgrasp/perception/camera.hpp"

namespace tipgrasp::perception {

/// A row-major image of `channels` values per pixel.
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;
};
using DepthImage = Image<std::uint16_t>;  ///< millimetres, 0 = no return
using ColorImage = Image<std::uint8_t>;   ///< 3 channels, r g b
using LabelImage = Image<std::uint8_t>;   ///< 1 channel

/// Reads a 16-bit single-channel PNG. Throws FileError for a missing or unreadable file, or one that is not
/// 16-bit single-channel (an 8-bit depth image has lost its millimetres).
DepthImage readDepthPng(const std::filesystem::path& file);
void writeDepthPng(const std::filesystem::path& file, const DepthImage& depth);
/// Reads a colour image (any format OpenCV reads) as r g b.
ColorImage readColorImage(const std::filesystem::path& file);
void writeColorPng(const std::filesystem::path& file, const ColorImage& color);
LabelImage readLabelPng(const std::filesystem::path& file);
void writeLabelPng(const std::filesystem::path& file, const LabelImage& labels);

/// An RGB-D frame: depth (required) and colour (optional, same size) back-projected with `intrinsics`.
/// Throws FileError / InvalidArgument when the sizes disagree with each other or with the intrinsics.
Frame readRgbdFrame(const std::filesystem::path& depth_png, const std::filesystem::path& color_file,
                    const CameraIntrinsics& intrinsics);

}  // namespace tipgrasp::perception

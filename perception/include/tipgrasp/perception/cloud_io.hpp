#pragma once
/// Point-cloud files (PCL's readers and writers): PCD (ASCII, binary, binary-compressed) and PLY, organized
/// or not, with NaN points kept in place as a Kinect writes them.

#include <filesystem>

#include "tipgrasp/perception/camera.hpp"

namespace tipgrasp::perception {

struct CloudFileOptions {
  /// Metres per file unit (0.001 for a cloud in millimetres).
  double unit_scale = 1.0;
  /// A cloud whose finite points span more than this (metres) is refused as having the wrong unit: a
  /// tabletop scene seen by a Kinect spans at most ~10 m.
  double max_plausible_extent = 20.0;
};

/// Reads a PCD or PLY cloud (x, y, z and, if present, rgb). Throws FileError for a missing, unreadable,
/// malformed or empty file, or one without x/y/z fields, and for an implausible extent (naming the unit fix).
/// A file whose points are all NaN reads as a frame with no valid points (not an error).
Frame readCloudFile(const std::filesystem::path& file, const CloudFileOptions& options = {});

/// Writes a frame as binary PCD (organized if the frame is), with rgb if it has colours.
void writePcd(const std::filesystem::path& file, const Frame& frame);

}  // namespace tipgrasp::perception

#pragma once
/// A user's own objects for one run (`--model NAME=PATH[:unit]`), added to the recognition library without
/// editing the catalog: a mesh (PLY, STL, OBJ; a face-less PLY with normals) or a point-cloud model such as a
/// PCD of a scanned object.

#include <filesystem>
#include <string>

#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::perception {

struct UserModel {
  std::string name;
  std::filesystem::path file;
  /// Metres per file unit.
  double unit_scale = 1.0;
};

/// Parses "NAME=PATH[:UNIT]" (UNIT m, cm or mm; default m). Throws InvalidArgument naming the expected form
/// and what came (no '=', an empty name or path, an unknown unit).
UserModel parseUserModel(const std::string& text);

/// Loads the model. A .pcd file is a point-cloud model: NaN points dropped, normals estimated by PCA of each
/// point's 15 nearest neighbours and turned away from the cloud's centroid (right for a whole scan of a
/// convex-ish object; a concave one needs a mesh). Anything else loads as grasping::ObjectModel::fromFile.
/// `options.unit_scale` is replaced by the model's. Throws FileError for a missing or unreadable file or a
/// cloud with fewer than 50 valid points, ModelError as fromFile does (an implausible size names the unit
/// fix).
grasping::ObjectModel loadUserModel(const UserModel& model, grasping::ObjectModelOptions options = {});

}  // namespace tipgrasp::perception

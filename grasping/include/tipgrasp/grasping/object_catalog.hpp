#pragma once
/// The object catalog (`datasets/objects/catalog.json`): each entry names a mesh file and its unit, or a
/// generated shape with its everyday size, plus an optional scale, centre of mass and mass.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::grasping {

struct CatalogEntry {
  std::string name;
  /// Mesh file (absolute, resolved against the catalog's folder); empty for a generated shape.
  std::filesystem::path file;
  /// Metres per file unit.
  double unit_scale = 1.0;
  double extra_scale = 1.0;
  /// For generated shapes: {"type": "box"|"cylinder"|"frustum"|"sphere"|"prism", sizes in metres}.
  Json shape;
  std::optional<Eigen::Vector3d> com;
  /// "mass_kg": the real object's mass, kg, where it is known (ObjectModelOptions::mass).
  std::optional<double> mass;
  /// "rest": "flat" (lies on its largest face) or "upright" (the default; ObjectModelOptions::rests_flat).
  bool rests_flat = false;
  std::string source;
};

/// "m" -> 1, "mm" -> 0.001, "cm" -> 0.01. Throws InvalidArgument naming the accepted units.
double unitScale(const std::string& unit);

class ObjectCatalog {
 public:
  /// Throws FileError for a missing or malformed catalog, ModelError for an inconsistent entry.
  static ObjectCatalog load(const std::filesystem::path& catalog_json);

  const std::vector<CatalogEntry>& entries() const { return entries_; }
  /// Throws InvalidArgument listing the catalog's names when `name` is not among them.
  const CatalogEntry& find(const std::string& name) const;
  bool contains(const std::string& name) const;
  /// Builds the named object (mesh loaded or shape generated), with `options` for sampling; the entry's unit,
  /// scale and com override those fields of `options`.
  ObjectModel loadObject(const std::string& name, ObjectModelOptions options = {}) const;

 private:
  std::vector<CatalogEntry> entries_;
};

}  // namespace tipgrasp::grasping

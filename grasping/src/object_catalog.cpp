#include "tipgrasp/grasping/object_catalog.hpp"

#include <fstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"

namespace tipgrasp::grasping {

double unitScale(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  throw InvalidArgument(describeMismatch("unit", "one of m, cm, mm", "'" + unit + "'"));
}

ObjectCatalog ObjectCatalog::load(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw FileError(describeMismatch(path.string(), "a readable object catalog (JSON)", "no such file"));
  Json j;
  try {
    j = Json::parse(in);
  } catch (const std::exception& e) {
    throw FileError(describeMismatch(path.string(), "valid JSON", std::string("a parse error: ") + e.what()));
  }
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_array())
    throw FileError(describeMismatch(path.string(), "{\"objects\": [...]}", "another document"));
  ObjectCatalog cat;
  for (const auto& e : j["objects"]) {
    const std::string where = path.string() + " entry " + std::to_string(cat.entries_.size());
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
      throw ModelError(describeMismatch(where, "an object with a \"name\"", e.dump()));
    CatalogEntry c;
    c.name = e["name"].get<std::string>();
    if (e.contains("file")) {
      c.file = path.parent_path() / e["file"].get<std::string>();
      if (!e.contains("unit"))
        throw ModelError(
            describeMismatch(where + " ('" + c.name + "')", "a \"unit\" for its mesh file", "none"));
      c.unit_scale = unitScale(e["unit"].get<std::string>());
    } else if (e.contains("shape")) {
      c.shape = e["shape"];
    } else {
      throw ModelError(
          describeMismatch(where + " ('" + c.name + "')", "a \"file\" or a \"shape\"", "neither"));
    }
    c.extra_scale = e.value("scale", 1.0);
    if (e.contains("com")) c.com = vector3FromJson(e["com"], where + ".com");
    if (e.contains("mass_kg")) {
      if (!e["mass_kg"].is_number() || !(e["mass_kg"].get<double>() > 0.0))
        throw ModelError(
            describeMismatch(where + " ('" + c.name + "').mass_kg", "a mass in kg > 0", e["mass_kg"].dump()));
      c.mass = e["mass_kg"].get<double>();
    }
    const std::string rest = e.value("rest", "upright");
    if (rest != "upright" && rest != "flat")
      throw ModelError(describeMismatch(where + " ('" + c.name + "').rest", "\"upright\" or \"flat\"",
                                        "\"" + rest + "\""));
    c.rests_flat = rest == "flat";
    c.source = e.value("source", "");
    cat.entries_.push_back(std::move(c));
  }
  return cat;
}

bool ObjectCatalog::contains(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.name == name) return true;
  return false;
}

const CatalogEntry& ObjectCatalog::find(const std::string& name) const {
  std::string names;
  for (const auto& e : entries_) {
    if (e.name == name) return e;
    names += (names.empty() ? "" : ", ") + e.name;
  }
  throw InvalidArgument(
      describeMismatch("object", "a catalog name (" + names + ") or a mesh file", "'" + name + "'"));
}

ObjectModel ObjectCatalog::loadObject(const std::string& name, ObjectModelOptions options) const {
  const CatalogEntry& e = find(name);
  options.unit_scale = e.unit_scale;
  options.extra_scale = e.extra_scale;
  if (e.com) options.com = e.com;
  if (e.mass) options.mass = e.mass;
  options.rests_flat = e.rests_flat;
  if (!e.file.empty()) return ObjectModel::fromFile(e.name, e.file, options);
  const std::string where = "catalog shape of '" + e.name + "'";
  const std::string type = e.shape.value("type", "");
  auto num = [&](const char* key) {
    if (!e.shape.contains(key) || !e.shape[key].is_number())
      throw ModelError(
          describeMismatch(where, std::string("a number \"") + key + "\" (metres)", e.shape.dump()));
    return e.shape[key].get<double>();
  };
  TriangleMesh mesh;
  if (type == "box") {
    mesh = makeBox(vector3FromJson(e.shape.value("size", Json()), where + ".size"));
  } else if (type == "cylinder") {
    mesh = makeFrustum(num("radius"), num("radius"), num("height"));
  } else if (type == "frustum") {
    mesh = makeFrustum(num("radius_bottom"), num("radius_top"), num("height"));
  } else if (type == "sphere") {
    mesh = makeSphere(num("radius"));
  } else if (type == "prism") {
    mesh = makeTriangularPrism(num("side"), num("length"));
  } else {
    throw ModelError(
        describeMismatch(where, "a type of box, cylinder, frustum, sphere or prism", "'" + type + "'"));
  }
  return ObjectModel::fromMesh(e.name, std::move(mesh), options);
}

}  // namespace tipgrasp::grasping

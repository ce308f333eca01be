#pragma once
/// The perception pipeline on one frame: segmentation, recognition of library objects with their pose, and
/// the scene map; with its JSON report (the `tipgrasp perceive` format).

#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/perception/object_recognition.hpp"
#include "tipgrasp/perception/scene_map.hpp"
#include "tipgrasp/perception/segmentation.hpp"

namespace tipgrasp::perception {

struct PerceptionOptions {
  SegmentationOptions segmentation;
  SceneMapOptions scene_map;
  /// Build the scene map (needed to plan with scene collisions).
  bool build_scene_map = true;
};

struct PerceivedObject {
  /// Index into segmentation.clusters.
  std::size_t cluster = 0;
  Recognition recognition;
};

struct PerceptionResult {
  SegmentationResult segmentation;
  std::vector<PerceivedObject> objects;
  std::optional<SceneMap> scene_map;
  /// Seconds per stage: the segmentation's stages, then "recognition" (all clusters), "scene_map", "total".
  std::vector<std::pair<std::string, double>> stage_seconds;
};

/// Runs the pipeline. `library` may be null (every cluster is then "unknown"). Bad data never throws: the
/// result then has no objects and the segmentation's status and reason say why.
PerceptionResult perceive(const Frame& frame, const ObjectLibrary* library,
                          const PerceptionOptions& options = {});

/// {"status", "reason", "objects": [{"id", "X_CO", "fitness", "points", ...}], "table": {"normal", "d"} or
/// null, "time_s": {...}}: X_CO maps model file coordinates (metres) into the camera frame.
Json toJson(const PerceptionResult& result);

}  // namespace tipgrasp::perception

#include "tipgrasp/perception/perceive.hpp"

#include <chrono>

namespace tipgrasp::perception {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

PerceptionResult perceive(const Frame& frame, const ObjectLibrary* library,
                          const PerceptionOptions& options) {
  const auto start = Clock::now();
  PerceptionResult r;
  r.segmentation = segmentTabletop(frame, options.segmentation);
  r.stage_seconds = r.segmentation.stage_seconds;
  auto t0 = Clock::now();
  for (std::size_t k = 0; k < r.segmentation.clusters.size(); ++k) {
    PerceivedObject o;
    o.cluster = k;
    if (library && library->size() > 0)
      o.recognition = recognize(r.segmentation.clusters[k], *library, r.segmentation.table, &frame);
    r.objects.push_back(o);
  }
  r.stage_seconds.emplace_back("recognition", since(t0));
  if (options.build_scene_map && r.segmentation.status == SegmentationStatus::Ok) {
    t0 = Clock::now();
    r.scene_map.emplace(r.segmentation, options.scene_map);
    r.stage_seconds.emplace_back("scene_map", since(t0));
  }
  r.stage_seconds.emplace_back("total", since(start));
  return r;
}

Json toJson(const PerceptionResult& r) {
  Json objects = Json::array();
  for (const auto& o : r.objects) {
    const auto& rec = o.recognition;
    const auto& c = r.segmentation.clusters[o.cluster];
    const Eigen::Vector3d centroid = c.points_C.rowwise().mean();
    objects.push_back(Json{{"id", rec.id},
                           {"X_CO", tipgrasp::toJson(rec.X_CO)},
                           {"fitness", rec.fitness},
                           {"coverage", rec.coverage},
                           {"seen_through", rec.seen_through},
                           {"rmse_m", rec.rmse},
                           {"points", c.points_C.cols()},
                           {"pixels", c.pixels.size()},
                           {"centroid_C", tipgrasp::toJson(centroid)},
                           {"best_candidate", rec.best_candidate},
                           {"best_fitness", rec.fitness},
                           {"candidates_tried", rec.candidates_tried},
                           {"recognition_time_s", rec.time_s}});
  }
  Json table = nullptr;
  if (r.segmentation.table)
    table = Json{{"normal", tipgrasp::toJson(r.segmentation.table->normal)}, {"d", r.segmentation.table->d}};
  Json times = Json::object();
  for (const auto& [name, s] : r.stage_seconds) times[name] = s;
  Json out{{"status", toString(r.segmentation.status)},
           {"reason", r.segmentation.reason},
           {"frame", "camera (optical: x right, y down, z forward), metres"},
           {"objects", objects},
           {"table", table},
           {"points",
            {{"input", r.segmentation.input_points},
             {"valid", r.segmentation.valid_points},
             {"downsampled", r.segmentation.downsampled_points},
             {"flying", r.segmentation.flying_points},
             {"outside_workspace", r.segmentation.outside_workspace_points},
             {"table", r.segmentation.table_points_C.cols()}}},
           {"scene_map", r.scene_map ? Json{{"occupied_voxels", r.scene_map->occupiedVoxels()},
                                            {"resolution_m", r.scene_map->resolution()}}
                                     : Json(nullptr)},
           {"time_s", times}};
  return out;
}

}  // namespace tipgrasp::perception

// Perception figures (issue #5) on 640x480 simulated Kinect v1 frames of seeded tabletop scenes: time per
// segmentation stage, the library's build, recognition + pose per object, the scene map, the renderer; and
// the pose-error distribution (ADD-S against the ground truth) over SCENES seeded scenes (env, default 12).
// Run: build/release/bench/bench_perception [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/perceive.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

const std::vector<std::string> kLibrary = {"rivella", "box",     "jug",     "ball",
                                           "glue",    "crayola", "cheezit", "toblerone"};

struct Setup {
  grasping::ObjectCatalog catalog =
      grasping::ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
  ObjectLibrary library = ObjectLibrary::build(catalog, kLibrary);
};
Setup& setup() {
  static Setup s;
  return s;
}

struct Scene {
  SimulatedScene scene;
  Pose X_WC;
  Frame frame;
};

// Scene i: 3-4 library objects, a camera azimuth that turns with i.
Scene makeScene(std::size_t i) {
  Rng rng(1000 + i);
  std::vector<std::string> names = kLibrary;
  for (std::size_t k = names.size() - 1; k > 0; --k) std::swap(names[k], names[rng.uniformIndex(k + 1)]);
  names.resize(3 + i % 2);
  Scene s;
  s.scene = makeTabletopScene(setup().catalog, names, {}, rng);
  s.X_WC = lookAtCamera(Eigen::Vector3d(0, 0, 0.05), 0.9, 0.75, -2.4 + 0.3 * static_cast<double>(i % 6));
  const auto r = renderKinect(s.scene, CameraIntrinsics{}, s.X_WC, {}, rng);
  s.frame = depthToFrame(r.depth.data, CameraIntrinsics{}, r.color.data);
  return s;
}

// The recognition library of the eight objects: meshes read, sampled, voxelized, kd-trees and rest poses.
void BM_LibraryBuild(benchmark::State& state) {
  const auto& catalog = setup().catalog;
  for (auto _ : state) benchmark::DoNotOptimize(ObjectLibrary::build(catalog, kLibrary));
}
BENCHMARK(BM_LibraryBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RenderKinect(benchmark::State& state) {
  const auto s = makeScene(0);
  Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(renderKinect(s.scene, CameraIntrinsics{}, s.X_WC, {}, rng));
}
BENCHMARK(BM_RenderKinect)->Unit(benchmark::kMillisecond);

void BM_Segmentation(benchmark::State& state) {
  const auto s = makeScene(static_cast<std::size_t>(state.range(0)));
  std::map<std::string, double> stage;
  int n = 0;
  for (auto _ : state) {
    const auto r = segmentTabletop(s.frame);
    for (const auto& [name, t] : r.stage_seconds) stage[name] += t;
    ++n;
  }
  for (const auto& [name, t] : stage) state.counters[name + "_ms"] = 1e3 * t / n;
}
BENCHMARK(BM_Segmentation)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_RecognitionPerObject(benchmark::State& state) {
  const auto s = makeScene(static_cast<std::size_t>(state.range(0)));
  const auto seg = segmentTabletop(s.frame);
  double total = 0;
  int n = 0;
  for (auto _ : state)
    for (const auto& c : seg.clusters) {
      const auto r = recognize(c, setup().library, seg.table, &s.frame);
      total += r.time_s;
      ++n;
    }
  state.counters["ms_per_object"] = 1e3 * total / std::max(n, 1);
  state.counters["clusters"] = static_cast<double>(seg.clusters.size());
}
BENCHMARK(BM_RecognitionPerObject)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_SceneMap(benchmark::State& state) {
  const auto s = makeScene(0);
  const auto seg = segmentTabletop(s.frame);
  for (auto _ : state) benchmark::DoNotOptimize(SceneMap(seg));
}
BENCHMARK(BM_SceneMap)->Unit(benchmark::kMillisecond);

// Recognition and ADD-S over seeded scenes: the share of objects identified, the share posed within 1 cm
// ADD-S, and the ADD-S quantiles (cm) of the identified ones; the time per object.
void BM_PoseErrorDistribution(benchmark::State& state) {
  const char* env = std::getenv("SCENES");
  const std::size_t scenes = env ? static_cast<std::size_t>(std::atoi(env)) : 12;
  for (auto _ : state) {
    std::vector<double> adds;
    int objects = 0, identified = 0;
    double time = 0;
    for (std::size_t i = 0; i < scenes; ++i) {
      const auto s = makeScene(i);
      PerceptionOptions po;
      po.build_scene_map = false;
      const auto r = perceive(s.frame, &setup().library, po);
      const Pose X_CW = s.X_WC.inverse();
      for (const auto& truth : s.scene.objects) {
        ++objects;
        const Eigen::Vector3d c_true = X_CW * (truth.X_WO * truth.mesh->vertices.rowwise().mean());
        const PerceivedObject* nearest = nullptr;
        // A cluster within half the object's size of its true centre (a tall box seen in part has its
        // visible centroid well off the middle).
        const Eigen::Vector3d size =
            truth.mesh->vertices.rowwise().maxCoeff() - truth.mesh->vertices.rowwise().minCoeff();
        double best = std::max(0.05, 0.5 * size.norm());
        for (const auto& o : r.objects) {
          const double d = (r.segmentation.clusters[o.cluster].points_C.rowwise().mean() - c_true).norm();
          if (d < best) {
            best = d;
            nearest = &o;
          }
        }
        if (!nearest || nearest->recognition.id != truth.id) {
          std::fprintf(stderr, "scene %zu: %s %s\n", i, truth.id.c_str(),
                       nearest ? ("recognized as " + nearest->recognition.id + " (best candidate " +
                                  nearest->recognition.best_candidate + ", fitness " +
                                  std::to_string(nearest->recognition.fitness) + ", seen through " +
                                  std::to_string(nearest->recognition.seen_through) + "; at the true pose " +
                                  std::to_string(seenThroughShare(s.frame, setup().library.model(truth.id),
                                                                  X_CW * truth.X_WO)) +
                                  ")")
                                     .c_str()
                               : "not segmented (no cluster near its centre)");
          continue;
        }
        ++identified;
        time += nearest->recognition.time_s;
        const auto& pts = setup().library.model(truth.id).surfacePoints();
        adds.push_back(100 * addS(pts.leftCols(std::min<Eigen::Index>(4000, pts.cols())), X_CW * truth.X_WO,
                                  nearest->recognition.X_CO));
      }
    }
    std::sort(adds.begin(), adds.end());
    auto q = [&](double p) {
      return adds.empty() ? 0.0 : adds[static_cast<std::size_t>(p * (adds.size() - 1))];
    };
    state.counters["objects"] = objects;
    state.counters["identified_share"] = static_cast<double>(identified) / objects;
    state.counters["within_1cm_share"] =
        static_cast<double>(std::count_if(adds.begin(), adds.end(), [](double a) { return a < 1.0; })) /
        objects;
    state.counters["adds_cm_median"] = q(0.5);
    state.counters["adds_cm_p90"] = q(0.9);
    state.counters["adds_cm_max"] = adds.empty() ? 0.0 : adds.back();
    state.counters["ms_per_identified_object"] = identified ? 1e3 * time / identified : 0.0;
  }
}
BENCHMARK(BM_PoseErrorDistribution)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

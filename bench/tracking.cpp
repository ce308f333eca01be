// Camera rate (issue 29): seeded simulated recordings of four library objects, one sliding and turning on the
// table, 30 frames at 30 Hz from a still camera; perceived frame by frame with the tracker (`perceive
// --track`) and, for the ratio, by detection on every frame (`perceive`). Prints per recording the tracker's
// modes, its median and largest time per tracked frame, the time to read a frame, the detection's time per
// frame, and the worst ADD-S over the objects of any frame (tracked and detected).
//
// usage: tracking [RECORDINGS=3] [FRAMES=30] [--no-detection-baseline]
// (env KEEP_RECORDINGS: leave the recordings in $TMPDIR/tipgrasp_tracking_bench/<k>)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"

using namespace tipgrasp;

namespace {

// The worst ADD-S (cm) over the poses reported, and the poses within 1 cm ADD-S, over all frames.
std::pair<double, int> addSFigures(const Json& frames) {
  double worst = 0;
  int within = 0;
  for (const auto& f : frames) {
    within += f["ground_truth"]["poses_within_1cm_add_s"].get<int>();
    for (const auto& o : f["ground_truth"]["objects"])
      if (!o["add_s_cm"].is_null()) worst = std::max(worst, o["add_s_cm"].get<double>());
  }
  return {worst, within};
}

}  // namespace

int main(int argc, char** argv) {
  int recordings = 3, frames = 30;
  bool baseline = true;
  std::vector<int> numbers;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-detection-baseline")
      baseline = false;
    else
      numbers.push_back(std::atoi(argv[i]));
  }
  if (!numbers.empty()) recordings = numbers[0];
  if (numbers.size() > 1) frames = numbers[1];
  const auto catalog = grasping::ObjectCatalog::load(apps::catalogPath());
  const std::vector<std::vector<std::string>> sets = {{"cheezit", "rivella", "box", "crayola"},
                                                      {"box", "glue", "jug", "cheezit"},
                                                      {"rivella", "crayola", "toblerone", "glue"}};
  const auto library = apps::loadObjectLibrary({}, {});
  const auto dir = std::filesystem::temp_directory_path() / "tipgrasp_tracking_bench";
  std::vector<double> all_tracked;
  double detect_sum = 0;
  int detect_n = 0;
  for (int k = 0; k < recordings; ++k) {
    const auto& names = sets[static_cast<std::size_t>(k) % sets.size()];
    Rng rng(700 + static_cast<std::uint64_t>(k));
    const auto scene = perception::makeTabletopScene(catalog, names, {}, rng);
    perception::SimulatedRecordingOptions ro;
    ro.azimuths = {-1.57 + 0.3 * (k % 3 - 1)};
    ro.frames_per_view = frames;
    perception::ObjectMotion m;
    m.object = 0;
    m.velocity_W = Eigen::Vector3d(0.06, 0.03, 0);  // 2.2 mm per frame
    m.yaw_rate = 0.5;                               // rad/s
    ro.motions = {m};
    const auto rec_dir = dir / std::to_string(k);
    std::filesystem::remove_all(rec_dir);
    perception::writeSimulatedRecording(rec_dir, scene, ro, rng);
    apps::PerceiveOptions po;
    po.pipeline.build_scene_map = false;
    po.track = true;
    const Json tracked = apps::perceiveSource(rec_dir.string(), library, po);
    double read_ms = 0;
    for (const auto& f : tracked["frames"]) read_ms += 1000 * f["read_s"].get<double>();
    read_ms /= static_cast<double>(tracked["frames"].size());
    for (const auto& f : tracked["frames"])
      if (f["mode"] == "tracked") all_tracked.push_back(1000 * f["time_s"]["total"].get<double>());
    const auto& t = tracked["tracking"];
    const auto adds = addSFigures(tracked["frames"]);
    std::printf(
        "recording %d (%s moving; %s, %s, %s): %d frames, detected %d, tracked %d; tracked frame "
        "median %.1f ms, max %.1f ms; read %.1f ms/frame; first detection %.0f ms; poses within 1 cm ADD-S "
        "%d of %d, worst reported %.2f cm\n",
        k, names[0].c_str(), names[1].c_str(), names[2].c_str(), names[3].c_str(), t["frames"].get<int>(),
        t["detected"].get<int>(), t["tracked"].get<int>(),
        t["tracked_ms"].is_null() ? 0.0 : t["tracked_ms"]["median"].get<double>(),
        t["tracked_ms"].is_null() ? 0.0 : t["tracked_ms"]["max"].get<double>(), read_ms,
        t["detected_ms"]["max"].get<double>(), adds.second,
        t["frames"].get<int>() * static_cast<int>(names.size()), adds.first);
    for (const auto& f : tracked["frames"])
      if (f["mode"] == "detected" && f["frame_index"] != 0)
        std::printf("  frame %d detected: %s\n", f["frame_index"].get<int>(),
                    f["reason"].get<std::string>().c_str());
    if (baseline) {
      po.track = false;
      const Json detected = apps::perceiveSource(rec_dir.string(), library, po);
      double sum = 0;
      int correct = 0, present = 0;
      for (const auto& f : detected["frames"]) {
        sum += 1000 * f["time_s"]["total"].get<double>();
        correct += f["ground_truth"]["poses_within_1cm_add_s"].get<int>();
        present += f["ground_truth"]["objects_present"].get<int>();
      }
      detect_sum += sum;
      detect_n += static_cast<int>(detected["frames"].size());
      std::printf("  detection on every frame: mean %.0f ms/frame, ADD-S < 1 cm %d of %d\n",
                  sum / static_cast<double>(detected["frames"].size()), correct, present);
    }
  }
  std::sort(all_tracked.begin(), all_tracked.end());
  if (!all_tracked.empty())
    std::printf("all tracked frames: %zu, median %.1f ms, 95th percentile %.1f ms, max %.1f ms%s\n",
                all_tracked.size(), all_tracked[all_tracked.size() / 2],
                all_tracked[all_tracked.size() * 95 / 100], all_tracked.back(),
                detect_n ? (", detection per frame " +
                            std::to_string(static_cast<int>(detect_sum / detect_n)) + " ms (ratio " +
                            std::to_string(detect_sum / detect_n / all_tracked[all_tracked.size() / 2]) + ")")
                               .c_str()
                         : "");
  if (!std::getenv("KEEP_RECORDINGS")) std::filesystem::remove_all(dir);
  return 0;
}

// `tipgrasp perceive`: segment a tabletop frame, recognize library objects, build the scene map.
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::apps::commands {

Command addPerceive(CLI::App& app) {
  struct Args {
    std::string source, json_file, map_file, cloud_unit, cell;
    std::vector<std::string> library, models;
    std::size_t frame = 0;
    PerceiveOptions perceive;
  };
  auto a = std::make_shared<Args>();
  auto* perceive =
      app.add_subcommand("perceive",
                         "Segment a tabletop frame, recognize library objects and their pose, build the "
                         "scene OctoMap (JSON; camera frame, metres)");
  perceive->add_option("source", a->source, "A .pcd/.ply cloud, a recording folder, or a .bag file")
      ->required();
  perceive->add_option("--json", a->json_file, "Also write the result to this file");
  perceive->add_option("--objects", a->library, "Library objects to recognize (catalog names)")
      ->delimiter(',');
  perceive->add_option(
      "--model", a->models,
      "NAME=PATH[:UNIT]: also recognize this mesh (PLY, STL, OBJ) or point-cloud model (PCD) as NAME; "
      "UNIT m (default), cm or mm (repeatable)");
  auto* frame = perceive->add_option("--frame", a->frame, "Only this frame of a multi-frame source");
  perceive->add_option("--topic", a->perceive.topic, "ROS bag topic (default: the first PointCloud2 topic)");
  perceive->add_option("--map", a->map_file, "Write the scene OctoMap (.bt) of the first perceived frame");
  perceive->add_option("--unit", a->cloud_unit, "Unit of a .pcd/.ply cloud: m, cm or mm (default m)");
  perceive->add_option(
      "--cell", a->cell,
      "Cell file: keep only what stands over its table (the camera pose from the frames, else "
      "the cell's); default: clusters within 0.4 m of where the camera's axis meets the table");
  perceive->add_flag(
      "--track", a->perceive.track,
      "Track recognized objects from frame to frame (ICP from the last pose); detect only on the "
      "first frame and when a track is lost");
  perceive
      ->add_option("--redetect-every", a->perceive.tracking.redetect_every,
                   "With --track: also detect every N frames, to find objects that came into view (0: never)")
      ->check(CLI::NonNegativeNumber);
  return {perceive, [a, frame] {
            if (*frame) a->perceive.frame = a->frame;
            if (!a->cloud_unit.empty()) a->perceive.cloud_unit_scale = grasping::unitScale(a->cloud_unit);
            a->perceive.map_file = a->map_file;
            if (!a->cell.empty())
              a->perceive.pipeline.segmentation.workspace = cellWorkspace(kinematics::loadCell(a->cell));
            const auto library = loadObjectLibrary(a->library, {}, a->models);
            printAndWrite(formatJson(perceiveSource(a->source, library, a->perceive)), a->json_file);
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands

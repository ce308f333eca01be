// `tipgrasp simulate-scene`: catalog objects on a table seen by a simulated Kinect v1, as a recording.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "tipgrasp/apps/perception_commands.hpp"

namespace tipgrasp::apps::commands {

Command addSimulateScene(CLI::App& app) {
  struct Args {
    SimulateSceneOptions sim;
    bool no_noise = false;
  };
  auto a = std::make_shared<Args>();
  auto& s = a->sim;
  auto* simulate = app.add_subcommand("simulate-scene",
                                      "Render catalog objects standing on a table with a simulated Kinect v1 "
                                      "(noise model) and write a recording with ground truth");
  simulate->add_option("--objects", s.objects, "Objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  simulate->add_option("--seed", s.seed, "Seed of placement and sensor noise")->capture_default_str();
  simulate->add_option("--out", s.out_dir, "Recording folder to write")->capture_default_str();
  simulate->add_option("--azimuths", s.recording.azimuths, "Camera azimuths, radians (one frame each)")
      ->delimiter(',')
      ->capture_default_str();
  simulate->add_option("--distance", s.recording.distance, "Camera distance to the scene, metres")
      ->capture_default_str();
  simulate->add_option("--elevation", s.recording.elevation, "Camera elevation above the table, radians")
      ->capture_default_str();
  simulate->add_flag("--no-noise", a->no_noise, "Render exact depth (no Kinect noise)");
  return {simulate, [a] {
            if (a->no_noise) a->sim.recording.noise.enabled = false;
            std::cout << formatJson(simulateScene(a->sim)) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands

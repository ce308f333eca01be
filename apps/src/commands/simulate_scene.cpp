// `tipgrasp simulate-scene`: catalog objects on a table seen by a simulated Kinect v1, as a recording.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "cell_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps::commands {
namespace {

// "NAME=VX,VY,YAW_RATE" → the motion of the object NAME (its first place in `objects`).
perception::ObjectMotion parseObjectMotion(const std::string& text, const std::vector<std::string>& objects) {
  const auto bad = [&](const std::string& what) {
    return InvalidArgument(describeMismatch("simulate-scene --move",
                                            "NAME=VX,VY,YAW_RATE (m/s, m/s, rad/s) "
                                            "naming one of the --objects",
                                            "'" + text + "': " + what));
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  const std::string name = text.substr(0, eq);
  const auto it = std::find(objects.begin(), objects.end(), name);
  if (it == objects.end()) throw bad("'" + name + "' is not among the objects");
  std::vector<double> v;
  std::stringstream in(text.substr(eq + 1));
  for (std::string part; std::getline(in, part, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw bad("'" + part + "' is not a number");
    } catch (const std::logic_error&) {
      throw bad("'" + part + "' is not a number");
    }
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw bad(std::to_string(v.size()) + " numbers");
  perception::ObjectMotion m;
  m.object = static_cast<std::size_t>(it - objects.begin());
  m.velocity_W = Eigen::Vector3d(v[0], v[1], 0);
  m.yaw_rate = v[2];
  return m;
}

}  // namespace

Command addSimulateScene(CLI::App& app) {
  struct Args {
    SimulateSceneOptions sim;
    bool no_noise = false;
    std::vector<std::string> moves;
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
  simulate
      ->add_option("--frames-per-view", s.recording.frames_per_view,
                   "Frames per azimuth, 1/30 s apart (the camera stands still between them)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  simulate->add_option("--move", a->moves,
                       "NAME=VX,VY,YAW_RATE: the object slides at (VX, VY) m/s on the table and turns at "
                       "YAW_RATE rad/s while the recording runs (repeatable)");
  return {simulate, [a] {
            if (a->no_noise) a->sim.recording.noise.enabled = false;
            for (const auto& m : a->moves)
              a->sim.recording.motions.push_back(parseObjectMotion(m, a->sim.objects));
            std::cout << formatJson(simulateScene(a->sim)) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands

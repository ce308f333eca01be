#pragma once
/// The hand subcommands of the `tipgrasp` CLI as functions (so tests call them without a process).

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::apps {

/// The bundled data folder: $TIPGRASP_DATA_DIR if set, else the source tree's datasets/.
std::filesystem::path dataDirectory();

/// Resolves --hand: a path to a URDF file, or the name of a bundled hand (datasets/hands/<name>/<name>.urdf).
/// Throws FileError naming the bundled hands if neither exists.
std::filesystem::path resolveHandPath(const std::string& hand);

/// Loads a hand given as for resolveHandPath.
kinematics::HandModel loadHand(const std::string& hand);

/// Parses "v1,v2,...": finite decimal numbers separated by commas. Throws InvalidArgument naming the bad
/// item.
Eigen::VectorXd parseNumberList(const std::string& text, const std::string& what);

/// `tipgrasp fk`: fingertips (point, outward pad normal) in the hand's root frame, metres, and
/// self-collision. q is checked against the joint limits (throws InvalidArgument).
Json forwardKinematicsReport(const kinematics::HandModel& hand, const Eigen::VectorXd& q);

/// `tipgrasp hand`: the hand's description (joints, limits, mimics, fingertips, collision pairs).
Json handDescription(const kinematics::HandModel& hand);

}  // namespace tipgrasp::apps

#pragma once
/// The grasp subcommands of the `tipgrasp` CLI as functions.

#include <filesystem>
#include <string>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"

namespace tipgrasp::apps {

/// Reads `{"contacts": [{"p": [...], "n": [...]}, ...], "com": [...]}` (metres, outward normals, one frame).
/// Throws FileError / InvalidArgument saying what was expected and what came.
Json readContactsFile(const std::filesystem::path& file);

/// `tipgrasp quality`: {"q1", "force_closure", "params"} for the contacts and com of `input`.
Json qualityReport(const Json& input, const grasping::GraspQualityOptions& options);

}  // namespace tipgrasp::apps

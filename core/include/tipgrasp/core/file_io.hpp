#pragma once
/// Reading a whole file, with the errors every reader of a user's file gives.

#include <filesystem>
#include <string>

namespace tipgrasp {

/// The file's bytes, all of them. `what` names the kind of file for messages ("URDF", "mesh", "forest").
/// Throws FileError "<file>: expected an existing <what> file, got no such file" (or "a <what> file, got a
/// directory", or "a readable <what> file, got a file that cannot be opened / a read error").
std::string readFileBytes(const std::filesystem::path& file, const std::string& what);

}  // namespace tipgrasp

// What the commands share: printing a result and writing it to --json.
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps::commands {

void printAndWrite(const std::string& text, const std::string& file) {
  std::cout << text << "\n";
  if (file.empty()) return;
  std::ofstream out(file);
  if (!out)
    throw FileError(describeMismatch("--json " + file, "a writable file", "a path that cannot be opened"));
  out << text << "\n";
}

}  // namespace tipgrasp::apps::commands

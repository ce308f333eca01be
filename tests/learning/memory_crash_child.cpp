// Helper of the SIGKILL test (test_memory.cpp): writes experiences and generations into a memory as fast as
// it can, forever, and reports on stdout what has been committed. Usage: memory_crash_child DB URDF
// Generation g stores a manifold whose every entry is g, and a model blob whose every byte is g % 251; each
// experience's q is filled with its own id. Lines: "E <id>" after an experience is committed, "G <g>" after a
// generation is.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "tipgrasp/learning/memory.hpp"

using namespace tipgrasp;
using namespace tipgrasp::learning;

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const auto hand = kinematics::HandModel::fromUrdfFile(argv[2]);
  auto memory = Memory::open(argv[1], hand);
  int g = memory->latestGeneration().value_or(-1) + 1;
  const int d = hand.numActuated();
  for (;; ++g) {
    std::vector<std::int64_t> ids;
    for (int k = 0; k < 5; ++k) {
      Experience e;
      e.object = "box";
      e.q = Eigen::VectorXd::Zero(d);
      e.generation = g;
      const auto id = memory->addExperience(e);
      ids.push_back(id);
      std::printf("E %lld\n", static_cast<long long>(id));
      std::fflush(stdout);
    }
    GenerationRecord r;
    r.generation = g;
    r.new_samples = static_cast<std::size_t>(g);
    r.experiences = ids.size();
    const Eigen::MatrixXd M = Eigen::MatrixXd::Constant(d, 20000, g);
    const std::vector<char> blob(100000, static_cast<char>(g % 251));
    memory->commitGeneration(r, M, {{"forest", blob}}, ids);
    std::printf("G %d\n", g);
    std::fflush(stdout);
  }
}

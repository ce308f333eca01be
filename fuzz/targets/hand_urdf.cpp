// A hand as `--hand FILE.urdf` loads it (kinematics::HandModel::fromUrdfString: urdfdom, the sidecar's
// JSON, the model's consistency checks). The input is the URDF, kPartSeparator, then the sidecar; mesh
// file names resolve in the bundled SDH's folder.
#include "../fuzz_input.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  const auto parts = fuzz::splitParts(data, size);
  const std::string sidecar = parts.size() > 1 ? parts[1] : "";
  static const auto folder = std::filesystem::path(TIPGRASP_DATA_DIR) / "hands" / "sdh";
  fuzz::refusedOrParsed([&] {
    const auto hand = kinematics::HandModel::fromUrdfString(parts[0], sidecar, folder, "fuzzed.urdf");
    // A hand that loads has its fingertips where forward kinematics puts them, finite, at every joint's
    // lower limit.
    kinematics::HandData d(hand);
    const Eigen::VectorXd q = hand.lowerLimits();
    const auto tips = kinematics::fingertipContacts(hand, q, d);
    if (static_cast<int>(tips.size()) != hand.numFingertips()) __builtin_trap();
    for (const auto& c : tips)
      if (!c.p.allFinite() || !c.n.allFinite()) __builtin_trap();
  });
  return 0;
}

// How fast an injected fault stops the motion (issue 30's target: within two controller cycles for the arm,
// 50 ms for the hand, no hang): the hardware executor runs the short pick-and-place of the tests on the
// emulated SDH (a pseudo-terminal) and the simulated controller (127.0.0.1, 4 ms), with each fault of each
// device in each phase.
//
//   build/release/bench/fault_stops > bench/results/2026-12-24-fault-stops/matrix.md
//
// Per case: the fault's onset (the emulator's clock), its detection by the executor, the time until both
// devices were told to stop, and how many controller cycles the arm still moved after the onset.
#include <cstdio>
#include <map>

#include "../tests/robot_io/hardware_run.hpp"
#include "../tests/robot_io/short_motion.hpp"

using namespace tipgrasp;
using namespace tipgrasp::robot_io;
using namespace tipgrasp::robot_io::test;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// Cycles after `onset_s` (controller time) in which the arm's angles still changed.
int cyclesMovedAfter(const std::vector<RsiCycle>& cycles, double onset_s) {
  int last = -1, first = -1;
  for (std::size_t i = 1; i < cycles.size(); ++i) {
    if (cycles[i].t < onset_s) continue;
    if (first < 0) first = static_cast<int>(i);
    if (cycles[i].actual != cycles[i - 1].actual) last = static_cast<int>(i);
  }
  return last < 0 || first < 0 ? 0 : last - first + 1;
}

void row(const char* device, const std::string& fault, const Outcome& o, double onset_wall_s,
         double onset_ctrl_s) {
  const auto& h = *o.result.hardware;
  const double detected = seconds(o.execution_start - o.controller_start) + h.fault_s;
  std::printf("| %s | %s | %s | %s | %.1f | %.2f | %d |\n", device, fault.c_str(), h.segment.c_str(),
              toString(h.status), 1e3 * (detected - onset_wall_s), 1e3 * h.stop_s,
              cyclesMovedAfter(o.cycles, onset_ctrl_s));
}

}  // namespace

int main() {
  const auto cell = kinematics::loadCell(kinematics::defaultCellPath(TIPGRASP_DATA_DIR));
  const auto hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  const auto motion = shortPickAndPlace(cell, hand);
  SdhEmulatorOptions blocked;
  for (const int axis : {2, 4, 6}) blocked.blocks.push_back({axis, 25.0});
  const auto clean = runOnEmulators(cell, hand, motion, blocked, {});
  std::map<std::string, double> starts;  // segment starts, s since the execution's start
  for (std::size_t i = 1; i < clean.result.snapshots.size(); ++i)
    starts[clean.result.snapshots[i].name] = clean.result.snapshots[i - 1].t;
  std::printf("clean run: %s in %.2f s, tracking error %.2e deg\n\n", toString(clean.result.outcome),
              clean.wall_s, clean.result.hardware->max_tracking_error * 180.0 / M_PI);
  std::printf(
      "| device | fault | stopped in | status | detected after onset, ms | to stop, ms | arm cycles moved "
      "after onset |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  const double into_lift = starts.at("lift") - starts.at("close") + 0.15;
  for (const std::string kind : {"drop", "garble", "over_temperature", "slow:delay=0.3", "stall:axis=1"})
    for (const std::string& when :
         std::vector<std::string>{"move=1,after=0.05", "move=2,after=0.05",
                                  "move=2,after=" + std::to_string(into_lift), "move=3,after=0.05"}) {
      if (kind.rfind("stall", 0) == 0 && when.rfind("move=2", 0) == 0) continue;
      SdhEmulatorOptions o = blocked;
      o.faults.push_back(parseSdhFault(kind + (kind.find(':') == std::string::npos ? ":" : ",") + when));
      const auto out = runOnEmulators(cell, hand, motion, o, {});
      if (!out.result.hardware || out.hand.faultOnsets().empty()) continue;
      const double onset_wall =
          seconds(out.hand_start - out.controller_start) + out.hand.faultOnsets().front();
      row("hand", kind + " " + when, out, onset_wall, onset_wall);
    }
  for (const std::string kind : {"drop", "garble", "missing"})
    for (const std::string phase : {"to_pregrasp", "lift", "to_bin"}) {
      const double at = clean.offset_s + starts.at(phase) + 0.2;
      RsiSimulatorOptions ao;
      ao.faults.push_back(parseRsiFault(kind + ":after=" + std::to_string(at)));
      const auto out = runOnEmulators(cell, hand, motion, blocked, ao);
      if (!out.result.hardware) continue;
      row("arm", kind + " in " + phase, out, at, at);
    }
  return 0;
}

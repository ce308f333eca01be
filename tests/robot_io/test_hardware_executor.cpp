// The hardware executor (hardware_executor.hpp) on the SDH and RSI drivers against the emulated hand (a
// pseudo-terminal) and the simulated controller (UDP on 127.0.0.1), on a short pick-and-place motion of
// seven segments. Oracles: the controller's own record of the angles it applied against the motion's arm
// trajectories, the emulated hand's final state, and a fault matrix (each fault of each device in each
// phase) in which every case ends with a named device fault, a held arm and a stopped hand, in bounded
// time.
#include <gtest/gtest.h>

#include <chrono>
#include <map>

#include "emulated_devices.hpp"
#include "hardware_run.hpp"
#include "short_motion.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/robot_io/hardware_executor.hpp"
#include "tipgrasp/robot_io/rsi_arm.hpp"
#include "tipgrasp/robot_io/sdh_hand.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::robot_io;
using namespace tipgrasp::robot_io::test;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = M_PI / 180.0;

std::shared_ptr<const kinematics::Cell> cell() {
  static const auto c = std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(kinematics::defaultCellPath(TIPGRASP_DATA_DIR)));
  return c;
}
const kinematics::HandModel& sdhModel() {
  static const auto hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  return hand;
}

const grasping::PickPlaceMotion& motion() {
  static const auto m = shortPickAndPlace(*cell(), sdhModel());
  return m;
}

SdhEmulatorOptions blockedAtTheObject() {
  SdhEmulatorOptions o;
  for (const int axis : {2, 4, 6}) o.blocks.push_back({axis, 25.0});
  return o;
}

// The controller's last `n` cycles have the same angles: the arm is held.
bool heldAtTheEnd(const std::vector<RsiCycle>& cycles, std::size_t n) {
  if (cycles.size() < n) return false;
  for (std::size_t i = cycles.size() - n; i < cycles.size(); ++i)
    if (cycles[i].actual != cycles.back().actual) return false;
  return true;
}

// The segments' start times in a fault-free run, s since the execution's start.
std::map<std::string, double> segmentStarts(const ExecutionResult& r) {
  std::map<std::string, double> starts;
  for (std::size_t i = 1; i < r.snapshots.size(); ++i)
    if (r.snapshots[i - 1].name != "stopped") starts[r.snapshots[i].name] = r.snapshots[i - 1].t;
  return starts;
}

const Outcome& cleanRun() {
  static const Outcome o = runOnEmulators(*cell(), sdhModel(), motion(), blockedAtTheObject(), {});
  EXPECT_EQ(o.setup_error, "");
  return o;
}

TEST(HardwareExecutor, RunsThePickAndPlaceOnTheEmulatedDevicesAsPlanned) {
  const auto& o = cleanRun();
  for (const auto& [name, t] : segmentStarts(o.result))
    std::printf("  %-12s starts at %.3f s\n", name.c_str(), t);
  ASSERT_EQ(o.result.outcome, ExecutionOutcome::Completed) << o.result.reason;
  EXPECT_TRUE(o.result.succeeded());
  ASSERT_TRUE(o.result.hardware);
  EXPECT_TRUE(o.result.hardware->grasp_detected);
  // The controller applied the arm's trajectories: its last angles are the motion's start (the arm went
  // back the way it came), and every cycle the PC answered in time tracked the samples (6-digit packets).
  const auto end = motion().segments.front().arm.position(0.0);
  Eigen::VectorXd last(6);
  for (int k = 0; k < 6; ++k) last[k] = o.cycles.back().actual[k] * kDeg;
  EXPECT_LT((last - end).cwiseAbs().maxCoeff(), 1e-5);
  long late = 0;
  for (const auto& c : o.cycles) late += !c.answered;
  if (late == 0) {
    EXPECT_LT(o.result.hardware->max_tracking_error, 0.1 * kDeg);
  }
  EXPECT_GT(o.result.hardware->arm_cycles, 300);
  // The hand ended at the release, the distal axes having stopped at the object during the close.
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(o.hand.positions()[k], kPreshape[k] / kDeg, 1e-6) << k;
  std::vector<std::string> names;
  for (const auto& s : o.result.snapshots) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"start", "preshape", "to_pregrasp", "approach", "close", "lift",
                                             "to_bin", "release", "return", "end"}));
}

TEST(HardwareExecutor, ACloseThatMeetsNothingStopsAfterTheClose) {
  const auto o = runOnEmulators(*cell(), sdhModel(), motion(), {}, {});
  EXPECT_EQ(o.result.outcome, ExecutionOutcome::NothingGrasped) << o.result.reason;
  EXPECT_FALSE(o.result.succeeded());
  EXPECT_EQ(o.result.snapshots.back().name, "stopped");
  EXPECT_TRUE(heldAtTheEnd(o.cycles, 10));
}

TEST(HardwareExecutor, TheEmergencyStopHoldsTheArmAndPowersTheHandOff) {
  const auto starts = segmentStarts(cleanRun().result);
  const double in_pregrasp = starts.at("to_pregrasp") + 0.2;
  const auto o = runOnEmulators(*cell(), sdhModel(), motion(), blockedAtTheObject(), {}, in_pregrasp);
  EXPECT_EQ(o.result.outcome, ExecutionOutcome::EmergencyStopped) << o.result.reason;
  ASSERT_TRUE(o.result.hardware);
  EXPECT_EQ(o.result.hardware->segment, "to_pregrasp");
  EXPECT_EQ(o.result.hardware->status, DriverStatus::EmergencyStopped);
  EXPECT_LT(o.wall_s, in_pregrasp + 1.0);
  EXPECT_TRUE(heldAtTheEnd(o.cycles, 10));
  for (int k = 0; k < 7; ++k) EXPECT_EQ(o.hand.axisState(k), sdh::AxisState::Disabled) << k;
}

struct FaultCase {
  std::string fault, phase;
};

void expectStoppedByFault(const Outcome& o, const std::string& device, const std::string& phase) {
  SCOPED_TRACE(o.result.reason);
  EXPECT_EQ(o.setup_error, "");
  if (o.result.hardware)
    std::printf("  %-5s fault in %-11s -> %s %s during %s, stopped in %.1f ms, run %.2f s\n", device.c_str(),
                phase.c_str(), o.result.hardware->device.c_str(), toString(o.result.hardware->status),
                o.result.hardware->segment.c_str(), 1e3 * o.result.hardware->stop_s, o.wall_s);
  EXPECT_EQ(o.result.outcome, ExecutionOutcome::DeviceFault);
  ASSERT_TRUE(o.result.hardware);
  EXPECT_EQ(o.result.hardware->device, device);
  EXPECT_EQ(o.result.hardware->segment, phase);
  EXPECT_NE(o.result.reason.find(device + " "), std::string::npos);
  EXPECT_LT(o.wall_s, cleanRun().wall_s + 3.0);  // no hang
  EXPECT_LT(o.result.hardware->stop_s, 0.5);
  if (o.controller_why == "stopped") {
    EXPECT_TRUE(heldAtTheEnd(o.cycles, 10));
  }
  // The hand was told to stop (it cannot be once its link is gone).
  if (!(device == "hand" && o.result.hardware->status == DriverStatus::LinkLost)) {
    for (int k = 0; k < 7; ++k) EXPECT_NE(o.hand.axisState(k), sdh::AxisState::Positioning) << k;
  }
}

TEST(HardwareExecutor, EachHandFaultInEachPhaseStopsBothDevicesAndSaysWhich) {
  const auto starts = segmentStarts(cleanRun().result);
  ASSERT_TRUE(starts.count("lift") && starts.count("close"));
  // The hand's moves: 1 the pre-shape, 2 the close, 3 the release; the lift comes after the close.
  const double into_lift = starts.at("lift") - starts.at("close") + 0.15;
  const std::vector<std::pair<std::string, std::string>> phases{
      {"move=1,after=0.05", "preshape"},
      {"move=2,after=0.05", "close"},
      {"move=2,after=" + std::to_string(into_lift), "lift"},
      {"move=3,after=0.05", "release"}};
  for (const std::string kind : {"drop", "garble", "over_temperature", "slow:delay=0.3", "stall:axis=1"})
    for (const auto& [when, phase] : phases) {
      // A stall while the hand holds still changes nothing; one in the close is the grip itself.
      if (kind.rfind("stall", 0) == 0 && (phase == "lift" || phase == "close")) continue;
      const std::string spec = kind + (kind.find(':') == std::string::npos ? ":" : ",") + when;
      SCOPED_TRACE(spec);
      SdhEmulatorOptions ho = blockedAtTheObject();
      ho.faults.push_back(parseSdhFault(spec));
      expectStoppedByFault(runOnEmulators(*cell(), sdhModel(), motion(), ho, {}), "hand", phase);
    }
}

TEST(HardwareExecutor, EachArmFaultInEachPhaseStopsBothDevicesAndSaysWhich) {
  const auto starts = segmentStarts(cleanRun().result);
  for (const std::string kind : {"drop", "garble", "missing"})
    for (const std::string phase : {"to_pregrasp", "lift", "to_bin"}) {
      ASSERT_TRUE(starts.count(phase));
      const std::string spec =
          kind + ":after=" + std::to_string(cleanRun().offset_s + starts.at(phase) + 0.2);
      SCOPED_TRACE(spec);
      RsiSimulatorOptions ao;
      ao.faults.push_back(parseRsiFault(spec));
      // The arm's faults are under test: the hand's driver waits 0.2 s for a reply (default 0.03), so a
      // sanitized build on a loaded machine does not lose the hand's link first.
      SdhHandOptions hand_driver;
      hand_driver.reply_timeout_s = 0.2;
      expectStoppedByFault(
          runOnEmulators(*cell(), sdhModel(), motion(), blockedAtTheObject(), ao, -1.0, hand_driver), "arm",
          phase);
    }
}

}  // namespace

// The hardware options of `execute` and `run` (--hand-port, --arm-port, ...), and the bring-up commands
// `tipgrasp hand-check` and `tipgrasp arm-check` (docs/hardware.md).
#include <signal.h>

#include <atomic>
#include <iostream>
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/hardware_commands.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps::commands {

void addHardwareOptions(CLI::App& cmd, HardwarePorts& ports) {
  cmd.add_option(
      "--hand-port", ports.hand_port,
      "With --executor hardware: the SDH, tcp://HOST[:PORT] (port 23 by default) or serial:/dev/...");
  cmd.add_option(
      "--arm-port", ports.arm_port,
      "With --executor hardware: udp://ADDRESS:PORT the PC listens on for the KUKA controller's RSI "
      "packets (e.g. udp://0.0.0.0:49152)");
  cmd.add_option("--arm-cycle", ports.arm.cycle_s, "The RSI cycle, s: 0.004 (IPO_FAST) or 0.012 (IPO)")
      ->capture_default_str();
  cmd.add_option("--arm-correction-limit", ports.arm.correction_limit_deg,
                 "The RSI configuration's axis correction limit relative to the start pose, deg (AXISCORR)")
      ->capture_default_str();
  cmd.add_flag("--hand-binary", ports.hand.binary,
               "The SDH's axis commands in binary frames (firmware >= 0.0.2.15)");
  cmd.add_option("--connect-timeout", ports.connect_timeout_s,
                 "Seconds to wait for the hand's connection and the controller's first packet")
      ->capture_default_str();
}

void requireHardwarePorts(const HardwarePorts& ports, const std::string& what, bool hand, bool arm) {
  if (hand && ports.hand_port.empty())
    throw InvalidArgument(describeMismatch(what, "--hand-port tcp://HOST[:PORT] or serial:/dev/...", "none"));
  if (arm && ports.arm_port.empty())
    throw InvalidArgument(describeMismatch(what, "--arm-port udp://ADDRESS:PORT", "none"));
  robot_io::checkSdhHandOptions(ports.hand);
  robot_io::checkRsiArmOptions(ports.arm);
}

namespace {

std::atomic<const robot_io::HardwareExecutor*> g_executor{nullptr};
std::atomic<bool> g_signalled{false};  // SIGINT or SIGTERM came (before or after the executor existed)

void emergencyStopOnSignal(int) {
  g_signalled = true;
  if (const auto* ex = g_executor.load()) ex->requestEmergencyStop();
}

}  // namespace

void installEmergencyStopSignals() {
  struct sigaction action {};
  action.sa_handler = emergencyStopOnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

HardwareRig::~HardwareRig() {
  const robot_io::HardwareExecutor* mine = executor.get();
  if (mine && g_executor.compare_exchange_strong(mine, nullptr)) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
  }
}

HardwareRig connectHardware(const HardwarePorts& ports, const std::string& what,
                            const kinematics::HandModel& hand, std::shared_ptr<const kinematics::Cell> cell) {
  requireHardwarePorts(ports, what, true, true);
  HardwareRig rig;
  rig.devices = std::make_unique<HardwareDevices>(ports, &hand, cell->arm.get());
  rig.executor =
      std::make_unique<robot_io::HardwareExecutor>(cell, hand, rig.devices->hand(), rig.devices->arm());
  // Ctrl-C (SIGINT) or SIGTERM is the emergency stop: the arm holds, the hand powers off, the command ends
  // with exit code 4; one that came before the devices were connected stops the motion before it starts.
  installEmergencyStopSignals();
  g_executor = rig.executor.get();
  if (g_signalled) rig.executor->requestEmergencyStop();
  std::cerr << "tipgrasp " << what.substr(0, what.find(' '))
            << ": hand and arm connected; Ctrl-C is the emergency stop\n";
  return rig;
}

int stoppedExitCode(const robot_io::ExecutionResult& execution, const std::string& command) {
  if (execution.outcome != robot_io::ExecutionOutcome::DeviceFault &&
      execution.outcome != robot_io::ExecutionOutcome::EmergencyStopped)
    return 0;
  std::cerr << "tipgrasp " << command << ": stopped: " << execution.reason << "\n";
  return 4;
}

namespace {

// Prints a check's report; 0 if it passed, else 4 with its reason on stderr.
int printCheck(const Json& report, const std::string& command) {
  std::cout << formatJson(report) << "\n";
  if (report.at("status") == "ok") return 0;
  std::cerr << "tipgrasp " << command << ": " << report.at("reason").get<std::string>() << "\n";
  return 4;
}

}  // namespace

Command addHandCheck(CLI::App& app) {
  struct Args {
    HardwarePorts ports;
    std::string hand = "sdh";
    int axis = 1;
    double degrees = 5.0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "hand-check", "Bring-up: connect to the SDH, read its state, move one axis a little and back (JSON)");
  addHardwareOptions(*cmd, a->ports);
  cmd->add_option("--hand", a->hand, "Bundled hand name or URDF path")->capture_default_str();
  cmd->add_option("--axis", a->axis, "The axis to move (0..6)")->capture_default_str();
  cmd->add_option("--degrees", a->degrees, "How far, deg (> 0)")->capture_default_str();
  return {cmd, [a] {
            requireHardwarePorts(a->ports, "hand-check", true, false);
            requireOption(a->degrees > 0.0 && a->degrees <= 30.0, "hand-check --degrees", "in (0, 30]",
                          a->degrees);
            const auto report = handCheck(a->ports, loadHand(a->hand), a->axis, a->degrees);
            return printCheck(report, "hand-check");
          }};
}

Command addArmCheck(CLI::App& app) {
  struct Args {
    HardwarePorts ports;
    std::string cell;
    int joint = 5;
    double degrees = 1.0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "arm-check", "Bring-up: answer the KUKA controller's RSI, move one joint a little and back (JSON)");
  addHardwareOptions(*cmd, a->ports);
  cmd->add_option("--cell", a->cell, "Cell file whose arm it is (default: the bundled KR5 cell)");
  cmd->add_option("--joint", a->joint, "The joint to move (0..5: A1..A6)")->capture_default_str();
  cmd->add_option("--degrees", a->degrees, "How far, deg (> 0)")->capture_default_str();
  return {cmd, [a] {
            requireHardwarePorts(a->ports, "arm-check", false, true);
            requireOption(a->degrees > 0.0 && a->degrees <= 10.0, "arm-check --degrees", "in (0, 10]",
                          a->degrees);
            const auto cell =
                kinematics::loadCell(a->cell.empty() ? defaultCellFile() : std::filesystem::path(a->cell));
            const auto report = armCheck(a->ports, *cell.arm, a->joint, a->degrees);
            return printCheck(report, "arm-check");
          }};
}

}  // namespace tipgrasp::apps::commands

#pragma once
// The commands only `tipgrasp-cell` runs: perception, execution in MuJoCo and on the hardware, the evolution
// loop, demo (they link PCL, OpenCV, MuJoCo and the drivers).
#include "command.hpp"
#include "tipgrasp/apps/hardware_commands.hpp"

namespace tipgrasp::apps::commands {

/// plan --executor sim (plan.cpp's arguments, the cell's planner and MuJoCo).
int planAndExecute(const PlanArgs& a);

Command addDemo(CLI::App& app);
Command addEvolve(CLI::App& app);
Command addCompareEvolutions(CLI::App& app);
Command addSimulateScene(CLI::App& app);
Command addPerceive(CLI::App& app);
Command addRun(CLI::App& app);
Command addExecute(CLI::App& app);
Command addHandCheck(CLI::App& app);
Command addArmCheck(CLI::App& app);
Command addServe(CLI::App& app);

/// --hand-port, --arm-port, --arm-cycle, --hand-binary, --connect-timeout (commands/hardware.cpp).
void addHardwareOptions(CLI::App& cmd, HardwarePorts& ports);
/// Throws InvalidArgument for a port the command needs and was not given, or bad driver options.
void requireHardwarePorts(const HardwarePorts& ports, const std::string& what, bool hand, bool arm);
/// SIGINT and SIGTERM from now on request the emergency stop of the hardware executor connectHardware()
/// makes (before it exists: as soon as it does). The hardware commands call it first thing.
void installEmergencyStopSignals();
/// --executor hardware: both devices connected and the executor over them (`what` names the command in
/// messages).
/// While it holds an executor, SIGINT and SIGTERM request its emergency stop.
struct HardwareRig {
  HardwareRig() = default;
  HardwareRig(HardwareRig&&) = default;
  ~HardwareRig();  ///< the signals' default action again
  std::unique_ptr<HardwareDevices> devices;
  std::unique_ptr<robot_io::HardwareExecutor> executor;
};
HardwareRig connectHardware(const HardwarePorts& ports, const std::string& what,
                            const kinematics::HandModel& hand, std::shared_ptr<const kinematics::Cell> cell);

/// 4 after printing "tipgrasp <command>: stopped: <reason>" to stderr when a device fault or the emergency
/// stop ended `execution`; else 0.
int stoppedExitCode(const robot_io::ExecutionResult& execution, const std::string& command);

}  // namespace tipgrasp::apps::commands

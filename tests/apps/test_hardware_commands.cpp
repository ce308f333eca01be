// The hardware commands end to end: `tipgrasp execute --executor hardware`, `hand-check` and `arm-check`
// against the emulator executables (tipgrasp-sdh-emulator on a TCP port or a pseudo-terminal of its own,
// tipgrasp-rsi-simulator sending to a port of 127.0.0.1). Oracles: the simulated run of the same seed and
// pose (the same motion, key configuration by key configuration), the controller's own record of the
// angles it applied, and the exit codes and messages of injected faults. Every command runs under
// `timeout`: a hang fails the test instead of stalling the suite.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_runner.hpp"
#include "daemon.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/robot_io/transport.hpp"

namespace {

using tipgrasp::Json;

// A command of the suite, killed after 120 s.
tipgrasp::test::CliResult cli(const std::string& args) {
  return tipgrasp::test::cli(args, 120);
}

using tipgrasp::test::Daemon;

int freeUdpPort() {
  tipgrasp::robot_io::UdpSocket s("127.0.0.1", 0);
  return s.port();
}

// "listening tcp://127.0.0.1:4711" -> "tcp://127.0.0.1:4711".
std::string listeningPort(Daemon& d) {
  const std::string l = d.line();
  EXPECT_EQ(l.rfind("listening ", 0), 0u) << l;
  return l.substr(std::min(l.size(), std::size_t(10)));
}

const std::string kBox = "--object box --pose 0.05,-0.05,0.4 --seed 3 --time-limit 30";

struct Devices {
  std::unique_ptr<Daemon> hand, controller;
  std::string hand_port, arm_port;
};

// The emulated hand (its axes blocked at `blocks`) and the simulated controller, with faults.
Devices startDevices(const std::vector<std::string>& blocks, const std::vector<std::string>& hand_faults = {},
                     const std::vector<std::string>& arm_faults = {}, const std::string& record = "") {
  Devices d;
  std::vector<std::string> h{TIPGRASP_SDH_EMULATOR, "--tcp", "127.0.0.1:0"};
  for (const auto& b : blocks) h.insert(h.end(), {"--block", b});
  for (const auto& f : hand_faults) h.insert(h.end(), {"--fault", f});
  d.hand = std::make_unique<Daemon>(h);
  d.hand_port = listeningPort(*d.hand);
  const int pc = freeUdpPort();
  d.arm_port = "udp://127.0.0.1:" + std::to_string(pc);
  std::vector<std::string> a{TIPGRASP_RSI_SIMULATOR, "--pc",      "127.0.0.1:" + std::to_string(pc),
                             "--wait-for-pc",        "--monitor", "180"};
  for (const auto& f : arm_faults) a.insert(a.end(), {"--fault", f});
  if (!record.empty()) a.insert(a.end(), {"--record", record});
  d.controller = std::make_unique<Daemon>(a);
  EXPECT_EQ(d.controller->line().rfind("sending to udp://127.0.0.1:", 0), 0u);
  return d;
}

std::string hardwareArgs(const Devices& d) {
  return " --executor hardware --hand-port " + d.hand_port + " --arm-port " + d.arm_port +
         " --arm-correction-limit 180";
}

// The simulated run of the box: its JSON.
const Json& simulatedRun() {
  static const Json j = [] {
    const auto r = cli("execute " + kBox + " --executor sim");
    EXPECT_EQ(r.code, 0) << r.err;
    return Json::parse(r.out);
  }();
  return j;
}

// Blocks for the emulated hand where the close meets the box: each axis that closes, at its grasp angle.
std::vector<std::string> blocksAtTheGrasp(const Json& run) {
  std::vector<double> release, close;
  for (const auto& k : run.at("motion").at("key_configurations")) {
    if (k.at("after") == "approach") release = k.at("q_hand").get<std::vector<double>>();
    if (k.at("after") == "close") close = k.at("q_hand").get<std::vector<double>>();
  }
  const auto grasp = run.at("motion").at("q_hand_grasp").get<std::vector<double>>();
  std::vector<std::string> blocks;
  for (std::size_t k = 0; k < grasp.size() && k < close.size() && k < release.size(); ++k)
    if (std::abs(close[k] - release[k]) > 1e-3) {
      std::ostringstream s;
      s << k << ":" << grasp[k] * 180.0 / M_PI;
      blocks.push_back(s.str());
    }
  return blocks;
}

TEST(HardwareCommands, ExecuteOnTheEmulatedDevicesRunsTheSimulatedRunsMotion) {
  const Json& sim = simulatedRun();
  const auto record =
      std::filesystem::temp_directory_path() / ("tipgrasp_rsi_" + std::to_string(::getpid()) + ".csv");
  auto d = startDevices(blocksAtTheGrasp(sim), {}, {}, record.string());
  const auto r = cli("execute " + kBox + hardwareArgs(d));
  d.controller->stop();  // writes the record
  ASSERT_EQ(r.code, 0) << r.err << r.out.substr(0, 2000);
  const Json hw = Json::parse(r.out);
  EXPECT_EQ(hw.at("physics").at("outcome"), "completed");
  EXPECT_TRUE(hw.at("physics").at("hardware").at("grasp_detected").get<bool>());
  // The same plan and motion as the simulation.
  EXPECT_EQ(hw.at("motion").at("key_configurations"), sim.at("motion").at("key_configurations"));
  // The controller applied the motion and the way back: its last angles are the motion's first arm
  // configuration, and the arm tracked the samples within 0.1 deg (the target; exact to the
  // packets' 6 digits).
  const auto last_q =
      sim.at("motion").at("key_configurations").front().at("q_arm").get<std::vector<double>>();
  std::ifstream csv(record);
  std::string line, final_line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) final_line = line;
  std::vector<double> final_deg;
  std::stringstream ss(final_line);
  for (std::string cell; std::getline(ss, cell, ',');) final_deg.push_back(std::stod(cell));
  ASSERT_EQ(final_deg.size(), 9u);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(final_deg[3 + k], last_q[k] * 180.0 / M_PI, 1e-3) << k;
  EXPECT_LT(hw.at("physics").at("hardware").at("max_tracking_error_deg").get<double>(), 0.1);
  std::filesystem::remove(record);
}

TEST(HardwareCommands, AFaultOfEitherDeviceStopsTheCommandWithItsNameAndExitCode4) {
  const Json& sim = simulatedRun();
  {
    auto d = startDevices(blocksAtTheGrasp(sim), {"drop:move=2,after=0.05"});
    const auto r = cli("execute " + kBox + hardwareArgs(d));
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("tipgrasp execute: stopped: hand link_lost during close"), std::string::npos)
        << r.err;
  }
  {
    auto d = startDevices(blocksAtTheGrasp(sim), {}, {"drop:after=2.0"});
    const auto r = cli("execute " + kBox + hardwareArgs(d));
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_NE(r.err.find("tipgrasp execute: stopped: arm link_lost"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no packet from the controller"), std::string::npos) << r.err;
  }
  // Without a device, or its port unreachable: a clear error before anything moves.
  auto r = cli("execute " + kBox + " --executor hardware --arm-port udp://127.0.0.1:1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--hand-port tcp://HOST[:PORT] or serial:/dev/..."), std::string::npos) << r.err;
  r = cli(
      "execute --object box --executor hardware --hand-port tcp://127.0.0.1:1 --arm-port udp://127.0.0.1:9");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--pose x,y,yaw"), std::string::npos) << r.err;
}

// `run --executor hardware` on a recording: the real world (no simulated one is matched), a pick per object
// that plans; a hand fault in the first close ends the run, exit 4, naming the hand.
TEST(HardwareCommands, RunPicksThePerceivedObjectsOnTheDevicesAndStopsAtTheFirstFault) {
  const auto dir = std::filesystem::temp_directory_path() / ("tipgrasp_hwrun_" + std::to_string(::getpid()));
  auto r = cli("simulate-scene --objects box,rivella --azimuths -1.57 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto d = startDevices({}, {"drop:move=2,after=0.05"});
  r = cli("run " + dir.string() + " --time-limit 30" + hardwareArgs(d));
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("tipgrasp run: stopped: hand link_lost during close"), std::string::npos) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.at("world"), "real");
  ASSERT_GE(j.at("picks").size(), 1u);
  EXPECT_EQ(j.at("picks").back().at("physics").at("outcome"), "device_fault");
  EXPECT_EQ(j.at("picks").back().at("physics").at("hardware").at("device"), "hand");
  EXPECT_NE(j.at("stopped").get<std::string>().find("hand link_lost"), std::string::npos);
}

TEST(HardwareCommands, CtrlCIsTheEmergencyStop) {
  auto d = startDevices(blocksAtTheGrasp(simulatedRun()));
  std::vector<std::string> args{TIPGRASP_CLI,
                                "execute",
                                "--object",
                                "box",
                                "--pose",
                                "0.05,-0.05,0.4",
                                "--seed",
                                "3",
                                "--time-limit",
                                "30",
                                "--executor",
                                "hardware",
                                "--hand-port",
                                d.hand_port,
                                "--arm-port",
                                d.arm_port,
                                "--arm-correction-limit",
                                "180"};
  Daemon command(args);
  std::this_thread::sleep_for(std::chrono::seconds(6));  // planned, connected, moving
  const auto [code, out] = command.signal(SIGINT);
  EXPECT_EQ(code, 4);
  const Json j = Json::parse(out);
  EXPECT_EQ(j.at("physics").at("outcome"), "emergency_stopped") << out.substr(0, 1000);
  EXPECT_EQ(j.at("physics").at("hardware").at("status"), "emergency_stopped");
}

TEST(HardwareCommands, HandCheckAndArmCheckReadTheDevicesAndMoveThemALittle) {
  Daemon hand({TIPGRASP_SDH_EMULATOR, "--pty"});
  const std::string port = listeningPort(hand);
  ASSERT_EQ(port.rfind("serial:/dev/", 0), 0u) << port;
  auto r = cli("hand-check --hand-port " + port + " --axis 3 --degrees 5");
  ASSERT_EQ(r.code, 0) << r.err;
  Json j = Json::parse(r.out);
  EXPECT_EQ(j.at("firmware"), "0.0.3.3");
  EXPECT_NEAR(j.at("moved_deg").get<double>(), 5.0, 1e-3);
  EXPECT_TRUE(j.at("returned").get<bool>());
  EXPECT_EQ(j.at("temperatures_c").size(), 9u);

  const int pc = freeUdpPort();
  Daemon controller({TIPGRASP_RSI_SIMULATOR, "--pc", "127.0.0.1:" + std::to_string(pc), "--wait-for-pc"});
  controller.line();
  r = cli("arm-check --arm-port udp://127.0.0.1:" + std::to_string(pc) + " --joint 5 --degrees 2");
  ASSERT_EQ(r.code, 0) << r.err;
  j = Json::parse(r.out);
  EXPECT_EQ(j.at("q_deg"), Json::parse("[0.0, -90.0, 90.0, 0.0, 90.0, 0.0]"));
  EXPECT_LT(j.at("max_tracking_error_deg").get<double>(), 0.1);
  EXPECT_GT(j.at("latency_ms").at("samples").get<int>(), 100);

  // Nothing there: a clear error, not a hang.
  r = cli("hand-check --hand-port tcp://127.0.0.1:1 --connect-timeout 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot connect to tcp://127.0.0.1:1"), std::string::npos) << r.err;
  r = cli("arm-check --arm-port udp://127.0.0.1:" + std::to_string(freeUdpPort()) + " --connect-timeout 0.5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no packet from the controller within 0.5 s"), std::string::npos) << r.err;
}

}  // namespace

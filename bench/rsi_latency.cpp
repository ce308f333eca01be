// The RSI loop's reply latency on this machine (issue 30's target: p99 <= 1 ms at the 4 ms cycle, no late
// replies over 60 s, unloaded; loaded: report). The PC side (RsiArm) and the simulated controller
// (RsiSimulator) on 127.0.0.1, the arm following a trajectory back and forth the whole time. --load N starts
// N processes that spin (one per core loads the machine fully).
//
//   build/release/bench/rsi_latency --seconds 60 [--cycle 0.004] [--load 2] [--no-realtime]
//
// --no-realtime: both loops without SCHED_FIFO (as a user without CAP_SYS_NICE runs them).
//
// Prints one JSON object: the PC's processing time per packet (arrival -> reply sent), the controller's
// round trip (state sent -> reply arrived), late cycles and wrong-IPOC replies as the controller counted
// them, and the tracking error.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <thread>

#include "tipgrasp/apps/hardware_commands.hpp"
#include "tipgrasp/robot_io/rsi_arm.hpp"
#include "tipgrasp/robot_io/rsi_simulator.hpp"

using namespace tipgrasp;
using namespace tipgrasp::robot_io;

int main(int argc, char** argv) {
  double seconds = 60.0, cycle = 0.004;
  int load = 0;
  bool realtime = true;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--no-realtime")
      realtime = false;
    else if (k == "--seconds" && has_value)
      seconds = std::stod(argv[++i]);
    else if (k == "--cycle" && has_value)
      cycle = std::stod(argv[++i]);
    else if (k == "--load" && has_value)
      load = std::stoi(argv[++i]);
  }
  std::vector<pid_t> spinners;
  for (int i = 0; i < load; ++i) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      volatile double x = 1.0;
      while (true) x = std::sqrt(x + 1.0);
    }
    spinners.push_back(pid);
  }
  const auto arm = kinematics::ArmModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/arms/kr5/kr5.urdf");
  auto pc = std::make_unique<UdpSocket>("127.0.0.1", 0);
  UdpSocket controller("127.0.0.1", 0);
  controller.setPeer("127.0.0.1", pc->port());
  RsiSimulatorOptions so;
  so.cycle_s = cycle;
  so.duration_s = seconds;
  so.late_limit = 1 << 30;  // count, never stop
  so.wait_for_pc = true;
  so.realtime_priority = realtime;    // the PC starts after the controller here: count from its first reply
  for (int k = 0; k < 6; ++k) so.max_speed[k] = arm.velocityLimits()[k] * 180.0 / M_PI;
  RsiSimulator sim(controller, so);
  std::atomic<bool> stop{false};
  std::string why;
  std::thread sim_thread([&] { why = sim.run(stop); });
  RsiArmOptions ao;
  ao.cycle_s = cycle;
  ao.realtime_priority = realtime;
  RsiArm rsi(std::move(pc), arm, ao);
  if (!rsi.connect(2.0).ok()) return 1;
  const Eigen::VectorXd a = arm.homeConfiguration();
  Eigen::VectorXd b = a;
  b.array() += 10.0 * M_PI / 180.0;
  double tracking = 0.0;
  long follows = 0;
  for (bool out = true; true; out = !out) {
    const auto r =
        rsi.follow(kinematics::JointTrajectory(kinematics::JointPath({out ? a : b, out ? b : a}),
                                               0.5 * arm.velocityLimits(), 0.25 * arm.accelerationLimits()),
                   1.0);
    if (!r.ok()) break;  // the controller's duration ended
    tracking = std::max(tracking, rsi.lastTrace().max_tracking_error);
    ++follows;
  }
  sim_thread.join();
  const auto pc_latency = rsi.replyLatencies();
  rsi.disconnect();
  for (const pid_t pid : spinners) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  std::vector<double> round_trip;
  long late = 0;
  Json late_at = Json::array();  // the first late cycles' times, s since the controller's start
  bool answered_once = false;
  for (const auto& c : sim.cycles()) {
    if (c.reply_s >= 0.0) round_trip.push_back(c.reply_s);
    answered_once |= c.answered;
    if (answered_once && !c.answered) {
      ++late;
      if (late_at.size() < 10) late_at.push_back(c.t);
    }
  }
  std::cout << Json{{"seconds", seconds},
                    {"cycle_s", cycle},
                    {"load_processes", load},
                    {"cycles", sim.cycles().size()},
                    {"late", late},
                    {"late_at_s", late_at},
                    {"wrong_ipoc", sim.wrongIpoc()},
                    {"pc_processing_ms", apps::latencySummary(pc_latency)},
                    {"round_trip_ms", apps::latencySummary(round_trip)},
                    {"follows", follows},
                    {"max_tracking_error_deg", tracking * 180.0 / M_PI},
                    {"controller", why},
                    {"realtime_requested", realtime},
                    {"pc_loop_sched_fifo", rsi.realtimeGranted()},
                    {"pc_stale_packets_skipped", rsi.stalePackets()}}
                   .dump(2)
            << "\n";
  return 0;
}

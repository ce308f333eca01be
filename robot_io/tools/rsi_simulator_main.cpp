// tipgrasp-rsi-simulator: a simulated KUKA controller running RSI, sending to the PC's address every cycle
// (docs/hardware.md). Prints "sending to udp://PC from udp://SELF" on its first line of stdout and, when
// RSI ends, one JSON line with why and the counts; with --record, every cycle's actual angles as CSV.
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"
#include "tipgrasp/robot_io/rsi_simulator.hpp"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}

const char* kUsage =
    "usage: tipgrasp-rsi-simulator --pc HOST:PORT [--cycle S] [--kr-c2] [--start A1,..,A6] [--arm URDF]\n"
    "                              [--fault SPEC]... [--late-limit N] [--empty-first] [--wait-for-pc]\n"
    "                              [--monitor DEG]\n"
    "                              [--duration S]\n"
    "                              [--record FILE]\n"
    "  --pc HOST:PORT  where the PC side listens (a loopback address in tests)\n"
    "  --cycle S       0.004 (IPO_FAST, default) or 0.012 (IPO); --kr-c2: IPOC +1 per cycle\n"
    "  --start ...     the pose at RSI's start, deg (0,-90,90,0,90,0)\n"
    "  --arm URDF      the arm whose velocity limits the corrections obey (the bundled KR5)\n"
    "  --fault SPEC    drop, garble or missing, with :after=S (s after RSI's start)\n"
    "  --wait-for-pc   count late replies only once the PC has answered once\n"
    "  --monitor DEG   the correction monitor (AXISCORRMON), deg (90)\n"
    "  --record FILE   t,ipoc,answered,A1..A6 of every cycle\n";

tipgrasp::robot_io::rsi::AxisDegrees parseAxes(const std::string& text) {
  tipgrasp::robot_io::rsi::AxisDegrees out{};
  std::size_t at = 0;
  for (int k = 0; k < 6; ++k) {
    const auto comma = text.find(',', at);
    const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    std::size_t used = 0;
    out[k] = std::stod(item, &used);
    if (used != item.size() || !std::isfinite(out[k]) || (k < 5) == (comma == std::string::npos))
      throw tipgrasp::InvalidArgument("--start: expected six angles A1,..,A6 in degrees, got '" + text + "'");
    at = comma + 1;
  }
  return out;
}

void writeRecord(const std::string& path, const tipgrasp::robot_io::RsiSimulator& sim) {
  std::ofstream out(path);
  out << "t,ipoc,answered,A1,A2,A3,A4,A5,A6\n";
  out.precision(10);
  for (const auto& c : sim.cycles()) {
    out << c.t << ',' << c.ipoc << ',' << (c.answered ? 1 : 0);
    for (const double a : c.actual) out << ',' << a;
    out << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    tipgrasp::robot_io::RsiSimulatorOptions o;
    std::string pc, record, arm = std::string(TIPGRASP_DATA_DIR) + "/arms/kr5/kr5.urdf";
    for (int i = 1; i < argc; ++i) {
      const std::string k = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw tipgrasp::InvalidArgument(k + ": expected a value, got the end of the line");
        return argv[++i];
      };
      if (k == "--pc")
        pc = value();
      else if (k == "--cycle")
        o.cycle_s = std::stod(value());
      else if (k == "--kr-c2")
        o.ipoc_counts_cycles = true;
      else if (k == "--start")
        o.start = parseAxes(value());
      else if (k == "--arm")
        arm = value();
      else if (k == "--fault")
        o.faults.push_back(tipgrasp::robot_io::parseRsiFault(value()));
      else if (k == "--late-limit")
        o.late_limit = std::stoi(value());
      else if (k == "--empty-first")
        o.empty_first = true;
      else if (k == "--monitor")
        o.monitor_deg = std::stod(value());
      else if (k == "--wait-for-pc")
        o.wait_for_pc = true;
      else if (k == "--duration")
        o.duration_s = std::stod(value());
      else if (k == "--record")
        record = value();
      else if (k == "--help" || k == "-h") {
        std::cout << kUsage;
        return 0;
      } else {
        throw tipgrasp::InvalidArgument("unknown option '" + k + "'\n" + kUsage);
      }
    }
    const auto spec = tipgrasp::robot_io::parsePortSpec("udp://" + pc, "--pc");
    const auto model = tipgrasp::kinematics::ArmModel::fromUrdfFile(arm);
    for (int k = 0; k < 6 && k < model.numJoints(); ++k)
      o.max_speed[k] = model.velocityLimits()[k] * 180.0 / M_PI;
    tipgrasp::robot_io::UdpSocket socket(spec.host.front() == '[' ? "::1" : "127.0.0.1", 0);
    socket.setPeer(spec.host, spec.port);
    std::cout << "sending to udp://" << pc << " from " << socket.address() << std::endl;
    tipgrasp::robot_io::RsiSimulator sim(socket, o);
    const std::string why = sim.run(g_stop);
    if (!record.empty()) writeRecord(record, sim);
    std::cout << tipgrasp::Json{{"why", why},
                                {"cycles", sim.cycles().size()},
                                {"late", sim.late()},
                                {"wrong_ipoc", sim.wrongIpoc()},
                                {"malformed", sim.malformed()}}
                     .dump()
              << std::endl;
    return why.rfind("rsi stopped", 0) == 0 ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "tipgrasp-rsi-simulator: " << e.what() << "\n";
    return 2;
  }
}

// tipgrasp-sdh-emulator: an emulated Schunk SDH on a TCP port or a pseudo-terminal, with injected faults
// (docs/hardware.md). Prints "listening <port>" on its first line of stdout, then serves until SIGINT or
// SIGTERM (or, with --once, until its first client goes).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include "tipgrasp/robot_io/sdh_emulator.hpp"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}

const char* kUsage =
    "usage: tipgrasp-sdh-emulator [--tcp HOST:PORT | --pty] [--fault SPEC]... [--block AXIS:DEG]...\n"
    "                             [--no-crc] [--temperature C] [--latency S] [--once]\n"
    "  --tcp HOST:PORT  listen there (default 127.0.0.1:0, a free port); --pty: a pseudo-terminal instead\n"
    "  --fault SPEC     KIND[:axis=A,move=N,after=S,delay=S], KIND one of stall, drop, garble,\n"
    "                   over_temperature, slow; begins S s after the N-th 'm' (N=0: after start)\n"
    "  --block AXIS:DEG something in the axis's way at DEG (it stops there, 'blocked')\n"
    "  --no-crc         binary frames without the CRC16 (TCP); --temperature: the motors' C (38)\n"
    "  --latency S      the firmware's reply time (0.001); --once: exit when the first client goes\n";

struct Args {
  std::string host = "127.0.0.1";
  int port = 0;
  bool pty = false, once = false;
  tipgrasp::robot_io::SdhEmulatorOptions options;
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw tipgrasp::InvalidArgument(k + ": expected a value, got the end of the line");
      return argv[++i];
    };
    if (k == "--tcp") {
      const std::string v = value();
      const auto colon = v.rfind(':');
      if (colon == std::string::npos)
        throw tipgrasp::InvalidArgument("--tcp: expected HOST:PORT, got '" + v + "'");
      a.host = v.substr(0, colon);
      a.port = std::stoi(v.substr(colon + 1));
    } else if (k == "--pty") {
      a.pty = true;
    } else if (k == "--fault") {
      a.options.faults.push_back(tipgrasp::robot_io::parseSdhFault(value()));
    } else if (k == "--block") {
      a.options.blocks.push_back(tipgrasp::robot_io::parseAxisBlock(value()));
    } else if (k == "--no-crc") {
      a.options.binary_crc = false;
    } else if (k == "--temperature") {
      a.options.temperature_c = std::stod(value());
    } else if (k == "--latency") {
      a.options.reply_latency_s = std::stod(value());
    } else if (k == "--once") {
      a.once = true;
    } else if (k == "--help" || k == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      throw tipgrasp::InvalidArgument("unknown option '" + k + "'\n" + kUsage);
    }
  }
  return a;
}

int servePty(tipgrasp::robot_io::SdhEmulator& emulator) {
  tipgrasp::robot_io::PseudoTerminal pty;
  auto master = pty.takeMaster();
  std::cout << "listening serial:" << pty.slavePath() << std::endl;
  const std::string why = tipgrasp::robot_io::serveSdh(emulator, *master, g_stop, false);
  std::cerr << "sdh emulator: " << why << " after " << emulator.commandsAnswered() << " commands, "
            << emulator.movesStarted() << " moves\n";
  return 0;
}

int serveTcp(tipgrasp::robot_io::SdhEmulator& emulator, const Args& a) {
  tipgrasp::robot_io::TcpListener listener(a.host, a.port);
  std::cout << "listening " << listener.address() << std::endl;
  while (!g_stop) {
    auto link = listener.accept(0.05);
    if (!link) continue;
    const std::string why = tipgrasp::robot_io::serveSdh(emulator, *link, g_stop, true);
    std::cerr << "sdh emulator: connection " << why << " after " << emulator.commandsAnswered()
              << " commands, " << emulator.movesStarted() << " moves\n";
    link.reset();
    if (why == "dropped") {  // the hand is gone: accept nothing more
      while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (a.once) break;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    const Args a = parseArgs(argc, argv);
    tipgrasp::robot_io::SdhEmulator emulator(a.options);
    return a.pty ? servePty(emulator) : serveTcp(emulator, a);
  } catch (const std::exception& e) {
    std::cerr << "tipgrasp-sdh-emulator: " << e.what() << "\n";
    return 2;
  }
}

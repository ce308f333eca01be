#pragma once
// Emulated devices served by threads of a test, on transports the test creates: the SDH on a
// pseudo-terminal or a TCP port of 127.0.0.1, the KUKA controller sending RSI to a UDP port of 127.0.0.1.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "tipgrasp/robot_io/rsi_simulator.hpp"
#include "tipgrasp/robot_io/sdh_emulator.hpp"

namespace tipgrasp::robot_io::test {

// An emulated hand served by a thread, on a pseudo-terminal or a TCP port of 127.0.0.1.
class EmulatedHand {
 public:
  EmulatedHand(bool tcp, SdhEmulatorOptions options = {})
      : emulator_(std::move(options)), started_(std::chrono::steady_clock::now()) {
    if (tcp) {
      listener_ = std::make_unique<TcpListener>("127.0.0.1", 0);
      port_ = listener_->address();
      thread_ = std::thread([this] {
        std::unique_ptr<ByteStream> link;
        while (!link && !stop_) link = listener_->accept(0.01);
        if (link) why_ = serveSdh(emulator_, *link, stop_, true);
      });
    } else {
      pty_ = std::make_unique<PseudoTerminal>();
      port_ = "serial:" + pty_->slavePath();
      master_ = pty_->takeMaster();
      thread_ = std::thread([this] { why_ = serveSdh(emulator_, *master_, stop_, false); });
    }
  }
  ~EmulatedHand() { finish(); }
  /// Stops serving; the emulator may be inspected from then on.
  const SdhEmulator& finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return emulator_;
  }
  const std::string& port() const { return port_; }
  /// When serving began: the emulator's time 0, about.
  std::chrono::steady_clock::time_point started() const { return started_; }

 private:
  SdhEmulator emulator_;
  std::chrono::steady_clock::time_point started_;
  std::unique_ptr<TcpListener> listener_;
  std::unique_ptr<PseudoTerminal> pty_;
  std::unique_ptr<ByteStream> master_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string port_, why_;
};

// A simulated controller sending to `pc_port` of 127.0.0.1 from its own thread.
class EmulatedController {
 public:
  EmulatedController(int pc_port, RsiSimulatorOptions options) : started_(std::chrono::steady_clock::now()) {
    socket_.setPeer("127.0.0.1", pc_port);
    simulator_ = std::make_unique<RsiSimulator>(socket_, std::move(options));
    thread_ = std::thread([this] { why_ = simulator_->run(stop_); });
  }
  ~EmulatedController() { finish(); }
  /// Stops the controller; its record may be read from then on.
  const RsiSimulator& finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return *simulator_;
  }
  const std::string& why() const { return why_; }
  /// When the controller began to send (its faults' times count from then, about).
  std::chrono::steady_clock::time_point started() const { return started_; }

 private:
  std::chrono::steady_clock::time_point started_;
  UdpSocket socket_{"127.0.0.1", 0};
  std::unique_ptr<RsiSimulator> simulator_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string why_;
};

}  // namespace tipgrasp::robot_io::test

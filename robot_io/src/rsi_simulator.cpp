#include "tipgrasp/robot_io/rsi_simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "detail/realtime.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point at(Clock::time_point t0, double s) {
  return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

const char* toString(RsiFault::Kind kind) {
  switch (kind) {
    case RsiFault::Kind::Drop:
      return "drop";
    case RsiFault::Kind::Garble:
      return "garble";
    case RsiFault::Kind::Missing:
      return "missing";
  }
  return "unknown";
}

RsiFault parseRsiFault(const std::string& text) {
  const std::string expected = "drop, garble or missing, then optionally :after=S (s after RSI's start)";
  RsiFault f;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (kind == "drop")
    f.kind = RsiFault::Kind::Drop;
  else if (kind == "garble")
    f.kind = RsiFault::Kind::Garble;
  else if (kind == "missing")
    f.kind = RsiFault::Kind::Missing;
  else
    throw InvalidArgument(describeMismatch("--fault", expected, "'" + text + "'"));
  if (colon == std::string::npos) return f;
  const std::string rest = text.substr(colon + 1);
  std::size_t used = 0;
  double v = -1.0;
  try {
    if (rest.rfind("after=", 0) == 0) v = std::stod(rest.substr(6), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (rest.rfind("after=", 0) != 0 || used != rest.size() - 6 || !(v >= 0.0) || !std::isfinite(v))
    throw InvalidArgument(describeMismatch("--fault " + text, "after=S with S >= 0", "'" + rest + "'"));
  f.after_s = v;
  return f;
}

RsiSimulator::RsiSimulator(UdpSocket& socket, RsiSimulatorOptions options)
    : socket_(&socket), options_(std::move(options)) {
  requireOption(options_.cycle_s > 0.0, "RsiSimulatorOptions.cycle_s", "> 0 s", options_.cycle_s);
  requireOption(options_.late_limit >= 1, "RsiSimulatorOptions.late_limit", ">= 1", options_.late_limit);
  requireOption(options_.monitor_deg > 0.0, "RsiSimulatorOptions.monitor_deg", "> 0 deg",
                options_.monitor_deg);
  for (const double v : options_.max_speed)
    requireOption(v > 0.0, "RsiSimulatorOptions.max_speed", "> 0 deg/s", v);
}

void RsiSimulator::sendState(double elapsed, const rsi::RobotState& state) {
  bool garble = false, missing = false;
  for (const auto& f : options_.faults) {
    if (elapsed < f.after_s) continue;
    garble |= f.kind == RsiFault::Kind::Garble;
    missing |= f.kind == RsiFault::Kind::Missing;
  }
  std::string packet = rsi::formatRobotState(state);
  if (missing) {
    const auto i = packet.find("<IPOC>");
    packet.erase(i, packet.find("</IPOC>") + 7 - i);
  }
  if (garble) packet.resize(packet.size() / 2);
  socket_->send(packet);
}

// Waits until deadline_s (since the epoch of steady_clock) for a reply with this IPOC; counts the others.
bool RsiSimulator::awaitReply(std::uint64_t ipoc, double deadline_s, rsi::SensorCorrection& reply) {
  char buf[2048];
  while (true) {
    const double left = deadline_s - std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    if (left <= 0.0) return false;
    const std::size_t n = socket_->receive(buf, sizeof buf, left);
    if (n == 0) return false;
    std::string error;
    const auto parsed = rsi::parseSensorCorrection(std::string_view(buf, n), &error);
    if (!parsed) {
      ++malformed_;
      continue;
    }
    if (parsed->ipoc != ipoc) {
      ++wrong_ipoc_;
      continue;
    }
    reply = *parsed;
    return true;
  }
}

std::string RsiSimulator::run(const std::atomic<bool>& stop) {
  try {
    return runCycles(stop);
  } catch (const LinkError& e) {
    return std::string("link error: ") + e.what();
  }
}

std::string RsiSimulator::runCycles(const std::atomic<bool>& stop) {
  if (options_.realtime_priority) detail::requestRealtimePriority(90);
  const auto t0 = Clock::now();
  if (options_.empty_first) socket_->send("<Rob></Rob>");
  rsi::AxisDegrees actual = options_.start;
  std::uint64_t ipoc = 4242;
  const std::uint64_t ipoc_step =
      options_.ipoc_counts_cycles ? 1 : static_cast<std::uint64_t>(std::llround(options_.cycle_s * 1000.0));
  for (long k = 0; !stop.load(); ++k) {
    const double elapsed = static_cast<double>(k) * options_.cycle_s;
    if (options_.duration_s > 0.0 && elapsed >= options_.duration_s) return "duration";
    for (const auto& f : options_.faults)
      if (f.kind == RsiFault::Kind::Drop && elapsed >= f.after_s) return "dropped";
    std::this_thread::sleep_until(at(t0, elapsed));
    const auto sent = Clock::now();
    sendState(elapsed, {actual, actual, late_, ipoc});
    rsi::SensorCorrection reply;
    const double deadline =
        std::chrono::duration<double>(at(t0, elapsed + options_.cycle_s).time_since_epoch()).count();
    RsiCycle cycle{elapsed, ipoc, actual, awaitReply(ipoc, deadline, reply)};
    if (cycle.answered) cycle.reply_s = std::chrono::duration<double>(Clock::now() - sent).count();
    answered_once_ |= cycle.answered;
    if (!cycle.answered) {
      if (answered_once_ || !options_.wait_for_pc) ++late_;
    } else {
      for (int a = 0; a < rsi::kNumAxes; ++a) {
        if (std::abs(reply.correction[a]) > options_.monitor_deg) {
          cycles_.push_back(cycle);
          return "rsi stopped: correction A" + std::to_string(a + 1) + " = " +
                 formatValue(reply.correction[a]) + " deg beyond the monitor " +
                 formatValue(options_.monitor_deg) + " deg";
        }
        const double step = options_.start[a] + reply.correction[a] - actual[a];
        const double max_step = options_.max_speed[a] * options_.cycle_s;
        actual[a] += std::clamp(step, -max_step, max_step);
      }
    }
    cycle.actual = actual;
    cycles_.push_back(cycle);
    if (late_ >= options_.late_limit)
      return "rsi stopped: " + std::to_string(late_) + " late replies (Stop by $CORRECTION function)";
    ipoc += ipoc_step;
  }
  return "stopped";
}

}  // namespace tipgrasp::robot_io

#include "tipgrasp/robot_io/sdh_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

constexpr int kErrorRefused = 1;  // the emulator's code for an unknown or refused command
constexpr double kHotTemperature = 75.0;

double parseKeyNumber(const std::string& key, const std::string& value, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(v))
    throw InvalidArgument(
        describeMismatch("--fault " + text, key + "=<number>", "'" + key + "=" + value + "'"));
  return v;
}

void requireWhole(double v, double lo, double hi, const std::string& what, const std::string& text) {
  if (v != std::floor(v) || v < lo || v > hi)
    throw InvalidArgument(describeMismatch(
        "--fault " + text, what + " an integer in [" + formatValue(lo) + ", " + formatValue(hi) + "]",
        formatValue(v)));
}

}  // namespace

const char* toString(SdhFault::Kind kind) {
  switch (kind) {
    case SdhFault::Kind::Stall:
      return "stall";
    case SdhFault::Kind::Drop:
      return "drop";
    case SdhFault::Kind::Garble:
      return "garble";
    case SdhFault::Kind::OverTemperature:
      return "over_temperature";
    case SdhFault::Kind::Slow:
      return "slow";
  }
  return "unknown";
}

SdhFault parseSdhFault(const std::string& text) {
  const std::string expected =
      "stall, drop, garble, over_temperature or slow, then :key=value,... (axis, move, "
      "after, delay)";
  SdhFault f;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  static const std::map<std::string, SdhFault::Kind> kinds{
      {"stall", SdhFault::Kind::Stall},
      {"drop", SdhFault::Kind::Drop},
      {"garble", SdhFault::Kind::Garble},
      {"over_temperature", SdhFault::Kind::OverTemperature},
      {"slow", SdhFault::Kind::Slow}};
  const auto k = kinds.find(kind);
  if (k == kinds.end()) throw InvalidArgument(describeMismatch("--fault", expected, "'" + text + "'"));
  f.kind = k->second;
  std::string rest = colon == std::string::npos ? "" : text.substr(colon + 1);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InvalidArgument(describeMismatch("--fault " + text, "key=value", "'" + item + "'"));
    const std::string key = item.substr(0, eq);
    const double v = parseKeyNumber(key, item.substr(eq + 1), text);
    if (key == "axis") {
      requireWhole(v, 0, sdh::kNumAxes - 1, "axis", text);
      f.axis = static_cast<int>(v);
    } else if (key == "move") {
      requireWhole(v, 0, 1000, "move", text);
      f.move = static_cast<int>(v);
    } else if (key == "after") {
      requireOption(v >= 0.0, "--fault " + text + " after", ">= 0 s", v);
      f.after_s = v;
    } else if (key == "delay") {
      requireOption(v > 0.0, "--fault " + text + " delay", "> 0 s", v);
      f.delay_s = v;
    } else {
      throw InvalidArgument(
          describeMismatch("--fault " + text, "a key axis, move, after or delay", "'" + key + "'"));
    }
  }
  return f;
}

AxisBlock parseAxisBlock(const std::string& text) {
  const auto colon = text.find(':');
  AxisBlock b;
  try {
    std::size_t used = 0;
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    b.axis = std::stoi(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("axis");
    const std::string deg = text.substr(colon + 1);
    b.angle_deg = std::stod(deg, &used);
    if (used != deg.size() || !std::isfinite(b.angle_deg)) throw std::invalid_argument("angle");
  } catch (const std::exception&) {
    throw InvalidArgument(
        describeMismatch("--block", "AXIS:DEG (an axis 0..6 and an angle in degrees)", "'" + text + "'"));
  }
  if (b.axis < 0 || b.axis >= sdh::kNumAxes)
    throw InvalidArgument(describeMismatch("--block", "an axis 0..6", "'" + text + "'"));
  return b;
}

SdhEmulator::SdhEmulator(SdhEmulatorOptions options) : options_(std::move(options)) {
  vlim_ = kMaxVelocity;
  alim_ = kMaxAcceleration;
  accel_ = kMaxAcceleration;
  fault_active_.assign(options_.faults.size(), false);
}

double SdhEmulator::replyDelay() const {
  return options_.reply_latency_s + delay_;
}

sdh::AxisState SdhEmulator::axisState(int k) const {
  if (!power_[k]) return sdh::AxisState::Disabled;
  if (moving_[k]) return sdh::AxisState::Positioning;
  if (blocked_[k])
    return target_[k] >= pos_[k] ? sdh::AxisState::BlockedForward : sdh::AxisState::BlockedBackward;
  return sdh::AxisState::Idle;
}

void SdhEmulator::advance(double dt) {
  if (!(dt > 0.0)) return;
  time_ += dt;
  for (std::size_t i = 0; i < options_.faults.size(); ++i) {
    const auto& f = options_.faults[i];
    if (fault_active_[i] || moves_ < f.move) continue;
    const double start = f.move == 0 ? 0.0 : move_times_[static_cast<std::size_t>(f.move - 1)];
    if (time_ < start + f.after_s) continue;
    fault_active_[i] = true;
    fault_onsets_.push_back(time_);
    switch (f.kind) {
      case SdhFault::Kind::Stall:
        stalled_[f.axis] = true;
        break;
      case SdhFault::Kind::Drop:
        dropped_ = true;
        break;
      case SdhFault::Kind::Garble:
        garbling_ = true;
        break;
      case SdhFault::Kind::OverTemperature:
        hot_ = true;
        for (int k = 0; k < sdh::kNumAxes; ++k) power_[k] = moving_[k] = false, vel_[k] = 0.0;
        break;
      case SdhFault::Kind::Slow:
        delay_ = std::max(delay_, f.delay_s);
        break;
    }
  }
  for (int k = 0; k < sdh::kNumAxes; ++k) stepAxis(k, dt);
}

namespace {

// Distance and speed at time tau into a rest-to-rest trapezoid over d at speed v, acceleration a.
std::pair<double, double> trapezoid(double d, double v, double a, double tau) {
  const double vp = std::min(v, std::sqrt(a * d));  // the peak: v, or lower for a short move (a triangle)
  const double t1 = vp / a, tc = d / vp - vp / a, total = 2.0 * t1 + tc;
  if (tau <= 0.0) return {0.0, 0.0};
  if (tau < t1) return {0.5 * a * tau * tau, a * tau};
  if (tau < t1 + tc) return {0.5 * a * t1 * t1 + vp * (tau - t1), vp};
  if (tau < total) return {d - 0.5 * a * (total - tau) * (total - tau), a * (total - tau)};
  return {d, 0.0};
}

}  // namespace

void SdhEmulator::stepAxis(int k, double /*dt*/) {
  if (!moving_[k] || !power_[k]) return;
  if (stalled_[k]) {
    vel_[k] = 0.0;
    return;
  }
  const auto& p = profile_of_[k];
  const auto [s, v] = trapezoid(p.distance, p.speed, p.acceleration, time_ - p.t0);
  const double next = p.from + p.direction * s;
  for (const auto& b : options_.blocks) {
    if (b.axis != k || std::abs(p.from + p.direction * p.distance - b.angle_deg) < 1e-9) continue;
    const double along = (b.angle_deg - p.from) * p.direction;  // the block's distance along the move
    if (along > 0.0 && s >= along) {
      pos_[k] = b.angle_deg;
      vel_[k] = 0.0;
      moving_[k] = false;
      blocked_[k] = true;
      return;
    }
  }
  pos_[k] = s >= p.distance ? target_[k] : next;
  vel_[k] = p.direction * v;
  if (s >= p.distance) {
    vel_[k] = 0.0;
    moving_[k] = false;
  }
}

void SdhEmulator::startMove() {
  ++moves_;
  move_times_.push_back(time_);
  for (int k = 0; k < sdh::kNumAxes; ++k) {
    blocked_[k] = false;
    const double e = target_[k] - pos_[k];
    const double speed = std::min(speed_[k], vlim_[k]);
    moving_[k] = power_[k] && std::abs(e) > 1e-9;
    // A move starts from rest where the axis is (a new `m` while moving restarts the profile).
    profile_of_[k] = {pos_[k],
                      e >= 0.0 ? 1.0 : -1.0,
                      std::abs(e),
                      std::max(speed, 1e-12),
                      std::max(std::min(accel_[k], alim_[k]), 1e-6),
                      time_};
  }
}

std::vector<double> SdhEmulator::axisQuantity(const std::string& name) const {
  std::vector<double> v(sdh::kNumAxes, 0.0);
  for (int k = 0; k < sdh::kNumAxes; ++k) {
    if (name == "p")
      v[k] = target_[k];
    else if (name == "pos" || name == "tpap")
      v[k] = pos_[k];
    else if (name == "v")
      v[k] = speed_[k];
    else if (name == "vel" || name == "rvel" || name == "tvav")
      v[k] = vel_[k];
    else if (name == "a")
      v[k] = accel_[k];
    else if (name == "state")
      v[k] = static_cast<double>(axisState(k));
    else if (name == "power")
      v[k] = power_[k] ? 1.0 : 0.0;
    else if (name == "vlim")
      v[k] = vlim_[k];
    else if (name == "alim")
      v[k] = alim_[k];
    else if (name == "ilim" || name == "igrip" || name == "ihold")
      v[k] = 0.5;
  }
  return v;
}

// Applies an assignment to an axis quantity; the error text if refused.
std::optional<std::string> SdhEmulator::setQuantity(const sdh::Command& c) {
  const bool one = c.axis.has_value();
  if (c.values.size() != (one ? 1u : static_cast<std::size_t>(sdh::kNumAxes))) return "wrong value count";
  const bool motion =
      c.name == "p" || c.name == "tpap" || c.name == "v" || c.name == "tvav" ||
      (c.name == "power" && std::any_of(c.values.begin(), c.values.end(), [](double x) { return x != 0.0; }));
  if (hot_ && motion) return "over temperature";
  for (std::size_t i = 0; i < c.values.size(); ++i) {
    const int k = one ? *c.axis : static_cast<int>(i);
    const double x = c.values[i];
    if (c.name == "p" || c.name == "tpap") {
      target_[k] = std::clamp(x, kMinAngle[k], kMaxAngle[k]);
    } else if (c.name == "v" || c.name == "tvav") {
      if (x < 0.0 && controller_ == 0) return "negative velocity in the pose controller";
      speed_[k] = std::min(std::abs(x), vlim_[k]);
    } else if (c.name == "a") {
      accel_[k] = std::clamp(std::abs(x), 0.0, alim_[k]);
    } else if (c.name == "power") {
      power_[k] = x != 0.0;
      if (!power_[k]) moving_[k] = false, vel_[k] = 0.0;
    } else if (c.name == "ilim" || c.name == "igrip" || c.name == "ihold") {
      // currents are accepted and not modelled
    } else {
      return "not settable";
    }
  }
  return std::nullopt;
}

std::string SdhEmulator::answer(const sdh::Command& c) {
  static const char* kAxisQuantities[] = {"p",     "tpap",  "v",    "tvav", "a",    "pos",   "vel",  "rvel",
                                          "state", "power", "vlim", "alim", "ilim", "igrip", "ihold"};
  const bool axis_quantity = std::any_of(std::begin(kAxisQuantities), std::end(kAxisQuantities),
                                         [&](const char* n) { return c.name == n; });
  if (axis_quantity) {
    if (c.assignment) {
      if (const auto refused = setQuantity(c))
        return sdh::formatErrorReply(*refused == "over temperature" ? sdh::kErrorOverTemperature
                                                                    : kErrorRefused);
    }
    const auto v = axisQuantity(c.name);
    if (c.axis) return sdh::formatValuesReply(c.name, c.axis, {v[*c.axis]});
    return sdh::formatValuesReply(c.name, std::nullopt, v);
  }
  if (c.axis) return sdh::formatErrorReply(kErrorRefused);
  if (c.name == "m" || c.name == "get_duration") {
    if (c.name == "m" && hot_) return sdh::formatErrorReply(sdh::kErrorOverTemperature);
    double duration = 0.0;
    for (int k = 0; k < sdh::kNumAxes; ++k) {
      const double speed = std::min(speed_[k], vlim_[k]);
      const double d = std::abs(target_[k] - pos_[k]);
      if (d > 1e-9) duration = std::max(duration, speed > 0.0 ? d / speed : 1e9);
    }
    if (c.name == "m") startMove();
    return sdh::formatValuesReply(c.name, std::nullopt, {duration});
  }
  if (c.name == "stop") {
    for (int k = 0; k < sdh::kNumAxes; ++k) moving_[k] = false, vel_[k] = 0.0, target_[k] = pos_[k];
    return sdh::formatValuesReply(c.name, std::nullopt, {0.0});
  }
  if (c.name == "temp") {
    std::vector<double> t(sdh::kNumAxes + 2, options_.temperature_c);
    if (hot_) std::fill(t.begin(), t.begin() + sdh::kNumAxes, kHotTemperature);
    return sdh::formatValuesReply(c.name, std::nullopt, t);
  }
  if (c.name == "con" || c.name == "vp") {
    int& v = c.name == "con" ? controller_ : profile_;
    if (c.assignment) {
      if (c.values.size() != 1 || c.values[0] < 0 || c.values[0] > 2)
        return sdh::formatErrorReply(kErrorRefused);
      v = static_cast<int>(c.values[0]);
    }
    return sdh::formatValuesReply(c.name, std::nullopt, {static_cast<double>(v)});
  }
  if (c.assignment) return sdh::formatErrorReply(kErrorRefused);
  if (c.name == "ver") return "VER=0.0.3.3\r\n";
  if (c.name == "ver_date") return "VER_DATE=emulated\r\n";
  if (c.name == "id") return "ID=0\r\n";
  if (c.name == "sn") return "SN=tipgrasp-sdh-emulator\r\n";
  if (c.name == "soc") return "SOC=emulated\r\n";
  if (c.name == "numaxis") return "NUMAXIS=7\r\n";
  return sdh::formatErrorReply(kErrorRefused);
}

std::string SdhEmulator::handleLine(std::string_view line) {
  std::string error;
  const auto c = sdh::parseCommand(line, &error);
  std::string reply;
  if (c)
    reply = answer(*c);
  else if (!error.empty())
    reply = sdh::formatErrorReply(kErrorRefused);
  if (reply.empty()) return reply;
  ++answered_;
  if (garbling_ && reply.size() > 2) {
    std::reverse(reply.begin(), reply.end() - 2);
    std::replace(reply.begin(), reply.end(), '=', '?');
  }
  return reply;
}

std::vector<std::uint8_t> SdhEmulator::handleBinary(const sdh::BinaryFrame& request) {
  const std::string name = sdh::binaryCommandName(request.code);
  sdh::Command c;
  c.name = name;
  if (request.values) {
    c.assignment = true;
    c.values.assign(request.values->begin(), request.values->end());
  }
  std::uint8_t status = 0;
  sdh::AxisValues values{};
  if (name.empty()) {
    status = kErrorRefused;
  } else {
    const std::string reply = answer(c);
    const auto parsed = sdh::parseReply(reply);
    if (parsed.kind == sdh::Reply::Kind::Error) status = static_cast<std::uint8_t>(parsed.error_code);
    if (parsed.values)
      for (std::size_t k = 0; k < values.size() && k < parsed.values->size(); ++k)
        values[k] = static_cast<float>((*parsed.values)[k]);
  }
  ++answered_;
  auto out = sdh::encodeResponse(request.code, status, values, options_.binary_crc);
  if (garbling_) out[out.size() / 2] ^= 0x5A;
  return out;
}

}  // namespace tipgrasp::robot_io

#include "tipgrasp/robot_io/sdh_protocol.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tipgrasp::robot_io::sdh {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// A finite number that is the whole of `s` (after trimming), or null.
std::optional<double> parseNumber(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::vector<double>> parseList(std::string_view s) {
  std::vector<double> out;
  while (true) {
    const auto comma = s.find(',');
    const auto v = parseNumber(s.substr(0, comma));
    if (!v) return std::nullopt;
    out.push_back(*v);
    if (comma == std::string_view::npos) return out;
    s.remove_prefix(comma + 1);
  }
}

// "name" or "name(i)" before '=' (or the whole line): the name and the axis. False if malformed.
bool parseHead(std::string_view head, bool lower, std::string& name, std::optional<int>& axis) {
  std::size_t i = 0;
  while (i < head.size() && (std::isalnum(static_cast<unsigned char>(head[i])) || head[i] == '_')) ++i;
  if (i == 0) return false;
  for (std::size_t k = 0; k < i; ++k) {
    const char c = head[k];
    if (std::isalpha(static_cast<unsigned char>(c)) && (lower ? !std::islower(c) : !std::isupper(c)))
      return false;
  }
  if (!std::isalpha(static_cast<unsigned char>(head[0]))) return false;
  name.assign(head.substr(0, i));
  if (i == head.size()) return true;
  if (head[i] != '(' || head.back() != ')') return false;
  const auto inner = head.substr(i + 1, head.size() - i - 2);
  int a = 0;
  const auto [end, ec] = std::from_chars(inner.data(), inner.data() + inner.size(), a);
  if (inner.empty() || ec != std::errc() || end != inner.data() + inner.size() || a < 0 || a >= kNumAxes)
    return false;
  axis = a;
  return true;
}

std::string formatNumber(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void putFloat(std::vector<std::uint8_t>& out, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(bits >> (8 * k)));
}

float getFloat(const std::uint8_t* p) {
  std::uint32_t bits = 0;
  for (int k = 0; k < 4; ++k) bits |= static_cast<std::uint32_t>(p[k]) << (8 * k);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void putCrc(std::vector<std::uint8_t>& out) {
  const std::uint16_t crc = crc16(out.data(), out.size());
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
}

struct Table {
  std::array<std::uint16_t, 256> t{};
  Table() {
    for (int n = 0; n < 256; ++n) {
      std::uint16_t c = static_cast<std::uint16_t>(n);
      for (int k = 0; k < 8; ++k) c = (c & 1) ? static_cast<std::uint16_t>((c >> 1) ^ 0x8408) : (c >> 1);
      t[n] = c;
    }
  }
};

struct NamedCode {
  const char* name;
  std::uint8_t code;
};
constexpr NamedCode kBinaryCommands[] = {
    {"v", binary::kV},         {"vel", binary::kVel},   {"rvel", binary::kRvel},  {"pos", binary::kPos},
    {"state", binary::kState}, {"p", binary::kP},       {"a", binary::kA},        {"m", binary::kM},
    {"stop", binary::kStop},   {"vp", binary::kVp},     {"con", binary::kCon},    {"tpap", binary::kTpap},
    {"tvav", binary::kTvav},   {"ilim", binary::kIlim}, {"power", binary::kPower}};

}  // namespace

std::string toString(AxisState state) {
  switch (state) {
    case AxisState::Idle:
      return "idle";
    case AxisState::Positioning:
      return "positioning";
    case AxisState::SpeedMode:
      return "speed_mode";
    case AxisState::NotInitialised:
      return "not_initialised";
    case AxisState::BlockedForward:
      return "blocked_forward";
    case AxisState::BlockedBackward:
      return "blocked_backward";
    case AxisState::Disabled:
      return "disabled";
    case AxisState::LimitReached:
      return "limit_reached";
  }
  return "state_" + std::to_string(static_cast<int>(state));
}

std::optional<AxisState> axisStateFromValue(double value) {
  if (!(value >= 0.0 && value <= 7.0) || value != std::floor(value)) return std::nullopt;
  return static_cast<AxisState>(static_cast<int>(value));
}

bool isMoving(AxisState state) {
  return state == AxisState::Positioning || state == AxisState::SpeedMode;
}

std::string errorName(int code) {
  switch (code) {
    case kErrorAxisDisabled:
      return "axis_disabled";
    case kErrorOverTemperature:
      return "over_temperature";
    case kErrorCrc:
      return "crc_error";
  }
  return "firmware_error_" + std::to_string(code);
}

std::string formatQuery(std::string_view name) {
  return std::string(name) + "\r\n";
}

std::string formatAxisQuery(std::string_view name, int axis) {
  return std::string(name) + "(" + std::to_string(axis) + ")\r\n";
}

std::string formatSetAll(std::string_view name, const std::vector<double>& values) {
  std::string s(name);
  s += '=';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ',';
    s += formatNumber("%.3f", values[i]);
  }
  return s + "\r\n";
}

std::string formatSetAxis(std::string_view name, int axis, double value) {
  return std::string(name) + "(" + std::to_string(axis) + ")=" + formatNumber("%12.3f", value) + "\r\n";
}

Reply parseReply(std::string_view line) {
  Reply r;
  line = trim(line);
  if (line.empty()) {
    r.kind = Reply::Kind::Empty;
    return r;
  }
  r.text.assign(line);
  if (line.front() == '@') {
    r.kind = Reply::Kind::Debug;
    return r;
  }
  if (line.size() > 1 && line.front() == 'E' && line.find('=') == std::string_view::npos) {
    int code = 0;
    const auto [end, ec] = std::from_chars(line.data() + 1, line.data() + line.size(), code);
    if (ec == std::errc() && end == line.data() + line.size() && code >= 0) {
      r.kind = Reply::Kind::Error;
      r.error_code = code;
      return r;
    }
  }
  const auto eq = line.find('=');
  if (eq == std::string_view::npos || !parseHead(line.substr(0, eq), false, r.name, r.axis)) return r;
  r.kind = Reply::Kind::Values;
  r.text.assign(trim(line.substr(eq + 1)));
  r.values = parseList(r.text);
  return r;
}

std::optional<Command> parseCommand(std::string_view line, std::string* error) {
  line = trim(line);
  if (line.empty()) return std::nullopt;
  Command c;
  const auto eq = line.find('=');
  if (!parseHead(trim(line.substr(0, eq)), true, c.name, c.axis)) {
    if (error)
      *error = "not a command name in lower case with an optional (axis 0.." + std::to_string(kNumAxes - 1) +
               "): '" + std::string(line.substr(0, 40)) + "'";
    return std::nullopt;
  }
  if (eq == std::string_view::npos) return c;
  c.assignment = true;
  const auto values = parseList(line.substr(eq + 1));
  if (!values) {
    if (error)
      *error = "not a list of finite numbers after '=': '" + std::string(line.substr(eq + 1, 60)) + "'";
    return std::nullopt;
  }
  c.values = *values;
  return c;
}

std::string formatValuesReply(std::string_view name, std::optional<int> axis,
                              const std::vector<double>& values) {
  std::string s;
  for (const char ch : name) s += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (axis) s += "(" + std::to_string(*axis) + ")";
  s += '=';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ',';
    s += formatNumber("%.3f", values[i]);
  }
  return s + "\r\n";
}

std::string formatErrorReply(int code) {
  std::string s(1, 'E');
  s += std::to_string(code);
  s += "\r\n";
  return s;
}

std::string binaryCommandName(std::uint8_t code) {
  for (const auto& c : kBinaryCommands)
    if (c.code == code) return c.name;
  return "";
}

std::optional<std::uint8_t> binaryCommandCode(std::string_view name) {
  for (const auto& c : kBinaryCommands)
    if (name == c.name) return c.code;
  return std::nullopt;
}

std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
  static const Table table;
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<std::uint16_t>((crc >> 8) ^ table.t[(crc ^ data[i]) & 0xFF]);
  return crc;
}

std::vector<std::uint8_t> encodeRequest(std::uint8_t code, const std::optional<AxisValues>& values,
                                        bool with_crc) {
  std::vector<std::uint8_t> out{code, static_cast<std::uint8_t>(1 + (values ? 28 : 0) + (with_crc ? 2 : 0)),
                                static_cast<std::uint8_t>(values ? kNumAxes : 0)};
  if (values)
    for (const float v : *values) putFloat(out, v);
  if (with_crc) putCrc(out);
  return out;
}

std::vector<std::uint8_t> encodeResponse(std::uint8_t code, std::uint8_t status, const AxisValues& values,
                                         bool with_crc) {
  std::vector<std::uint8_t> out{code, static_cast<std::uint8_t>(30 + (with_crc ? 2 : 0)), kNumAxes, status};
  for (const float v : values) putFloat(out, v);
  if (with_crc) putCrc(out);
  return out;
}

Decoded decodeFrame(const std::uint8_t* bytes, std::size_t size, bool is_response, bool with_crc) {
  Decoded d;
  if (size < 2) return d;
  const std::uint8_t code = bytes[0], nbytes = bytes[1];
  auto invalid = [&](std::string why) {
    d.status = DecodeStatus::Invalid;
    d.error = std::move(why);
    return d;
  };
  if (code < 128) return invalid("command byte " + std::to_string(code) + " < 128 (not binary)");
  const std::size_t crc_bytes = with_crc ? 2 : 0;
  const bool ok_length =
      is_response ? nbytes == 30 + crc_bytes : (nbytes == 1 + crc_bytes || nbytes == 29 + crc_bytes);
  if (!ok_length)
    return invalid("length byte " + std::to_string(nbytes) + " fits no " +
                   (is_response ? "response" : "request") + (with_crc ? " with" : " without") + " CRC");
  const std::size_t total = 2 + static_cast<std::size_t>(nbytes);
  if (size < total) return d;
  const std::uint8_t nparam = bytes[2];
  const bool has_values = is_response || nbytes == 29 + crc_bytes;
  if (nparam != (has_values ? kNumAxes : 0))
    return invalid("parameter count " + std::to_string(nparam) + ", expected " +
                   std::to_string(has_values ? kNumAxes : 0));
  if (with_crc) {
    const std::uint16_t want = crc16(bytes, total - 2);
    const std::uint16_t got = static_cast<std::uint16_t>(bytes[total - 2] | (bytes[total - 1] << 8));
    if (want != got) return invalid("CRC mismatch");
  }
  d.frame.code = code;
  std::size_t at = 3;
  if (is_response) d.frame.status = bytes[at++];
  if (has_values) {
    AxisValues v{};
    for (int k = 0; k < kNumAxes; ++k, at += 4) v[k] = getFloat(bytes + at);
    d.frame.values = v;
  }
  d.status = DecodeStatus::Complete;
  d.consumed = total;
  return d;
}

}  // namespace tipgrasp::robot_io::sdh

#include "tipgrasp/robot_io/rsi_protocol.hpp"

#include <tinyxml2.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tipgrasp::robot_io::rsi {
namespace {

bool fail(std::string* error, std::string what) {
  if (error) *error = std::move(what);
  return false;
}

bool parseDouble(const char* text, double& out) {
  if (!text) return false;
  const char* end = text + std::strlen(text);
  while (text < end && *text == ' ') ++text;
  if (text < end && *text == '+') ++text;
  const auto [p, ec] = std::from_chars(text, end, out);
  return ec == std::errc() && p == end && std::isfinite(out);
}

// The six attributes A1..A6 of `parent`'s child element `name`.
bool readAxes(const tinyxml2::XMLElement* parent, const char* name, AxisDegrees& out, std::string* error) {
  const auto* e = parent->FirstChildElement(name);
  if (!e) return fail(error, std::string("no <") + name + "> element");
  for (int k = 0; k < kNumAxes; ++k) {
    const std::string attribute = "A" + std::to_string(k + 1);
    const char* text = e->Attribute(attribute.c_str());
    if (!text) return fail(error, std::string("<") + name + "> has no " + attribute);
    if (!parseDouble(text, out[k]))
      return fail(error, std::string("<") + name + "> " + attribute + "=\"" +
                             std::string(text).substr(0, 20) + "\" is not a finite number");
  }
  return true;
}

bool readIpoc(const tinyxml2::XMLElement* root, std::uint64_t& out, std::string* error) {
  const auto* e = root->FirstChildElement("IPOC");
  if (!e || !e->GetText()) return fail(error, "no <IPOC> time stamp");
  const char* text = e->GetText();
  const char* end = text + std::strlen(text);
  const auto [p, ec] = std::from_chars(text, end, out);
  if (ec != std::errc() || p != end)
    return fail(error, "<IPOC> '" + std::string(text).substr(0, 24) + "' is not a count");
  return true;
}

const tinyxml2::XMLElement* rootNamed(tinyxml2::XMLDocument& doc, std::string_view xml, const char* name,
                                      std::string* error) {
  if (xml.empty()) {
    fail(error, "an empty packet");
    return nullptr;
  }
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    fail(error, std::string("not XML: ") + doc.ErrorStr());
    return nullptr;
  }
  const auto* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), name) != 0) {
    fail(error,
         std::string("root element <") + (root ? root->Name() : "none") + ">, expected <" + name + ">");
    return nullptr;
  }
  return root;
}

void appendAxes(std::string& s, const char* name, const AxisDegrees& v, const char* format) {
  s += '<';
  s += name;
  char buf[48];
  for (int k = 0; k < kNumAxes; ++k) {
    std::snprintf(buf, sizeof buf, format, k + 1, v[k]);
    s += buf;
  }
  s += " />";
}

}  // namespace

std::optional<RobotState> parseRobotState(std::string_view xml, std::string* error) {
  tinyxml2::XMLDocument doc;
  const auto* root = rootNamed(doc, xml, "Rob", error);
  if (!root) return std::nullopt;
  RobotState s;
  if (!readAxes(root, "AIPos", s.actual, error) || !readAxes(root, "ASPos", s.setpoint, error) ||
      !readIpoc(root, s.ipoc, error))
    return std::nullopt;
  if (const auto* d = root->FirstChildElement("Delay")) {
    double v = 0.0;
    if (!parseDouble(d->Attribute("D"), v) || v < 0.0 || v != std::floor(v)) {
      fail(error, "<Delay> has no whole D attribute");
      return std::nullopt;
    }
    s.delay = static_cast<long>(v);
  }
  return s;
}

std::optional<SensorCorrection> parseSensorCorrection(std::string_view xml, std::string* error) {
  tinyxml2::XMLDocument doc;
  const auto* root = rootNamed(doc, xml, "Sen", error);
  if (!root) return std::nullopt;
  SensorCorrection c;
  if (!readAxes(root, "AK", c.correction, error) || !readIpoc(root, c.ipoc, error)) return std::nullopt;
  return c;
}

std::string formatRobotState(const RobotState& state) {
  std::string s = "<Rob TYPE=\"KUKA\">";
  s += "<RIst X=\"0.0\" Y=\"0.0\" Z=\"0.0\" A=\"0.0\" B=\"0.0\" C=\"0.0\" />";
  s += "<RSol X=\"0.0\" Y=\"0.0\" Z=\"0.0\" A=\"0.0\" B=\"0.0\" C=\"0.0\" />";
  appendAxes(s, "AIPos", state.actual, " A%d=\"%.4f\"");
  appendAxes(s, "ASPos", state.setpoint, " A%d=\"%.4f\"");
  s += "<Delay D=\"" + std::to_string(state.delay) + "\" />";
  s += "<IPOC>" + std::to_string(state.ipoc) + "</IPOC></Rob>";
  return s;
}

std::string formatSensorCorrection(const SensorCorrection& c) {
  std::string s = "<Sen Type=\"ImFree\">";
  appendAxes(s, "AK", c.correction, " A%d=\"%.6f\"");
  s += "<IPOC>" + std::to_string(c.ipoc) + "</IPOC></Sen>";
  return s;
}

}  // namespace tipgrasp::robot_io::rsi

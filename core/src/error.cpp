#include "tipgrasp/core/error.hpp"

#include <charconv>
#include <cmath>

namespace tipgrasp {

std::string describeMismatch(const std::string& where, const std::string& expected, const std::string& got) {
  return where + ": expected " + expected + ", got " + got;
}

std::string formatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

void requireOption(bool ok, const std::string& field, const std::string& expected, double value) {
  if (!ok) throw InvalidArgument(describeMismatch(field, expected, formatValue(value)));
}

}  // namespace tipgrasp

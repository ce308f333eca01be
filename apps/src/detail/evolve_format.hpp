#pragma once
// Number formatting and evaluation figures shared by the evolution loop and its report (private to apps).

#include <cmath>
#include <cstdio>
#include <string>

#include "tipgrasp/core/json.hpp"

namespace tipgrasp::apps::detail {

// A CSV number: 6 significant digits.
inline std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

// The mean of a figure in an evaluation's extra JSON ("epsilon_fit_cm" …): NaN where there was none to
// average (stored as null).
inline double extraMean(const Json& extra, const char* key) {
  const auto it = extra.find(key);
  if (it == extra.end() || !it->is_object()) return std::nan("");
  const auto m = it->find("mean");
  return m != it->end() && m->is_number() ? m->get<double>() : std::nan("");
}

}  // namespace tipgrasp::apps::detail

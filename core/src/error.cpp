#include "tipgrasp/core/error.hpp"

namespace tipgrasp {

std::string describeMismatch(const std::string& where, const std::string& expected, const std::string& got) {
  return where + ": expected " + expected + ", got " + got;
}

}  // namespace tipgrasp

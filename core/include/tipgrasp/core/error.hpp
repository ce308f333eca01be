#pragma once
/// Error types of tipgrasp. Bad input and broken preconditions throw one of these; expected outcomes of a
/// query (no grasp found, time-out) are statuses in its Result, never exceptions.

#include <stdexcept>
#include <string>

namespace tipgrasp {

/// Base of every tipgrasp exception. The message says where, what was expected and what came.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An argument violates a documented precondition (wrong length, NaN, outside limits).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A file is missing, unreadable or malformed.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A model (hand, object) is inconsistent: a missing link, a mimic cycle, a degenerate shape.
class ModelError : public Error {
 public:
  using Error::Error;
};

/// Builds the standard message "<where>: expected <expected>, got <got>".
std::string describeMismatch(const std::string& where, const std::string& expected, const std::string& got);

/// A number as a message shows it: shortest round-trip form, "nan", "inf", "-inf".
std::string formatValue(double value);

/// Throws InvalidArgument "<field>: expected <expected>, got <value>" unless `ok`: one option, one message.
void requireOption(bool ok, const std::string& field, const std::string& expected, double value);

}  // namespace tipgrasp

#pragma once
// Error type used across drl: every failure on bad input (files, parameters, data) is reported
// with a drl::Error whose message names the offending file or value, never with a crash.

#include <stdexcept>
#include <string>

namespace drl {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Error raised when a transform is requested outside the recorded time range or between
/// frames that are not connected.
class TransformError : public Error {
 public:
  using Error::Error;
};

}  // namespace drl

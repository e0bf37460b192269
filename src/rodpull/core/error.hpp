#pragma once
/// \file Error types. Setup code throws these with full context; kernels never throw.
#include <stdexcept>
#include <string>

namespace rodpull {

/// Bad user input (scenario key, CLI value, table column): exit code 1.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while running (numerical blow-up, I/O): exit code 2.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rodpull

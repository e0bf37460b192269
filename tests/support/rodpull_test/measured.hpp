#pragma once
// Prints a measured value beside its reference, so that `ctest -V -L physics` (or the test
// binary) gives the validation table of docs/validation.md from the run itself.
#include <cmath>
#include <cstdio>
#include <string>

namespace rodpull::test {

/// A short label for a number in a test name ("1e-08", "0.099").
inline std::string label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

inline void measured(const std::string& what, double value, double reference, const char* unit = "") {
  const double rel = reference != 0.0 ? (value - reference) / std::fabs(reference) : value;
  std::printf("[ MEASURED ] %s: %.6g %s (reference %.6g, relative deviation %+.2e)\n", what.c_str(), value, unit,
              reference, rel);
  std::fflush(stdout);
}

/// A bound rather than a reference value: the measured quantity and the limit it must stay under.
inline void measured_bound(const std::string& what, double value, double limit, const char* unit = "") {
  std::printf("[ MEASURED ] %s: %.6g %s (limit %.6g)\n", what.c_str(), value, unit, limit);
  std::fflush(stdout);
}

}  // namespace rodpull::test

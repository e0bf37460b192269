#pragma once
/// \file DIR/summary.csv: one row per run of the sweep, its axis values, its status and every
/// scalar of its result.json (nested objects flattened as a.b).
#include <string>

#include "rodpull/sweep/plan.hpp"

namespace rodpull::sweep {

struct Collected {
  int finished = 0, incomplete = 0, not_started = 0;
};

/// Writes DIR/summary.csv atomically from whatever has finished.
Collected collect(const Plan& plan, const std::string& dir);

}  // namespace rodpull::sweep

#pragma once
/// \file fields.h5 of a run directory: the pressure fields of paper §3.3 (docs/outputs.md lists
/// every dataset). Datasets carry a `unit` attribute; windows are stored as centres and as
/// [lo, hi] edges, since neighbouring averaging windows overlap.
#include <string>

#include "rodpull/measure/field_accumulator.hpp"

namespace rodpull::io {

/// Write fields.h5 atomically (temporary + rename).
void write_fields(const std::string& path, const measure::FieldAccumulator& acc, const measure::FieldSummary& s,
                  double steady_start_s, double steady_end_s);

}  // namespace rodpull::io

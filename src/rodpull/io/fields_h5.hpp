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

/// The accumulated time averages of a withdrawal in progress (written beside each checkpoint), so
/// that a resumed run averages the same frames as an uninterrupted one. Atomic.
void write_field_state(const std::string& path, const measure::FieldAccumulator& acc);
/// Restore what write_field_state saved into `acc` (built with the same setup). Throws
/// InputError for a missing or foreign file, RunError for a layout that does not match.
void read_field_state(const std::string& path, measure::FieldAccumulator& acc);

}  // namespace rodpull::io

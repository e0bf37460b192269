#pragma once
/// \file The columns of timeseries.csv, declared once: name, unit, meaning and how each is read
/// from a sample. The CSV header, every row (native and imported runs) and the table of
/// docs/outputs.md (`rodpull columns`) all come from this one list.
#include <cstdint>
#include <span>
#include <string>

#include "rodpull/measure/field_accumulator.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::run {

/// What one row is made of: the withdrawal's sample and the rod's N_jam readings at it.
struct TimeseriesRow {
  const scenario::Sample& sample;
  double force_unit = 1.0;          ///< rho g d^3 with d = 1 mm [N] (the paper's force unit)
  double n_jam = 0.0;               ///< N_jam by the scenario's split [N]
  measure::NJamBySplit by_split{};  ///< N_jam by each split [N]
};

struct TimeseriesColumn {
  enum class Kind { count, real, ratio };  ///< printed as an integer, as %.9e, as %.6e
  const char* name;
  const char* unit;  ///< SI unit, "–" for counts and dimensionless ratios
  const char* meaning;
  Kind kind;
  double (*value)(const TimeseriesRow&);
};

/// Every column, in the file's order.
std::span<const TimeseriesColumn> timeseries_columns();
/// The header line of timeseries.csv (with its newline).
std::string timeseries_header();
/// One row of timeseries.csv (with its newline).
std::string timeseries_row(const TimeseriesRow& row);
/// The Markdown table of the columns (column | unit | meaning), as docs/outputs.md shows it.
std::string timeseries_columns_markdown();

}  // namespace rodpull::run

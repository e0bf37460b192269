#pragma once
/// \file What `law fit` and `report` share: the inputs (tables and run directories), the fit
/// flags, and the table of derived quantities with the fitted law.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rodpull/analysis/fit.hpp"
#include "rodpull/analysis/table.hpp"

namespace rodpull::app {

struct LawFitInputs {
  std::vector<std::string> inputs;  ///< tables (CSV) and run directories (result.json)
  analysis::LawParameters initial;  ///< μ* and the starting point (α when fixed)
  analysis::Material material;
  bool alpha_given = false;
  bool joint = false;
  bool initial_depth = false;  ///< use h0 instead of the measured depth in A (D7 variant)
};

struct FittedTable {
  std::vector<analysis::DerivedRow> rows;
  analysis::FitResult fit;
};

/// Positional inputs plus --alpha, --joint, --h0, --mu-star, --n0/--phi-c/--beta (start),
/// --density, --gravity. The caller sets alpha_given from the parsed count of --alpha.
void add_fit_flags(CLI::App* cmd, LawFitInputs& in);

/// Reads the inputs, derives N_hydro, μ and n, and fits Eq. (7).
FittedTable fit_inputs(const LawFitInputs& in);

}  // namespace rodpull::app

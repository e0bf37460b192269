#pragma once
/// \file Experiment tables (docs/analysis.md) and simulation run directories as rows of one
/// analysis: φ, geometry, depth and steady force in; N_hydro, μ and the jammed radius n out.
#include <string>
#include <vector>

#include "rodpull/analysis/law.hpp"

namespace rodpull::analysis {

/// One measured (or simulated) withdrawal.
struct ExperimentRow {
  std::string source;           ///< "file:line" or the run directory
  std::string label;            ///< the table's `source` cell ("simulation" for run directories)
  double phi = 0;               ///< initial global packing fraction [-]
  double grain_diameter_m = 0;  ///< Dg [m]
  double rod_diameter_m = 0;    ///< D [m]
  double depth_m = 0;           ///< initial buried depth h0 [m]
  double measured_depth_m = 0;  ///< buried depth h when ⟨F⟩ was measured [m] (D7)
  double force_N = 0;           ///< steady force ⟨F⟩ [N]
  double density_kg_m3 = 2500;  ///< grain material density ρ [kg/m³]
};

/// A row with the quantities of paper §3.1 and §4.1 derived from it.
struct DerivedRow {
  ExperimentRow row;
  double size_ratio = 0;  ///< Dg/D [-]
  double N_hydro_N = 0;   ///< π ρ φ g h0² D / 2 [N]
  double mu_hydro = 0;    ///< ⟨F⟩ / N_hydro [-]
  double A_Pa = 0;        ///< μ* π ρ φ g h [Pa], h the measured depth
  double n = 0;           ///< Eq. (6) with h (decision D7)
  double n_h0 = 0;        ///< Eq. (6) with h0 (the D7 variant)
};

/// Reads an experiment table. Columns: `phi`, or `mass_kg` and `volume_m3` (φ = M/(ρV));
/// `grain_diameter_m`, `rod_diameter_m`, `depth_m` (h0), `force_N`; optional `density_kg_m3`
/// (else `default_density_kg_m3`), and for h either `measured_depth_m` or `displacement_m`
/// (h = h0 − δz); without them h = h0. Other columns are ignored. Throws InputError naming
/// file, line, column and allowed range for every bad value (force ≤ 0 included).
std::vector<ExperimentRow> read_experiment_table(const std::string& path, double default_density_kg_m3);

/// Reads a run directory's result.json (`phi_global`, `grain_diameter_m`, `rod_diameter_m`,
/// `initial_depth_m`, `force_mean_N`; optional `measured_depth_m`) as one row.
ExperimentRow read_run_directory(const std::string& dir, double default_density_kg_m3);

/// Each input is a table (a file) or a run directory; rows are concatenated in order.
std::vector<ExperimentRow> read_experiment_inputs(const std::vector<std::string>& inputs, double default_density_kg_m3);

/// Checks a row's ranges; throws InputError naming its source.
void validate_row(const ExperimentRow& row);

/// N_hydro, μ and n (Eq. 6) for each row, with the gravity of `material` (its density is
/// overridden by each row's own).
std::vector<DerivedRow> derive_rows(const std::vector<ExperimentRow>& rows, double mu_star, const Material& material);

}  // namespace rodpull::analysis

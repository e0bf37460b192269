#pragma once
/// \file Subcommand registration: each app/cmd_*.cpp adds one subcommand to the CLI.
#include <CLI/CLI.hpp>

namespace rodpull::app {

/// Adds `demo`: a settling bed around the rod (engine demonstration).
void register_demo(CLI::App& app);
/// Adds `run`, `prepare`, `pull`, `resume`, `check`, `columns` and `scenario`.
void register_experiment(CLI::App& app);

/// Adds `steady`: the paper's steady-force rule and yield point on force records.
void register_steady(CLI::App& app);

/// Adds `law` with `predict` (Eqs. 7-8) and `fit` (alpha, n0, phi_c, beta with standard errors).
void register_law(CLI::App& app);

/// Adds `report`: the paper's Fig. 4a/4b and 8a/8b for an experiment table or run directories.
void register_report(CLI::App& app);

/// Adds `sweep`: many runs from one sweep file, here or as a Slurm job array; summary.csv.
void register_sweep(CLI::App& app);
/// Adds `export-lammps` and `import-lammps`.
void register_lammps(CLI::App& app);

}  // namespace rodpull::app

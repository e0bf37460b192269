// Subcommands of the withdrawal experiment: run, prepare, pull, resume, check, scenario.
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "rodpull/app/commands.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/run/columns.hpp"
#include "rodpull/run/experiment.hpp"
#include "rodpull/run/lammps_interop.hpp"
#include "rodpull/run/result_keys.hpp"
#include "rodpull/scenario/keys.hpp"

namespace rodpull::app {
using namespace rodpull::run;  // the pipeline these commands start
namespace {

struct ExperimentArgs {
  std::string scenario_file;
  std::string out;
  std::string bed;
  std::vector<std::string> sets;
  int threads = -1;  ///< not given: simulation.threads
  bool force = false;
  bool markdown = false;
};

void add_common(CLI::App* cmd, ExperimentArgs& a, bool needs_out) {
  cmd->add_option("scenario", a.scenario_file, "Scenario TOML file (default: the embedded default)");
  cmd->add_option("--set", a.sets, "Override a scenario key, e.g. --set simulation.seed=7 (repeatable)");
  if (needs_out) {
    cmd->add_option("--out", a.out, "Run directory to create")->required();
    cmd->add_option("--threads", a.threads, "OpenMP threads, 0 = all cores (overrides simulation.threads)")
        ->check(CLI::Range(0, 1024));
    cmd->add_flag("--force", a.force, "If --out exists, keep it as OUT.replaced-<time> and write a new one");
  }
}

RunOptions options(const ExperimentArgs& a) { return {a.out, a.force, a.threads}; }

}  // namespace

void register_experiment(CLI::App& app) {
  auto a = std::make_shared<ExperimentArgs>();

  auto* run = app.add_subcommand("run", "Prepare the bed, withdraw the rod, measure; write a run directory");
  add_common(run, *a, true);
  run->callback([a] { run_experiment(load_scenario(a->scenario_file, a->sets), options(*a)); });

  auto* prep = app.add_subcommand("prepare", "Only prepare the bed: writes OUT/bed.h5 (contact history included)");
  add_common(prep, *a, true);
  prep->add_option("--bed", a->bed, "Only relax this deposited bed (a LAMMPS data file), then the final steps");
  prep->callback([a] { run_prepare(load_scenario(a->scenario_file, a->sets), options(*a), a->bed); });

  auto* pull = app.add_subcommand("pull", "Withdraw the rod from a prepared bed (bed.h5)");
  add_common(pull, *a, true);
  pull->add_option("--bed", a->bed,
                   "Prepared bed: bed.h5 from prepare or run, or a LAMMPS data file (atom_style sphere, type 1 grains, "
                   "type 2 rod; no contact history)")
      ->required();
  pull->callback([a] { run_pull(load_scenario(a->scenario_file, a->sets), a->bed, options(*a)); });

  auto* resume = app.add_subcommand("resume", "Continue an interrupted run or pull from its last checkpoint");
  resume->add_option("dir", a->out, "Run directory of the interrupted run")->required();
  resume->add_option("--threads", a->threads, "OpenMP threads, 0 = all cores (results do not depend on it)")
      ->check(CLI::Range(0, 1024));
  resume->callback([a] { resume_run(a->out, options(*a)); });

  auto* check = app.add_subcommand("check", "Validate a scenario and print it resolved (every default filled in)");
  add_common(check, *a, false);
  check->add_option("--bed", a->bed,
                    "A prepared bed (bed.h5 or a LAMMPS data file): also print its packing and the minimum "
                    "fluidization velocity at its porosity");
  check->callback([a] {
    const auto s = load_scenario(a->scenario_file, a->sets);
    fmt::print("{}", scenario::render(s.values, false));
    fmt::print(stderr, "{}: valid; the withdrawal takes {} steps\n", s.source, s.withdrawal_steps);
    // What a user of gas.* needs first: where fluidization begins for these grains.
    fmt::print(stderr,
               "{}: minimum fluidization velocity U_mf = {:.4g} m/s (where the {} drag carries a grain at rest; "
               "Ergun's: {:.4g} m/s; grains of {:.4g} m, porosity {:.3g}, gas {:.4g} Pa s, {:.4g} kg/m^3); gas during "
               "the withdrawal: U = {:.4g} m/s, U/U_mf = {:.3g}\n",
               s.source, s.gas_umf, s.values.text("gas.drag_law"), s.gas_umf_ergun, s.grain_diameter, s.gas.porosity,
               s.gas.viscosity, s.gas.density, s.gas.superficial_velocity, s.gas.superficial_velocity / s.gas_umf);
    if (!a->bed.empty()) {
      const Simulation bed = run::load_bed(s, a->bed);
      const auto pf =
          measure::packing_fractions(bed.particles(), s.container_radius, s.rod.effective_diameter(), s.grain_diameter);
      GasFlow at_bed = s.gas;
      at_bed.porosity = 1.0 - pf.phi_core;
      fmt::print(
          stderr,
          "{}: phi_core {:.4f}, phi_global {:.4f}; at its porosity {:.4f} (set gas.porosity to it) U_mf = {:.4g} "
          "m/s (Ergun's: {:.4g} m/s)\n",
          a->bed, pf.phi_core, pf.phi_global, at_bed.porosity,
          fluidization_velocity(at_bed, s.grain_diameter, s.density, s.gravity),
          minimum_fluidization_velocity(at_bed, s.grain_diameter, s.density, s.gravity));
    }
  });

  auto* cols = app.add_subcommand(
      "columns", "Print the columns of timeseries.csv (or with --result the keys of result.json) as a Markdown table");
  auto result = std::make_shared<bool>(false);
  cols->add_flag("--result", *result, "The keys of result.json instead");
  cols->callback([result] { fmt::print("{}", *result ? result_keys_markdown() : timeseries_columns_markdown()); });

  auto* sc = app.add_subcommand("scenario", "Print the embedded default scenario as TOML, with comments");
  sc->add_flag("--markdown", a->markdown, "Print the key reference as a Markdown table instead");
  sc->callback([a] {
    if (a->markdown)
      fmt::print("{}", scenario::markdown_reference());
    else
      fmt::print("{}", scenario::render(scenario::Values{}, true));
  });
}

}  // namespace rodpull::app

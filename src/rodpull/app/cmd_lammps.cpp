// Subcommands of LAMMPS interoperability: export-lammps and import-lammps.
#include <memory>
#include <string>

#include "rodpull/app/commands.hpp"
#include "rodpull/run/lammps_interop.hpp"

namespace rodpull::app {
using namespace rodpull::run;  // the pipeline these commands start

void register_lammps(CLI::App& app) {
  auto rq = std::make_shared<ExportRequest>();
  auto* ex = app.add_subcommand("export-lammps",
                                "Write a LAMMPS run directory (deck, data file) of a scenario (preparation + "
                                "withdrawal) or of a bed (withdrawal)");
  ex->add_option("input", rq->input,
                 "SCENARIO.toml, or BED.h5 (exported with its own scenario); default: the embedded scenario");
  ex->add_option("--bed", rq->bed, "Bed to withdraw from (bed.h5 or a LAMMPS data file) with the scenario given");
  ex->add_option("--set", rq->sets, "Override a scenario key, e.g. --set withdrawal.travel_m=2e-5 (repeatable)");
  ex->add_option("--out", rq->out, "Directory to create (never overwritten)")->required();
  auto diagnostics = std::make_shared<std::string>("standard");
  ex->add_option("--diagnostics", *diagnostics,
                 "Per-contact output of the deck: standard (field frames at most 20 per withdrawal, the rod zone "
                 "updated on the record's rows; within 10 % of a bare withdrawal deck's cost) or full (a field frame "
                 "every measure.field_every steps and the zone every step, as rodpull's own withdrawal)")
      ->check(CLI::IsMember({"standard", "full"}))
      ->capture_default_str();
  ex->callback([rq, diagnostics] {
    rq->diagnostics = *diagnostics == "full" ? io::DeckDiagnostics::full : io::DeckDiagnostics::standard;
    export_lammps(*rq);
  });

  struct ImportArgs {
    std::string dir, out;
    bool force = false;
  };
  auto ia = std::make_shared<ImportArgs>();
  auto* im =
      app.add_subcommand("import-lammps", "Read a finished LAMMPS run of export-lammps into a rodpull run directory");
  im->add_option("dir", ia->dir, "Directory written by export-lammps, after LAMMPS ran in it")->required();
  im->add_option("--out", ia->out, "Run directory to create")->required();
  im->add_flag("--force", ia->force, "If --out exists, keep it as OUT.replaced-<time> and write a new one");
  im->callback([ia] { import_lammps(ia->dir, ia->out, ia->force); });
}

}  // namespace rodpull::app

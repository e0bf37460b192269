// `rodpull demo`: grains released from a lattice settle around the paper's rod in the
// container. It exercises the whole engine (contacts, walls, rod, neighbour list, threads) and
// is what the README's main command ran before the scenario-driven `run` existed.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>

#include <fmt/core.h>
#include <fmt/os.h>
#include <omp.h>

#include "rodpull/app/commands.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/engine/settling_bed.hpp"

namespace rodpull::app {
namespace {

struct DemoOptions {
  std::string out;
  std::size_t grains = 2000;
  std::uint64_t steps = 20000;
  int threads = 0;
  bool force = false;
};

void run_demo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  if (fs::exists(o.out) && !o.force)
    throw InputError(fmt::format("--out: '{}' exists; pass --force to overwrite it", o.out));
  if (o.threads > 0) omp_set_num_threads(o.threads);

  SettlingBedSpec spec;
  spec.grains = o.grains;
  Simulation sim = make_settling_bed(spec);
  fs::create_directories(o.out);
  auto csv = fmt::output_file((fs::path(o.out) / "timeseries.csv").string());
  csv.print("step,time_s,kinetic_energy_J,rotational_energy_J,contacts,rod_force_z_N,neighbor_rebuilds\n");
  const auto t0 = std::chrono::steady_clock::now();
  sim.setup();
  const std::uint64_t every = std::max<std::uint64_t>(1, o.steps / 100);
  for (std::uint64_t s = 0; s <= o.steps; ++s) {
    if (s > 0) sim.step();
    if (s % every == 0 || s == o.steps)
      csv.print("{},{:.9e},{:.9e},{:.9e},{},{:.9e},{}\n", sim.step_count(), sim.time(),
                sim.kinetic_energy_translational(), sim.kinetic_energy_rotational(), sim.contact_count(),
                sim.kinematic_force().z, sim.neighbors().rebuild_count());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double ps = static_cast<double>(sim.particles().size()) * static_cast<double>(o.steps);
  fmt::print("demo: {} particles ({} grains), {} steps in {:.2f} s on {} threads: {:.3g} particle-steps/s\n",
             sim.particles().size(), o.grains, o.steps, wall, omp_get_max_threads(), ps / wall);
  fmt::print("demo: final kinetic energy {:.3e} J, {} contacts, {} neighbour rebuilds; wrote {}\n",
             sim.kinetic_energy_translational(), sim.contact_count(), sim.neighbors().rebuild_count(),
             (fs::path(o.out) / "timeseries.csv").string());
}

}  // namespace

void register_demo(CLI::App& app) {
  auto opts = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand("demo", "Settle grains around the paper's rod (engine demonstration)");
  cmd->add_option("--out", opts->out, "Output directory")->required();
  cmd->add_option("--grains", opts->grains, "Number of grains")->check(CLI::Range(1, 10000000));
  cmd->add_option("--steps", opts->steps, "Number of time steps")->check(CLI::Range(0, 2000000000));
  cmd->add_option("--threads", opts->threads, "OpenMP threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_flag("--force", opts->force, "Overwrite an existing output directory");
  cmd->callback([opts] { run_demo(*opts); });
}

}  // namespace rodpull::app

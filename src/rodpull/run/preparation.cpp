#include "rodpull/run/preparation.hpp"

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/run/run_dir.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

json prepare_into(const Scenario& given, const fs::path& dir, Simulation* out_sim, const CalibratedScenario* cal,
                  Simulation* deposited, Scenario* kept) {
  scenario::PreparationReport rep;
  Progress progress;
  const auto t0 = Clock::now();
  const scenario::PreparationProgress report = [&](const char* phase, std::uint64_t done, const Simulation& sm) {
    progress.report(fmt::format("prepare/{}", phase), done, done + 1,
                    fmt::format("KE {:.3e} J, {} contacts", sm.kinetic_energy_translational(), sm.contact_count()));
  };
  const bool targeted = cal != nullptr && !cal->record.is_null() && deposited == nullptr;
  Scenario s = given;
  json calibration = cal != nullptr ? cal->record : json();
  bool reached = true;
  // With `deposited` (a LAMMPS data file, see load_deposited_bed) the bed is only relaxed.
  Simulation sim = deposited ? std::move(*deposited) : Simulation(SimulationConfig{}, ParticleStore{});
  if (targeted) {
    TargetBed tb = prepare_bed_at_target(*cal, report);
    s = tb.scenario;
    sim = std::move(tb.sim);
    rep = tb.report;
    calibration = tb.record;
    reached = tb.reached;
    // The setting of the bed kept, so that `resume` prepares this bed again.
    io::write_file_atomic((dir / "scenario.toml").string(), resolved_toml(s));
  } else if (!deposited) {
    sim = scenario::prepare_bed(s, &rep, report);
  }
  if (kept != nullptr) *kept = s;
  if (deposited) {
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      (sim.particles().kinematic[i] ? rep.rod_spheres : rep.grains_created) += 1;
    scenario::relax_bed(s, sim, &rep, report);
  }
  const double wall = seconds_since(t0);
  const auto pf =
      measure::packing_fractions(sim.particles(), s.container_radius, s.rod.effective_diameter(), s.grain_diameter);
  json j = {{"grains_created", rep.grains_created},
            {"grains_kept", rep.grains_kept},
            {"rod_spheres", rep.rod_spheres},
            {"sediment_steps", rep.sediment_steps},
            {"relax_blocks", rep.relax_blocks},
            {"final_steps", rep.final_steps},
            {"taps", rep.taps},
            {"tap_steps", rep.tap_steps},
            {"settled", rep.settled},
            {"ke_translational_over_MgDg", rep.ke_translational_final},
            {"phi_global", pf.phi_global},
            {"phi_core", pf.phi_core},
            {"surface_height_m", pf.surface_height},
            {"static_force_N", scenario::withdrawal_force(sim)},
            {"wall_s", wall},
            {"phase_wall_s",
             {{"sedimentation", rep.sediment_s},
              {"taps", rep.tap_s},
              {"relaxation", rep.relax_s},
              {"final_steps", rep.final_s},
              {"calibration_beds", calibration.is_object() ? calibration.value("calibration_wall_s", 0.0) : 0.0},
              {"bed_attempts", calibration.is_object() ? calibration.value("bed_attempts_wall_s", 0.0) : 0.0}}}};
  if (!calibration.is_null()) j["calibration"] = calibration;
  const json& pw = j["phase_wall_s"];
  log::info(fmt::format("preparation: {:.1f} s{}; {} grains kept of {}, phi_global {:.4f}, phi_core {:.4f}", wall,
                        phase_shares({{"calibration beds", pw["calibration_beds"].get<double>()},
                                      {"beds of the target search", pw["bed_attempts"].get<double>()},
                                      {"sedimentation", rep.sediment_s},
                                      {"taps", rep.tap_s},
                                      {"relaxation", rep.relax_s},
                                      {"final steps", rep.final_s}},
                                     wall),
                        rep.grains_kept, rep.grains_created, pf.phi_global, pf.phi_core));
  // preparation.json before bed.h5: a directory with bed.h5 has a complete preparation.
  if (targeted) j["target_reached"] = reached;
  write_json(dir / "preparation.json", j);
  io::write_state((dir / "bed.h5").string(), sim, resolved_toml(s));
  *out_sim = std::move(sim);
  // Where friction saturated (the target search's stop rule), the error names what loosens further.
  // The search relaxes its beds at mu_prep >= kQuasiStaticFromMuPrep quasi-statically by itself,
  // so the quasi-static relaxation is named only where no bed was relaxed so.
  const bool saturated = calibration.is_object() && calibration.value("friction_saturated", false);
  const std::string gas =
      "an upward gas while the bed is deposited (preparation.gas_velocity_over_umf) loosens it a little";
  bool tried_quasi = scenario::relaxes_quasi_statically(s);
  if (calibration.is_object() && calibration.contains("bed_attempts"))
    for (const json& b : calibration["bed_attempts"])
      tried_quasi = tried_quasi || b.value("quasi_static_relaxation", false);
  const std::string remedy =
      !saturated    ? ""
      : tried_quasi ? fmt::format("; a bed at mu_prep >= {} relaxed quasi-statically is still too dense: {}",
                                  scenario::kMuPrepSaturated, gas)
                    : fmt::format(
                          "; a bed at mu_prep >= {} is still too dense and friction packs no looser with this "
                          "relaxation: quenching it every {} steps (preparation.relax_block_steps = {}, "
                          "preparation.max_relax_blocks = {}) keeps the deposit looser (docs/scenario.md, Loose "
                          "beds), and {}",
                          scenario::kMuPrepSaturated, scenario::kQuasiStaticBlockSteps,
                          scenario::kQuasiStaticBlockSteps, scenario::kQuasiStaticMaxBlocks, gas);
  if (!reached)
    throw RunError(fmt::format(
        "preparation.target_phi_core = {}: no bed within +-{} after {} preparations of this bed (closest phi_core "
        "{:.4f} at mu_prep {:.4g}, {} taps, kept in {}; see preparation.json){}",
        s.values.real("preparation.target_phi_core"), kBedTolerance, calibration["bed_attempts"].size(),
        j["phi_core"].get<double>(), s.values.real("preparation.mu_prep"), s.values.integer("preparation.taps"),
        (dir / "bed.h5").string(), remedy));
  return j;
}

}  // namespace rodpull::run

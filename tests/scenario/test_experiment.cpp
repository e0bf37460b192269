// The withdrawal experiment on a small bed: preparation, a saved bed that continues as the
// in-memory one does, force control like the creep meter, and the CLI end to end.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/io/state_h5.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/withdraw.hpp"
#include "rodpull_test/cli.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull::scenario {
namespace {

namespace fs = std::filesystem;

// A reduced bed: 12 mm container, 20 mm fill, rod 8 mm deep.
const std::vector<std::string> kSmallBed = {
    "container.diameter_m=0.012", "container.fill_height_m=0.02",       "rod.depth_m=0.008",
    "rod.above_m=0.004",          "preparation.relax_block_steps=5000", "preparation.final_steps=5000"};

Scenario small_scenario(std::vector<std::string> extra = {}) {
  std::vector<std::string> all = kSmallBed;
  all.insert(all.end(), extra.begin(), extra.end());
  return resolve(parse("", "test", all), "test");
}

class SmallBed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = std::make_unique<Scenario>(small_scenario());
    report_ = std::make_unique<PreparationReport>();
    bed_ = std::make_unique<Simulation>(prepare_bed(*scenario_, report_.get()));
  }
  static std::unique_ptr<Scenario> scenario_;
  static std::unique_ptr<PreparationReport> report_;
  static std::unique_ptr<Simulation> bed_;
};
std::unique_ptr<Scenario> SmallBed::scenario_;
std::unique_ptr<PreparationReport> SmallBed::report_;
std::unique_ptr<Simulation> SmallBed::bed_;

TEST_F(SmallBed, PreparationSettlesAFlatBedAroundTheRod) {
  EXPECT_TRUE(report_->settled);
  EXPECT_LT(report_->ke_translational_final, 1e-6);
  EXPECT_LT(report_->grains_kept, report_->grains_created);  // the overfill was trimmed
  double zmax = 0.0;
  for (std::size_t i = 0; i < bed_->particles().size(); ++i)
    if (!bed_->particles().kinematic[i]) zmax = std::max(zmax, bed_->particles().x[i].z);
  EXPECT_LE(zmax, scenario_->fill_height + 1e-4);
  EXPECT_GT(zmax, scenario_->fill_height - 2.0 * scenario_->grain_diameter);
  // At rest the bed barely loads the rod: far below the hydrostatic scale rho g h0^2 D.
  const double scale = scenario_->density * scenario_->gravity * scenario_->depth * scenario_->depth *
                       scenario_->rod.effective_diameter();
  EXPECT_LT(std::fabs(withdrawal_force(*bed_)), scale);
}

TEST_F(SmallBed, SavedBedContinuesLikeTheInMemoryBed) {
  const fs::path f = test::scratch_path("rodpull_test_bed.h5");
  io::write_state(f.string(), *bed_, "test");
  Simulation a = *bed_;
  Simulation b = io::restore(io::read_state(f.string()), withdrawal_config(*scenario_));
  fs::remove(f);
  a.set_kinematic_velocity({0, 0, 1e-3});
  b.set_kinematic_velocity({0, 0, 1e-3});
  a.run(500);
  b.run(500);
  std::map<ParticleId, Vec3> xa;
  for (std::size_t i = 0; i < a.particles().size(); ++i) xa[a.particles().id[i]] = a.particles().x[i];
  double dev = 0.0;
  for (std::size_t i = 0; i < b.particles().size(); ++i)
    dev = std::max(dev, norm(b.particles().x[i] - xa.at(b.particles().id[i])));
  // The state keeps the pair list in its order, with the skin it was built with and the
  // positions at its build: the saved bed continues with the same bits, rebuilding on the same
  // steps.
  EXPECT_EQ(dev, 0.0);
  EXPECT_EQ(withdrawal_force(a), withdrawal_force(b));
  EXPECT_EQ(a.neighbors().rebuild_count(), b.neighbors().rebuild_count());
}

TEST_F(SmallBed, ForceControlFollowsTheRampThenSlips) {
  // Creep meter: commanded force R t; the rod advances, at most at v_max, only while F < R t.
  // The bed first pushes the rod up (F < 0), so the rod moves at v_max until the grains hold
  // it; from then the rod is stuck and creeps only as much as keeps F at R t, until the ramp
  // passes what the grains can hold and the rod slips away at v_max. Here v_max is the default
  // pull speed (1 mm/s: it mobilises friction much faster than R = 0.02 N/s, and the rod stops
  // without overshooting the command) and the ramp reaches the bed's resistance (~0.7 mN) at
  // about 0.035 s.
  const double R = 0.02, duration = 0.05, v_max = 1e-3;
  Scenario s = small_scenario({"withdrawal.mode=\"force\"", fmt::format("withdrawal.force_rate_N_s={}", R),
                               fmt::format("withdrawal.speed_m_s={}", v_max),
                               fmt::format("withdrawal.duration_s={}", duration)});
  Simulation sim = *bed_;
  Withdrawal w(s, sim, {sim.step_count(), 0});
  std::vector<Sample> rec;
  double last_dz = 0.0;
  while (!w.finished()) {
    w.step();
    const Sample x = w.sample();
    ASSERT_GE(x.displacement, last_dz) << "the logged displacement must never decrease";
    last_dz = x.displacement;
    if (x.step % 50 == 0) rec.push_back(x);
  }
  ASSERT_GT(rec.size(), 100u);
  // Catch-up: the first sample where the grains hold the command.
  std::size_t caught = 0;
  while (caught < rec.size() && rec[caught].force < rec[caught].commanded_force) ++caught;
  ASSERT_LT(caught, rec.size()) << "the grains never held the command";
  // Slip: from here on the grains hold less than the command, to the end.
  std::size_t slip = rec.size();
  while (slip > caught + 1 && rec[slip - 1].force < rec[slip - 1].commanded_force) --slip;
  ASSERT_LT(slip, rec.size()) << "the rod never slipped";
  const double f_slip = rec[slip].commanded_force;
  // The stuck phase covers most of the ramp below the slip.
  EXPECT_LT(rec[caught].commanded_force, 0.15 * f_slip);
  ASSERT_GT(slip - caught, 100u);

  // Stuck: the rod creeps less than 1 % of a grain diameter while the command ramps up...
  EXPECT_LT(rec[slip].displacement - rec[caught].displacement, 0.01 * s.grain_diameter);
  // ... and F follows R t: least-squares slope of F against R t near 1, small deviations, and
  // the grains hold clearly less than the command only in rare micro-slips (which the rod
  // answers by creeping on).
  double sx = 0, sy = 0, sxx = 0, sxy = 0, dev = 0, below = 0;
  const double n = static_cast<double>(slip - caught);
  for (std::size_t k = caught; k < slip; ++k) {
    const double x = rec[k].commanded_force, y = rec[k].force;
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    dev += std::fabs(y - x) / n;
    if (x - y > 0.05 * f_slip) below += 1.0 / n;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, 1.0, 0.2);
  // The mean deviation depends on the bed's realisation: 0.07 f_slip for the default seed's bed
  // with the pair sums formed forward pairs first, 0.13 with second-partner pairs first (same
  // physics, other rounding, so another pouring); 0.02 and 0.03 for seeds 2 and 4, while the beds
  // of seeds 1 and 3 micro-slip through the ramp (0.13 and 0.40, and fail the other checks).
  EXPECT_LT(dev, 0.15 * f_slip);
  EXPECT_LT(below, 0.05);
  RecordProperty("slope", fmt::format("{:.3f}", slope));
  RecordProperty("mean_deviation_N", fmt::format("{:.3g}", dev));
  RecordProperty("fraction_below", fmt::format("{:.3f}", below));

  // Slip: the rod moves at v_max from then on, and the command stays above the force.
  const Sample& end = rec.back();
  const double v_slip = (end.displacement - rec[slip].displacement) / (end.time - rec[slip].time);
  EXPECT_NEAR(v_slip, v_max, 0.05 * v_max);
  EXPECT_LT(end.force, end.commanded_force);
  RecordProperty("slip_force_N", fmt::format("{:.4g}", f_slip));
}

using test::run_cli;
using Outcome = test::CliOutcome;

/// The shear-jamming measurements of a run's result.json (paper §3.3-3.4): loads on the rod over
/// the steady window, the drift verdict and the jammed radius (null only where no depth shows a
/// crossing), consistent with one another.
void expect_jamming_results(const nlohmann::json& result) {
  for (const char* k : {"N_jam_N", "N_direct_N", "mu_jam", "mu_direct", "N_jam_static_N"}) {
    ASSERT_TRUE(result.contains(k)) << k;
    EXPECT_GT(result[k].get<double>(), 0.0) << k;
  }
  EXPECT_NEAR(result["mu_jam"].get<double>(), result["force_mean_N"].get<double>() / result["N_jam_N"].get<double>(),
              1e-12);
  for (const char* k : {"jam_radius_m", "n_jam", "jam_radius_spread_m", "jam_radius_found_mean_m",
                        "jam_radius_lower_bound_m", "jam_static_radius_found_mean_m", "jam_excess_radius_m"}) {
    ASSERT_TRUE(result.contains(k)) << k;
    EXPECT_TRUE(result[k].is_null() || result[k].get<double>() >= 0.0) << k;
  }
  // The headline radius only where >= 3 depths cross and none is censored; n is the thickness
  // of the annulus outside the rod surface in grain diameters (r' from the axis here).
  const std::string jam_status = result["jam_radius_status"].get<std::string>();
  EXPECT_EQ(result["jam_radius_m"].is_null(), jam_status != "measured") << jam_status;
  EXPECT_EQ(result["jam_radius_lower_bound_m"].is_null(), jam_status != "lower_bound") << jam_status;
  EXPECT_EQ(jam_status == "few_depths", result["jam_depths_found"].get<int>() > 0 &&
                                            result["jam_depths_found"].get<int>() < 3 &&
                                            result["jam_depths_beyond"].get<int>() == 0);
  if (jam_status == "measured") {
    EXPECT_NEAR(result["n_jam"].get<double>(),
                (result["jam_radius_m"].get<double>() - 0.5 * result["rod_diameter_m"].get<double>()) /
                    result["grain_diameter_m"].get<double>(),
                1e-12);
  }
  // mu_jam by each lever arm, from the N_jam columns of the timeseries.
  for (const char* k : {"mu_jam_contact_point", "mu_jam_lammps", "N_jam_contact_point_N", "N_jam_lammps_N"})
    ASSERT_TRUE(result[k].is_number()) << k;
  EXPECT_NEAR(result["mu_jam_contact_point"].get<double>(), result["mu_jam"].get<double>(),
              1e-9 * result["mu_jam"].get<double>())
      << "the default split is the contact point";
  EXPECT_GT(result["N_jam_lammps_N"].get<double>(), 2.0 * result["N_jam_contact_point_N"].get<double>())
      << "LAMMPS's half-distance lever of a rod sphere is 3.7-5.3 times the contact point's";
}

/// h at the measurement (D7): from the measured surface, less the mean displacement over the
/// steady window, recomputed here from timeseries.csv.
void expect_measured_depth_from_the_timeseries(const fs::path& out, const nlohmann::json& result) {
  std::ifstream t(out / "timeseries.csv");
  std::string line;
  std::getline(t, line);
  double sum = 0.0;
  std::size_t n = 0;
  const double t0 = result["steady_start_s"].get<double>();
  while (std::getline(t, line)) {
    std::istringstream in(line);
    std::string step, time, dz;
    std::getline(in, step, ',');
    std::getline(in, time, ',');
    std::getline(in, dz, ',');
    if (std::stod(time) >= t0 - 1e-15) sum += std::stod(dz), ++n;
  }
  ASSERT_GT(n, 0u);
  const double surface = result["surface_height_m"].get<double>();
  const double h0 = result["initial_depth_m"].get<double>() + (surface - 0.02);  // kSmallBed fill 20 mm
  EXPECT_NEAR(result["initial_depth_surface_m"].get<double>(), h0, 1e-12);
  EXPECT_NEAR(result["measured_depth_m"].get<double>(), h0 - sum / static_cast<double>(n), 1e-12);
  EXPECT_LT(result["measured_depth_m"].get<double>(), h0);
}

/// The pressure column of the dump is the Eq. (3) pressure: positive inside the loaded bed.
void expect_positive_pressure_in_the_dump(const fs::path& out) {
  std::ifstream dump(out / "dumps/withdrawal.dump");
  std::string line;
  while (std::getline(dump, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
  }
  EXPECT_EQ(line, "ITEM: ATOMS id type radius x y z vx vy vz fx fy fz pressure omegax omegay omegaz tqx tqy tqz");
  std::size_t positive = 0, rows = 0;
  while (std::getline(dump, line) && line.rfind("ITEM", 0) != 0) {
    std::istringstream in(line);
    std::array<double, 19> c{};
    for (double& v : c) in >> v;
    positive += c[12] > 0 ? 1 : 0;
    ++rows;
  }
  EXPECT_GT(positive, rows / 2);
}

TEST(Experiment, ShortenedDefaultRunsEndToEndWithFiniteResults) {
  const fs::path out = test::scratch_path("rodpull_e2e_run");
  fs::remove_all(out);
  std::string args = "run --out " + out.string();
  for (const auto& s : kSmallBed) args += " --set " + s;
  args += " --set withdrawal.travel_m=2e-5 --set output.checkpoint_every=5000";
  const Outcome o = run_cli(args);
  ASSERT_EQ(o.rc, 0) << o.output;
  for (const char* f : {"scenario.toml", "run.json", "timeseries.csv", "result.json", "bed.h5", "preparation.json",
                        "dumps/withdrawal.dump", "checkpoints/latest.h5", "checkpoints/fields_final.h5", "final.h5"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream ts(out / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header.rfind("step,time_s,rod_displacement_m,buried_depth_m,force_N,normal_force_N,kinetic_energy_J", 0),
            0u);
  const auto result = nlohmann::json::parse(std::ifstream(out / "result.json"));
  for (const char* k :
       {"n_grains", "grain_diameter_m", "rod_diameter_m", "initial_depth_m", "phi_global", "phi_core", "pull_speed_m_s",
        "steady_start_s", "steady_end_s", "force_mean_N", "force_std_N", "N_hydro_N", "mu_hydro"}) {
    ASSERT_TRUE(result.contains(k)) << k;
    EXPECT_TRUE(std::isfinite(result[k].get<double>())) << k;
  }
  EXPECT_GT(result["force_mean_N"].get<double>(), 0.0);
  EXPECT_GT(result["phi_core"].get<double>(), 0.5);
  expect_jamming_results(result);
  expect_measured_depth_from_the_timeseries(out, result);
  const std::string verdict = result["steady_verdict"].get<std::string>();
  EXPECT_TRUE(verdict == "stationary" || verdict == "drifting" || verdict == "too short") << verdict;
  EXPECT_EQ(result["steady_stationary"].get<bool>(), verdict == "stationary");
  EXPECT_TRUE(fs::exists(out / "fields.h5"));
  expect_positive_pressure_in_the_dump(out);
  // The run report draws its four figures from these files.
  const Outcome rep = run_cli("report " + out.string());
  ASSERT_EQ(rep.rc, 0) << rep.output;
  for (const char* f : {"fig3_run", "fig7a_hydro", "fig7b_rjam", "pressure_map"})
    for (const char* ext : {".png", ".pdf"})
      EXPECT_TRUE(fs::exists(out / "report" / (std::string(f) + ext))) << f << ext;
  EXPECT_TRUE(fs::exists(out / "report/index.html"));
  // Drawn again, the run's report replaces its own figures (derived output; the results stay).
  const auto before = fs::last_write_time(out / "result.json");
  EXPECT_EQ(run_cli("report " + out.string()).rc, 0) << "a run's own report is drawn again";
  EXPECT_TRUE(fs::exists(out / "report/index.html"));
  EXPECT_EQ(fs::last_write_time(out / "result.json"), before);
  // A withdrawal from the saved bed measures the same static reference: bed.h5 holds no pair
  // forces, so they are evaluated before the fields start.
  const fs::path pulled = fs::temp_directory_path() / "rodpull_e2e_pull";
  fs::remove_all(pulled);
  std::string pull_args = "pull --bed " + (out / "bed.h5").string() + " --out " + pulled.string();
  for (const auto& s : kSmallBed) pull_args += " --set " + s;
  const Outcome po = run_cli(pull_args + " --set withdrawal.travel_m=2e-6");
  ASSERT_EQ(po.rc, 0) << po.output;
  const auto pres = nlohmann::json::parse(std::ifstream(pulled / "result.json"));
  EXPECT_GT(pres["N_jam_static_N"].get<double>(), 0.0);
  EXPECT_NEAR(pres["N_jam_static_N"].get<double>(), result["N_jam_static_N"].get<double>(),
              1e-9 * result["N_jam_static_N"].get<double>());
  fs::remove_all(pulled);
  const auto run = nlohmann::json::parse(std::ifstream(out / "run.json"));
  for (const char* k : {"version", "git_commit", "compiler", "threads", "seed", "started", "finished", "wall_s",
                        "steps", "particles", "particle_steps_per_s", "neighbor_rebuilds", "peak_rss_bytes"})
    EXPECT_TRUE(run.contains(k)) << k;
  // The resolved scenario re-parses to the same values.
  EXPECT_EQ(run_cli("check " + (out / "scenario.toml").string()).rc, 0);
  fs::remove_all(out);
}

}  // namespace
}  // namespace rodpull::scenario

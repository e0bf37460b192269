// Readers of LAMMPS output (io/lammps/dump, io/lammps/log) and the refusals of the experiment
// deck, on hand-written inputs whose values are known.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "rodpull/core/error.hpp"
#include "rodpull/io/lammps/data.hpp"
#include "rodpull/io/lammps/dump.hpp"
#include "rodpull/io/lammps/experiment.hpp"
#include "rodpull/io/lammps/log.hpp"
#include "rodpull/scenario/keys.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;

using test::write_text;

const char* kDump =
    "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 2\n"
    "ITEM: ATOMS id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3] c_stress[1] c_stress[2] c_stress[3] "
    "c_stress[4] c_stress[5] c_stress[6]\n"
    "1 2 0.000125 0.1 0.2 0.3 0 0 1e-3 -1 -2 -3 -1e-9 -2e-9 -3e-9 0 0 0\n"
    "7 1 0.0008 0.4 0.5 0.6 1 2 3 4 5 6 -6e-9 0 0 1 2 3\n"
    "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 2\n"
    "ITEM: ATOMS id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3] c_stress[1] c_stress[2] c_stress[3] "
    "c_stress[4] c_stress[5] c_stress[6]\n"
    "7 1 0.0008 0.4 0.5 0.7 1 2 3 4 5 6 -6e-9 0 0 1 2 3\n";

TEST(LammpsDump, FramesByColumnName) {
  const fs::path f = write_text("rodpull_dump_test.txt", kDump);
  std::vector<io::ParticleFrame> frames;
  io::for_each_dump_frame(f, {}, [&](const io::ParticleFrame& fr) { frames.push_back(fr); });
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].step, 0u);
  EXPECT_EQ(frames[1].step, 100u);
  const ParticleStore& p = frames[0].particles;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.id[0], 1u);
  EXPECT_EQ(p.species[0], Species::rod);
  EXPECT_TRUE(p.kinematic[0]);
  EXPECT_EQ(p.species[1], Species::grain);
  EXPECT_DOUBLE_EQ(p.radius[1], 0.0008);
  EXPECT_DOUBLE_EQ(p.x[1].z, 0.6);
  EXPECT_DOUBLE_EQ(p.v[1].y, 2.0);
  EXPECT_DOUBLE_EQ(p.force[0].z, -3.0);
  EXPECT_DOUBLE_EQ(frames[0].stress_volume[1][5], 3.0);
  EXPECT_DOUBLE_EQ(frames[1].particles.x[0].z, 0.7);
  // P = -(Sxx + Syy + Szz) / (3 V): 6e-9 Pa m^3 / (3 * 4/3 pi r^3) and 6e-9 / (3 V) for the grain.
  const auto pr = io::frame_pressure(frames[0]);
  const double v_rod = 4.0 / 3.0 * std::numbers::pi * std::pow(0.000125, 3);
  const double v_grain = 4.0 / 3.0 * std::numbers::pi * std::pow(0.0008, 3);
  EXPECT_NEAR(pr[0], 6e-9 / (3.0 * v_rod), 1e-12 * pr[0]);
  EXPECT_NEAR(pr[1], 6e-9 / (3.0 * v_grain), 1e-12 * pr[1]);
}

TEST(LammpsDump, MissingColumnsAndTruncatedFramesAreInputErrors) {
  std::string no_force = kDump;
  no_force.replace(no_force.find("f_fall[1]"), 9, "fq");
  EXPECT_THROW(io::for_each_dump_frame(write_text("rodpull_dump_bad1.txt", no_force), {}, [](const auto&) {}),
               InputError);
  const std::string truncated = std::string(kDump).substr(0, std::string(kDump).size() - 20);
  EXPECT_THROW(io::for_each_dump_frame(write_text("rodpull_dump_bad2.txt", truncated), {}, [](const auto&) {}),
               InputError);
}

TEST(LammpsLog, RunsMarkersAndWallTime) {
  const fs::path f = write_text("rodpull_log_test.lammps",
                                "LAMMPS (29 Sep 2021 - Update 2)\n"
                                "print \"RODPULL: prepared $(step)\"\n"
                                "Loop time of 2.5 on 1 procs for 20000 steps with 1243 atoms\n\n"
                                "Neighbor list builds = 17\n"
                                "RODPULL: prepared 25000 340\n"
                                "RODPULL: withdrawal_start 2000 340 528\n"
                                "Loop time of 0.125 on 2 procs for 2000 steps with 868 atoms\n"
                                "Neighbor list builds = 0\n"
                                "RODPULL: withdrawal_done 2000\n"
                                "Total wall time: 0:01:05\n");
  const io::LammpsLog log = io::read_lammps_log(f);
  EXPECT_EQ(log.version, "29 Sep 2021 - Update 2");
  ASSERT_EQ(log.runs.size(), 2u);
  EXPECT_EQ(log.runs[0].neighbor_builds, 17);
  EXPECT_EQ(log.runs[1].procs, 2);
  EXPECT_EQ(log.runs[1].steps, 2000u);
  EXPECT_EQ(log.runs[1].atoms, 868u);
  EXPECT_DOUBLE_EQ(log.runs[1].loop_time_s, 0.125);
  EXPECT_DOUBLE_EQ(log.total_wall_s, 65.0);
  // The echoed command ("print ...") is not a marker; the printed line is.
  ASSERT_EQ(io::marker_values(log, "prepared").size(), 2u);
  EXPECT_EQ(io::marker_values(log, "prepared")[0], "25000");
  EXPECT_EQ(io::marker_values(log, "withdrawal_done")[0], "2000");
  EXPECT_TRUE(io::marker_values(log, "absent").empty());
  EXPECT_THROW(io::read_lammps_log(write_text("rodpull_log_bad.lammps", "not a log\n")), InputError);
}

scenario::Scenario scenario_with(const std::vector<std::string>& sets) {
  return scenario::resolve(scenario::parse("", "test", sets), "test");
}

TEST(LammpsExperimentDeck, RefusesForceControlledWithdrawal) {
  try {
    (void)io::lammps_experiment_deck(scenario_with({"withdrawal.mode=force"}), false, 2e-3, {});
    FAIL() << "force control was exported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("withdrawal.mode"), std::string::npos) << e.what();
  }
}

// The standard outputs keep the deck near a bare withdrawal's cost on a long pull: at most 20 field
// frames, on multiples of measure.field_every, and the rod zone updated on the record's rows; full
// keeps rodpull's own schedule.
TEST(LammpsExperimentDeck, StandardDiagnosticsThinTheFieldFramesAndTheZoneUpdates) {
  // The paper's 5 d at 1e-3 sqrt(g d) and its time step: 5e7 steps.
  const scenario::Scenario paper = scenario_with({"withdrawal.travel_m=5e-3", "withdrawal.speed_m_s=9.899494937e-05",
                                                  "measure.field_every=1000", "output.sample_every=100"});
  ASSERT_GT(paper.withdrawal_steps, 49000000u);
  const io::DeckOutputs standard = io::deck_outputs(paper, io::DeckDiagnostics::standard);
  EXPECT_EQ(standard.field_every % 1000, 0u);
  EXPECT_LE(paper.withdrawal_steps / standard.field_every, io::kStandardFieldFrames);
  EXPECT_GT(paper.withdrawal_steps / standard.field_every, io::kStandardFieldFrames - 2);
  EXPECT_EQ(standard.zone_every, 100u);
  const io::DeckOutputs full = io::deck_outputs(paper, io::DeckDiagnostics::full);
  EXPECT_EQ(full.field_every, 1000u);
  EXPECT_EQ(full.zone_every, 1u);
  // A withdrawal shorter than 20 field intervals keeps every one.
  const scenario::Scenario short_pull = scenario_with({"withdrawal.travel_m=2e-6", "measure.field_every=500"});
  EXPECT_EQ(io::deck_outputs(short_pull, io::DeckDiagnostics::standard).field_every, 500u);
  const std::string deck = io::lammps_experiment_deck(paper, false, 2e-3, standard);
  EXPECT_NE(deck.find("group rodzone dynamic all region rodzone every 100\n"), std::string::npos);
  EXPECT_NE(deck.find("floor(step/" + std::to_string(standard.field_every) + ")"), std::string::npos);
  const std::string heavy = io::lammps_experiment_deck(paper, false, 2e-3, full);
  EXPECT_NE(heavy.find("group rodzone dynamic all region rodzone every 1\n"), std::string::npos);
  EXPECT_NE(heavy.find("floor(step/1000)"), std::string::npos);
}

TEST(LammpsExperimentDeck, MassRuleSelectsFixFreeze) {
  const std::string heavy = io::lammps_experiment_deck(scenario_with({}), false, 2e-3, {});
  const std::string own = io::lammps_experiment_deck(
      scenario_with({"rod.mass_rule=own_mass", "preparation.time_step_factor=1"}), false, 2e-3, {});
  EXPECT_NE(heavy.find("fix frz rod freeze"), std::string::npos);
  EXPECT_EQ(own.find("freeze"), std::string::npos);
  // Preparation: mu_prep while sedimenting, mu afterwards; drag c = g / v_t per unit mass.
  const std::string prep = io::lammps_experiment_deck(
      scenario_with({"preparation.mu_prep=0.05", "preparation.terminal_velocity_m_s=0.05"}), true, 2e-3, {});
  const auto first = prep.find("pair_style gran/hertz/history");
  const auto second = prep.find("pair_style gran/hertz/history", first + 1);
  ASSERT_NE(second, std::string::npos);
  EXPECT_NE(prep.substr(first, 200).find(" 0.050000000000000003 1\n"), std::string::npos) << prep.substr(first, 200);
  EXPECT_NE(prep.substr(second, 200).find(" 0.20000000000000001 1\n"), std::string::npos);
  EXPECT_NE(prep.find("variable dragz atom -196*mass*vz"), std::string::npos);
  EXPECT_EQ(prep.find("label tap"), std::string::npos);  // no taps by default
}

TEST(LammpsExperimentDeck, TapsAreALoopOfVelocityKicksBetweenSedimentAndTrim) {
  const std::string d = io::lammps_experiment_deck(
      scenario_with({"preparation.taps=3", "preparation.tap_amplitude=0.5", "preparation.tap_mu=0.01"}), true, 2e-3,
      {});
  const auto sed = d.find("RODPULL: sedimented"), tap = d.find("label tap"), trim = d.find("delete_atoms group trim");
  ASSERT_NE(tap, std::string::npos) << d;
  EXPECT_LT(sed, tap);
  EXPECT_LT(tap, trim);
  EXPECT_NE(d.find("variable itap loop 3\n"), std::string::npos);
  // v0 = 0.5 sqrt(g Dg) with the default grains (1.6 mm, g = 9.8): 0.0626099033699941 m/s.
  EXPECT_NE(d.find("velocity grains set NULL NULL 0.06260990336999"), std::string::npos) << d.substr(tap, 300);
  // One period, 0.05 s, at the preparation time step 5 dt.
  const std::string run = "run " + std::to_string(std::llround(0.05 / (5.0 * 1e-4 * std::sqrt(1e-3 / 9.8)))) + "\n";
  EXPECT_NE(d.substr(tap, 300).find(run), std::string::npos) << d.substr(tap, 300);
  EXPECT_NE(d.substr(d.rfind("pair_style", tap), 200).find(" 0.01 1\n"), std::string::npos);
}

}  // namespace
}  // namespace rodpull

namespace rodpull {
namespace {

TEST(LammpsData, SubnormalNumbersAsLammpsWritesThemAreRead) {
  const fs::path f = write_text("rodpull_subnormal.data",
                                "LAMMPS data file via write_data\n\n1 atoms\n2 atom types\n\n"
                                "-1 1 xlo xhi\n-1 1 ylo yhi\n0 2 zlo zhi\n\nAtoms # sphere\n\n"
                                "1 1 0.0016 2500 0 0 0.5 0 0 0\n\nVelocities\n\n1 1.96826e-319 0 -4e-320 0 0 0\n");
  const LammpsData d = read_lammps_data(f);
  EXPECT_EQ(d.particles.v[0].x, 1.96826e-319);
  EXPECT_EQ(d.particles.v[0].z, -4e-320);
}

}  // namespace
}  // namespace rodpull

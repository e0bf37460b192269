// Peer tier: rodpull and LAMMPS (gran/hertz/history) run the same configuration from the same
// data file and must agree to rounding.
//
// The configuration: 2,400 grains released from a dense lattice (spacing = largest diameter,
// velocities +-0.3 m/s) around the paper's rod in the 20 mm container, run 3,000 steps by rodpull
// so that the bed is mid-settling (many colliding and sliding contacts), then written to a data
// file with the rod moving up at 0.01 m/s (grain-rod contacts slide too). History is not part of
// a data file, so both engines start from it with zero tangential springs and build the history
// identically over the compared steps.
//
// Compared (grains only: LAMMPS fix freeze zeroes the rod's per-atom force in dumps):
//   step 300:  per-grain force and torque,   |dF_i| / max(|F_i|, m_i g) and
//              |dT_i| / max(|T_i|, R_i m_i g) (the weight floor keeps grains whose forces cancel
//              from dividing by ~0);
//   step 2300: per-grain position, |dx_i| / d with d = 1 mm;
//   every step: the total contact force on the rod (LAMMPS f_frz), |dF_rod| / |F_rod|.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "lammps_run.hpp"
#include "rodpull/core/constants.hpp"
#include "rodpull/engine/settling_bed.hpp"
#include "rodpull/io/lammps/data.hpp"
#include "rodpull/io/lammps/deck.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kPrepSteps = std::uint64_t{3000};  // rodpull only: bring the bed mid-settling
constexpr std::uint64_t kForceStep = 300;                  // forces and torques compared here
constexpr std::uint64_t kTotalSteps = 2300;                // positions compared here (2,000 steps later)
constexpr double kRodSpeed = 1.0e-3;                       // [m/s], ~10x the pull speed: sliding rod contacts
constexpr double kD = 1.0e-3;                              // length unit d [m]
constexpr ParticleId kIdShift = 1;                         // LAMMPS ids start at 1

/// Per-particle state of rodpull, keyed by LAMMPS id, in the dump's layout.
std::map<std::uint64_t, peer::DumpAtom> snapshot(const Simulation& sim) {
  std::map<std::uint64_t, peer::DumpAtom> out;
  const ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    peer::DumpAtom a;
    a.type = p.species[i] == Species::rod ? 2 : 1;
    a.x = p.x[i], a.v = p.v[i], a.f = p.force[i], a.omega = p.omega[i], a.torque = p.torque[i];
    out[p.id[i]] = a;
  }
  return out;
}

struct PeerRun {
  std::map<std::uint64_t, peer::DumpAtom> engine_at_force_step, engine_at_end;
  std::map<std::uint64_t, peer::DumpAtom> lammps_at_force_step, lammps_at_end;
  std::map<std::uint64_t, Vec3> engine_rod_force, lammps_rod_force;
  std::map<std::uint64_t, double> mass, radius;  // by LAMMPS id
  std::size_t contacts = 0, sliding = 0;         // rodpull's pairs at the force step
};

/// Touching pairs, and those at the Coulomb limit (|F_t| = mu |F_n| to 1e-9), of the last force pass.
void count_sliding(const Simulation& sim, std::size_t& contacts, std::size_t& sliding) {
  const PairList& pl = sim.neighbors().pairs();
  const double mu = sim.config().contact.mu;
  contacts = sliding = 0;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const double f2 = norm2(pl.force[k]);
    if (f2 == 0.0) continue;
    ++contacts;
    const double ft = norm(pl.n_cross_ft[k]);  // n x F_t has the length of F_t
    const double fn = std::sqrt(std::max(0.0, f2 - ft * ft));
    if (ft >= mu * fn * (1.0 - 1e-9)) ++sliding;
  }
}

/// Prepares the configuration, runs both engines from the same data file, returns both records.
/// `shaking`: the container's vibration over the compared steps (none by default).
PeerRun run_both(const std::string& name, const Vibration& shaking = {}) {
  PeerRun r;
  const fs::path dir = fs::path(RODPULL_PEER_WORKDIR) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);

  // 1. The mid-settling state, made by rodpull.
  SettlingBedSpec spec;
  spec.grains = 2400;
  spec.lattice_spacing = 0.92;
  spec.initial_speed = 0.3;
  Simulation prep = make_settling_bed(spec);
  prep.setup();
  prep.run(kPrepSteps);
  prep.set_kinematic_velocity({0.0, 0.0, kRodSpeed});
  SimulationConfig cfg = prep.config();
  cfg.container.vibration = shaking;
  const double rod_travel = kRodSpeed * cfg.dt * static_cast<double>(kTotalSteps);
  write_lammps_data(dir / "state.data", prep.particles(),
                    enclosing_box(prep.particles(), 5.0 * kD, rod_travel + 5.0 * kD), "rodpull peer test, mid-settling",
                    kIdShift);

  // 2. LAMMPS from the data file.
  LammpsDeckOptions opt;
  opt.default_steps = kTotalSteps;
  opt.kinematic_velocity = {0.0, 0.0, kRodSpeed};
  opt.dump_steps = {kForceStep, kTotalSteps};
  opt.rod_force_every = 1;
  write_lammps_deck(dir / "in.peer", cfg, opt);
  const int rc = peer::run_lammps(dir, "in.peer");
  if (rc != 0) {
    ADD_FAILURE() << "lmp failed (status " << rc << "); see " << (dir / "log.lammps");
    return r;
  }
  r.lammps_at_force_step = peer::read_dump(dir / ("dump." + std::to_string(kForceStep) + ".txt"));
  r.lammps_at_end = peer::read_dump(dir / ("dump." + std::to_string(kTotalSteps) + ".txt"));
  r.lammps_rod_force = peer::read_rod_force(dir / opt.rod_force_file);

  // 3. rodpull from the very same file.
  LammpsData data = read_lammps_data(dir / "state.data");
  for (std::size_t i = 0; i < data.particles.size(); ++i) {
    r.mass[data.particles.id[i]] = data.particles.mass[i];
    r.radius[data.particles.id[i]] = data.particles.radius[i];
  }
  Simulation sim(cfg, std::move(data.particles));
  sim.set_kinematic_velocity({0.0, 0.0, kRodSpeed});
  sim.setup();
  r.engine_rod_force[0] = sim.kinematic_force();
  while (sim.step_count() < kTotalSteps) {
    sim.step();
    r.engine_rod_force[sim.step_count()] = sim.kinematic_force();
    if (sim.step_count() == kForceStep) {
      r.engine_at_force_step = snapshot(sim);
      count_sliding(sim, r.contacts, r.sliding);
    }
  }
  r.engine_at_end = snapshot(sim);
  return r;
}

class Peer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!peer::lammps_available()) FAIL() << peer::kMissingLammps;
  }
};

TEST_F(Peer, ForcesAndTorquesAgreeAfter300Steps) {
  const PeerRun r = run_both("forces");
  ASSERT_FALSE(r.lammps_at_force_step.empty());
  ASSERT_EQ(r.lammps_at_force_step.size(), r.engine_at_force_step.size());
  const double g = paper::gravity_m_s2;
  double max_f = 0.0, max_t = 0.0;
  std::size_t grains = 0;
  for (const auto& [id, l] : r.lammps_at_force_step) {
    if (l.type != 1) continue;
    ++grains;
    const peer::DumpAtom& e = r.engine_at_force_step.at(id);
    const double m = r.mass.at(id), rad = r.radius.at(id);
    const double ef = norm(e.f - l.f) / std::max(norm(l.f), m * g);
    const double et = norm(e.torque - l.torque) / std::max(norm(l.torque), rad * m * g);
    max_f = std::max(max_f, ef);
    max_t = std::max(max_t, et);
  }
  std::printf("peer: %zu grains, %zu contacts, %zu sliding at step %llu\n", grains, r.contacts, r.sliding,
              static_cast<unsigned long long>(kForceStep));
  std::printf("peer: max relative deviation at step %llu: force %.3e, torque %.3e\n",
              static_cast<unsigned long long>(kForceStep), max_f, max_t);
  EXPECT_GE(grains, 2000u);
  EXPECT_GT(r.sliding, r.contacts / 10) << "the configuration should have many sliding contacts";
  EXPECT_LT(max_f, 1e-9);
  EXPECT_LT(max_t, 1e-9);
}

TEST_F(Peer, PositionsAgreeAfter2000MoreSteps) {
  const PeerRun r = run_both("positions");
  ASSERT_FALSE(r.lammps_at_end.empty());
  ASSERT_EQ(r.lammps_at_end.size(), r.engine_at_end.size());
  double max_dx = 0.0;
  for (const auto& [id, l] : r.lammps_at_end) {
    const peer::DumpAtom& e = r.engine_at_end.at(id);
    max_dx = std::max(max_dx, norm(e.x - l.x) / kD);
  }
  std::printf("peer: max position deviation at step %llu: %.3e d\n", static_cast<unsigned long long>(kTotalSteps),
              max_dx);
  EXPECT_LT(max_dx, 1e-8);
}

TEST_F(Peer, RodForceAgreesEveryStep) {
  const PeerRun r = run_both("rodforce");
  ASSERT_FALSE(r.lammps_rod_force.empty());
  double max_rel = 0.0, at_end = 0.0;
  std::size_t compared = 0;
  for (std::uint64_t s = 1; s <= kTotalSteps; ++s) {
    const auto l = r.lammps_rod_force.find(s);
    ASSERT_NE(l, r.lammps_rod_force.end()) << "no LAMMPS rod force at step " << s;
    const Vec3& e = r.engine_rod_force.at(s);
    const double scale = norm(l->second);
    if (scale == 0.0) {
      EXPECT_EQ(norm(e), 0.0) << "step " << s;
      continue;
    }
    ++compared;
    const double rel = norm(e - l->second) / scale;
    max_rel = std::max(max_rel, rel);
    if (s == kTotalSteps) at_end = rel;
  }
  std::printf("peer: rod force over %zu steps: max relative deviation %.3e (%.3e at step %llu)\n", compared, max_rel,
              at_end, static_cast<unsigned long long>(kTotalSteps));
  // Mid-settling, grains hit the rod intermittently: require a rod force on many steps.
  EXPECT_GT(compared, 500u);
  EXPECT_LT(max_rel, 1e-6);
}

// The container shaken vertically from the data file's step on (LAMMPS: fix wall/gran ... wiggle
// z A period on both walls): 20 um at 1 kHz (Gamma 80, wall speed 0.13 m/s, 2.3 periods over the
// compared steps), so that the floor hits the settling grains hard and the side wall slides
// along the grains touching it. Everything compared as for the container at rest.
TEST_F(Peer, ShakenContainerAgrees) {
  Vibration shaking;
  shaking.amplitude = 20e-6;
  shaking.period = 1e-3;
  shaking.axis = VibrationAxis::vertical;
  shaking.first_step = 0;
  shaking.end_step = ~std::uint64_t{0};
  const PeerRun r = run_both("shaken_engine", shaking);
  ASSERT_FALSE(r.lammps_at_force_step.empty());
  ASSERT_FALSE(r.lammps_at_end.empty());
  const double g = paper::gravity_m_s2;
  double max_f = 0.0, max_dx = 0.0, max_rel = 0.0;
  for (const auto& [id, l] : r.lammps_at_force_step) {
    if (l.type != 1) continue;
    const peer::DumpAtom& e = r.engine_at_force_step.at(id);
    max_f = std::max(max_f, norm(e.f - l.f) / std::max(norm(l.f), r.mass.at(id) * g));
  }
  for (const auto& [id, l] : r.lammps_at_end) max_dx = std::max(max_dx, norm(r.engine_at_end.at(id).x - l.x) / kD);
  std::size_t compared = 0;
  for (std::uint64_t s = 1; s <= kTotalSteps; ++s) {
    const auto l = r.lammps_rod_force.find(s);
    ASSERT_NE(l, r.lammps_rod_force.end()) << "no LAMMPS rod force at step " << s;
    if (norm(l->second) == 0.0) continue;
    ++compared;
    max_rel = std::max(max_rel, norm(r.engine_rod_force.at(s) - l->second) / norm(l->second));
  }
  std::printf(
      "peer, shaken container: force at step %llu %.3e, position at step %llu %.3e d, rod force over %zu "
      "steps %.3e\n",
      static_cast<unsigned long long>(kForceStep), max_f, static_cast<unsigned long long>(kTotalSteps), max_dx,
      compared, max_rel);
  EXPECT_LT(max_f, 1e-9);
  EXPECT_LT(max_dx, 1e-8);
  EXPECT_GT(compared, 500u);
  EXPECT_LT(max_rel, 1e-6);
}

}  // namespace
}  // namespace rodpull

// The contact forces of LAMMPS per-contact dumps (io/lammps/contacts): normal forces rebuilt from
// an end-of-step dump against rodpull's own engine evaluating the same contacts in its force
// pass (an independent implementation of the same law), the stress of explicit contact forces
// against closed forms, and the refusals of malformed dumps.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/lammps/contacts.hpp"
#include "rodpull/io/lammps/dump.hpp"
#include "rodpull/measure/stress.hpp"
#include "rodpull_test/fixtures.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull::test {
namespace {

namespace fs = std::filesystem;

const char* kBox = "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\n";

/// Two grains pressed together and approaching, a third grain on the first, and a moving,
/// frozen rod sphere against the second: every contact has a damping term.
Simulation contact_state() {
  SimulationConfig cfg = bare_config();
  cfg.sort_on_rebuild = false;
  cfg.kinematic_mass = KinematicMass::infinite;
  const double R = 0.8e-3, r = 0.125e-3;
  const Vec3 n1 = (1.0 / std::sqrt(1.0125)) * Vec3{1.0, 0.1, 0.05},
             n2 = (1.0 / std::sqrt(1.0125)) * Vec3{0.1, 0.05, 1.0};
  const Vec3 x1 = (1.9 * R - 3e-6) * n1;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  p.add(1, Species::grain, 0.9 * R, paper::density_kg_m3, x1);
  p.add(2, Species::grain, 1.1 * R, paper::density_kg_m3, (2.1 * R - 4e-6) * n2);
  p.add(3, Species::rod, r, paper::density_kg_m3, x1 + (0.9 * R + r - 2e-6) * n1, true);
  Simulation sim(cfg, std::move(p));
  auto& q = sim.particles();
  q.v[0] = {0.02, -0.01, 0.005};
  q.v[1] = {-0.03, 0.004, 0.0};
  q.v[2] = {0.001, 0.0, -0.015};
  q.omega[0] = {3.0, -1.0, 2.0};
  sim.set_kinematic_velocity({0.0, 0.0, 1e-3});
  sim.setup();
  return sim;
}

/// The state as LAMMPS dumps it after the step: velocities after the second half kick, ids + 1.
std::string end_of_step_dump(const Simulation& sim, std::uint64_t step, double dt) {
  const ParticleStore& p = sim.particles();
  std::string d = fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n{}", step, p.size(), kBox);
  d += "ITEM: ATOMS id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3]\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = p.kinematic[i] || step == 0 ? p.v[i] : p.v[i] + (0.5 * dt / p.mass[i]) * p.force[i];
    d += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                     p.id[i] + 1, p.kinematic[i] ? 2 : 1, p.radius[i], p.x[i].x, p.x[i].y, p.x[i].z, v.x, v.y, v.z,
                     p.force[i].x, p.force[i].y, p.force[i].z);
  }
  return d;
}

std::string pair_dump(const Simulation& sim, std::uint64_t step) {
  const ParticleStore& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  std::string rows;
  std::size_t n = 0;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    if (norm(pl.force[k]) == 0.0) continue;
    rows += fmt::format("{} {}\n", p.id[pl.first[k]] + 1, p.id[pl.second[k]] + 1);
    ++n;
  }
  return fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\n{}ITEM: ENTRIES c_p[1] c_p[2]\n{}", step, n,
                     kBox, rows);
}

io::LammpsContactLaw law_of(const Simulation& sim) {
  return {sim.config().contact.k_n, sim.config().contact.gamma_n, sim.config().dt, true};
}

/// Engine normal force (force on first . n) by the ordered pair of ids.
std::map<std::pair<ParticleId, ParticleId>, double> engine_normals(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  std::map<std::pair<ParticleId, ParticleId>, double> out;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const auto i = pl.first[k], j = pl.second[k];
    const Vec3 del = p.x[i] - p.x[j];
    if (norm(pl.force[k]) > 0.0) out[{p.id[i], p.id[j]}] = dot(pl.force[k], del) / norm(del);
  }
  return out;
}

TEST(LammpsContacts, NormalForcesOfTheForcePassFromAnEndOfStepDump) {
  const Simulation sim = contact_state();
  const auto want = engine_normals(sim);
  ASSERT_EQ(want.size(), 3u) << "three touching pairs";
  const double dt = sim.config().dt;
  for (std::uint64_t step : {std::uint64_t{0}, std::uint64_t{40}}) {
    const fs::path atoms = write_text("rodpull_contacts_atoms.txt", end_of_step_dump(sim, step, dt));
    const fs::path pairs = write_text("rodpull_contacts_pairs.txt", pair_dump(sim, step));
    std::size_t seen = 0;
    double effect = 0.0;
    io::for_each_contact_frame(atoms, pairs, sim.particles(), 1, law_of(sim), false, {},
                               [&](const io::ContactFrame& f) {
                                 const ParticleStore& p = *f.particles;
                                 for (const measure::PairForce& c : f.contacts.pairs) {
                                   const Vec3 del = p.x[c.first] - p.x[c.second];
                                   const double fn = dot(c.force, del) / norm(del);
                                   const double ref = want.at({p.id[c.first], p.id[c.second]});
                                   EXPECT_NEAR(fn, ref, 1e-12 * std::fabs(ref)) << "step " << step;
                                   // Normal only: parallel to the line of centres.
                                   EXPECT_NEAR(norm(c.force), std::fabs(fn), 1e-12 * std::fabs(fn));
                                   ++seen;
                                 }
                                 effect = f.max_half_step_effect;
                               });
    EXPECT_EQ(seen, 3u);
    if (step == 0)
      EXPECT_EQ(effect, 0.0) << "the setup has no half kick";
    else
      EXPECT_GT(effect, 1e-9) << "the kick matters, so undoing it is tested";
  }
}

TEST(LammpsContacts, PressureOfExplicitForcesIsThePressureOfTheEngine) {
  // Pressure is the trace: only normal forces enter it (the engine's also carry friction).
  const Simulation sim = contact_state();
  const fs::path atoms = write_text("rodpull_contacts_atoms2.txt", end_of_step_dump(sim, 40, sim.config().dt));
  const fs::path pairs = write_text("rodpull_contacts_pairs2.txt", pair_dump(sim, 40));
  const auto want = measure::particle_pressure(sim);
  io::for_each_contact_frame(atoms, pairs, sim.particles(), 1, law_of(sim), false, {}, [&](const io::ContactFrame& f) {
    const auto got = measure::particle_pressure(*f.particles, sim.config().container, sim.container_pose(), f.contacts);
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(got[i], want[i], 1e-12 * std::fabs(want[i])) << "particle " << i;
  });
}

TEST(LammpsContacts, RodPlacedFromTheRecordWhenTheDumpHasOnlyGrains) {
  const Simulation sim = contact_state();
  std::string text = end_of_step_dump(sim, 40, sim.config().dt);
  // Drop the rod sphere (id 4, the last line) from the atoms.
  text.erase(text.find("\n4 2 ") + 1);
  text.replace(text.find("NUMBER OF ATOMS\n4"), 17, "NUMBER OF ATOMS\n3");
  const fs::path atoms = write_text("rodpull_contacts_atoms3.txt", text);
  const fs::path pairs = write_text("rodpull_contacts_pairs3.txt", pair_dump(sim, 40));
  // The "bed": the rod 1e-5 m lower, so that dz = 1e-5 m puts it back.
  ParticleStore bed = sim.particles();
  bed.x[3].z -= 1e-5;
  const auto want = engine_normals(sim);
  std::size_t rod_pairs = 0;
  io::for_each_contact_frame(
      atoms, pairs, bed, 1, law_of(sim), false,
      [](std::uint64_t) {
        return io::RodPlacement{1e-5, 1e-3};
      },
      [&](const io::ContactFrame& f) {
        const ParticleStore& p = *f.particles;
        for (const measure::PairForce& c : f.contacts.pairs) {
          if (!p.kinematic[c.first] && !p.kinematic[c.second]) continue;
          const Vec3 del = p.x[c.first] - p.x[c.second];
          const double ref = want.at({p.id[c.first], p.id[c.second]});
          EXPECT_NEAR(dot(c.force, del) / norm(del), ref, 1e-9 * std::fabs(ref));
          ++rod_pairs;
        }
      });
  EXPECT_EQ(rod_pairs, 1u);
}

TEST(LammpsContacts, MalformedDumpsAreInputErrors) {
  const Simulation sim = contact_state();
  const auto law = law_of(sim);
  const std::string atoms = end_of_step_dump(sim, 40, sim.config().dt);
  const std::string pairs = pair_dump(sim, 40);
  auto run = [&](const std::string& a, const std::string& b) {
    io::for_each_contact_frame(write_text("rodpull_contacts_bad_a.txt", a), write_text("rodpull_contacts_bad_b.txt", b),
                               sim.particles(), 1, law, false, {}, [](const io::ContactFrame&) {});
  };
  EXPECT_NO_THROW(run(atoms, pairs));
  std::string other_step = pairs;
  other_step.replace(other_step.find("TIMESTEP\n40"), 11, "TIMESTEP\n41");
  EXPECT_THROW(run(atoms, other_step), InputError) << "the two dumps hold different steps";
  std::string stranger = pairs;
  stranger.replace(stranger.find("ENTRIES c_p[1] c_p[2]\n") + 22, 1, "9");  // atom 9 is not in the frame
  EXPECT_THROW(run(atoms, stranger), InputError);
  std::string three = pairs;
  three.replace(three.find("c_p[2]"), 6, "c_p[2] c_f");
  EXPECT_THROW(run(atoms, three), InputError) << "the pair dump holds the two ids only";
  EXPECT_THROW(run(atoms, pairs + pairs), InputError) << "a pair frame beyond the last atom frame";
  std::string no_velocity = atoms;
  no_velocity.replace(no_velocity.find(" vx vy vz"), 9, "");
  EXPECT_THROW(run(no_velocity, pairs), InputError) << "velocities are needed for the damping";
}

TEST(LammpsContacts, LocalDumpFramesOneAtATime) {
  const fs::path f =
      write_text("rodpull_local_dump.txt", std::string("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n2\n") + kBox +
                                               "ITEM: ENTRIES c_a[1] c_a[2] c_b\n1 2 0.5\n3 4 -1.25e-3 \n"
                                               "ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ENTRIES\n0\n" +
                                               kBox + "ITEM: ENTRIES c_a[1] c_a[2] c_b\n");
  io::LocalDumpReader r(f);
  io::LocalFrame fr;
  ASSERT_TRUE(r.next(fr));
  EXPECT_EQ(fr.step, 0u);
  ASSERT_EQ(fr.rows(), 2u);
  EXPECT_EQ(fr.columns[2], "c_b");
  EXPECT_DOUBLE_EQ(fr.at(1, 0), 3.0);
  EXPECT_DOUBLE_EQ(fr.at(1, 2), -1.25e-3);
  ASSERT_TRUE(r.next(fr));
  EXPECT_EQ(fr.step, 1000u);
  EXPECT_EQ(fr.rows(), 0u);
  EXPECT_FALSE(r.next(fr));
  io::LocalDumpReader bad(
      write_text("rodpull_local_bad.txt",
                 std::string("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n1\n") + kBox + "ITEM: ENTRIES c_a c_b\n1\n"));
  EXPECT_THROW(bad.next(fr), InputError) << "a row with too few numbers";
}

TEST(Stress, ExplicitContactForcesFollowEquationThree) {
  // Two spheres with a given normal force and one of them on the floor with a given wall force:
  // sigma = -(lever) f (x) n / V, lever R - delta/2 (contact point) toward the partner and the wall.
  const double R1 = 0.8e-3, R2 = 0.7e-3, delta = 2e-6, fn = 3e-3, fw = 1e-3;
  ParticleStore p;
  p.add(0, Species::grain, R1, paper::density_kg_m3, {0, 0, R1 - 1e-6});
  p.add(1, Species::grain, R2, paper::density_kg_m3, {R1 + R2 - delta, 0, R1 - 1e-6});
  Container box;
  box.radius = 0.0;
  box.has_floor = true;
  box.floor_z = 0.0;
  measure::ContactForces c;
  c.pairs.push_back({0, 1, {-fn, 0, 0}});  // repulsion: the force on 0 points away from 1
  c.wall_side.assign(2, Vec3{});
  c.wall_floor = {{0, 0, fw}, {0, 0, 0}};
  const auto s = measure::particle_stress(p, box, box.home(), c);
  const double V1 = 4.0 / 3.0 * std::numbers::pi * R1 * R1 * R1, V2 = 4.0 / 3.0 * std::numbers::pi * R2 * R2 * R2;
  EXPECT_NEAR(s[0](0, 0), -(R1 - delta / 2) * fn / V1, 1e-12 * fn / V1 * R1);
  EXPECT_NEAR(s[1](0, 0), -(R2 - delta / 2) * fn / V2, 1e-12 * fn / V2 * R2);
  EXPECT_NEAR(s[0](2, 2), -(R1 - 0.5e-6) * fw / V1, 1e-12 * fw / V1 * R1) << "floor overlap 1e-6 m";
  EXPECT_EQ(s[1](2, 2), 0.0);
  measure::StressOptions no_walls;
  no_walls.include_walls = false;
  EXPECT_EQ(measure::particle_stress(p, box, box.home(), c, no_walls)[0](2, 2), 0.0);
  c.pairs.push_back({0, 5, {1, 0, 0}});
  EXPECT_THROW((void)measure::particle_stress(p, box, box.home(), c), RunError);
}

}  // namespace
}  // namespace rodpull::test

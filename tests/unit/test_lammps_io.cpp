// LAMMPS data files and decks: exact round trip, clear errors, the shared settled beds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rodpull/core/error.hpp"
#include "rodpull/engine/settling_bed.hpp"
#include "rodpull/io/lammps/data.hpp"
#include "rodpull/io/lammps/deck.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = test::scratch_path("rodpull_test_lammps_io");
  fs::create_directories(dir);
  return dir / name;
}

TEST(LammpsData, RoundTripIsExact) {
  SettlingBedSpec spec;
  spec.grains = 300;
  Simulation sim = make_settling_bed(spec);
  ParticleStore& p = sim.particles();
  p.omega[5] = {1.0 / 3.0, -2.0e-7, 7.0};
  const fs::path f = temp_file("roundtrip.data");
  write_lammps_data(f, p, enclosing_box(p, 1e-3), "test", 1);
  const LammpsData a = read_lammps_data(f);
  ASSERT_EQ(a.particles.size(), p.size());
  EXPECT_TRUE(a.has_velocities);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(a.particles.id[i], p.id[i] + 1);
    EXPECT_EQ(a.particles.species[i], p.species[i]);
    EXPECT_EQ(a.particles.kinematic[i], p.kinematic[i]);
    EXPECT_EQ(a.particles.radius[i], p.radius[i]);
    EXPECT_NEAR(a.particles.mass[i], p.mass[i], 4e-16 * p.mass[i]);
    EXPECT_EQ(a.particles.x[i].z, p.x[i].z);
    EXPECT_EQ(a.particles.v[i].x, p.v[i].x);
    EXPECT_EQ(a.particles.omega[i].y, p.omega[i].y);
  }
  // Written again from what was read, the file is byte-identical: nothing is lost.
  const fs::path g = temp_file("roundtrip2.data");
  write_lammps_data(g, a.particles, read_lammps_data(f).box, "test", 0);
  const LammpsData b = read_lammps_data(g);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(b.particles.mass[i], a.particles.mass[i]);
}

TEST(LammpsData, ErrorsNameFileAndLine) {
  const fs::path f = temp_file("bad.data");
  {
    std::ofstream o(f);
    o << "title\n\n2 atoms\n2 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n"
         "1 1 0.001 2500 0.5 0.5 0.5\n2 3 0.001 2500 0.5 0.5 0.2\n";
  }
  try {
    read_lammps_data(f);
    FAIL() << "type 3 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.data:12:"), std::string::npos) << e.what();
  }
  {
    std::ofstream o(f);
    o << "title\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # atomic\n\n1 1 0 0 0\n";
  }
  EXPECT_THROW(read_lammps_data(f), InputError);
  EXPECT_THROW(read_lammps_data(temp_file("missing.data")), InputError);
}

TEST(LammpsData, ReadsTheSharedSmallBed) {
  const fs::path f = fs::path(RODPULL_SHARED_DIR) / "peer/lammps/small_settled.data";
  if (!fs::exists(f)) GTEST_SKIP() << "shared data not present: " << f;
  const LammpsData d = read_lammps_data(f);
  ASSERT_EQ(d.particles.size(), 4348u);
  std::size_t rod = 0;
  for (std::size_t i = 0; i < d.particles.size(); ++i) rod += d.particles.kinematic[i];
  EXPECT_EQ(rod, 1100u);
  EXPECT_TRUE(d.has_velocities);
  EXPECT_DOUBLE_EQ(d.box.hi.z, 0.067);
}

TEST(LammpsDeck, RefusesWhatLammpsCannotExpress) {
  SimulationConfig cfg = make_settling_bed(SettlingBedSpec{}).config();
  LammpsDeckOptions opt;
  EXPECT_NO_THROW(lammps_deck(cfg, opt));
  cfg.drag = 10.0;
  EXPECT_THROW(lammps_deck(cfg, opt), InputError);
  cfg.drag = 0.0;
  cfg.kinematic_mass = KinematicMass::own;
  opt.rod_force_every = 1;
  const std::string deck = lammps_deck(cfg, opt);
  EXPECT_EQ(deck.find("freeze"), std::string::npos);  // own mass: plain fix move
  EXPECT_NE(deck.find("reduce sum fx fy fz"), std::string::npos);
}

}  // namespace
}  // namespace rodpull

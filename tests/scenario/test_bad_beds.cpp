// A bed file is checked before a withdrawal starts from it: a state no simulation can start
// from (non-finite values, radius or mass <= 0, duplicate ids, unknown species, datasets of the
// wrong length or kind), grains outside the container, or a bed prepared for another scenario
// (depth, container, grain size) is refused with exit 1, a message naming the file, the
// particle or key, the value and what is allowed, and no output directory. Before, each of
// these exited 0 (or hung: an infinite velocity sent the neighbour grid into an endless loop).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <hdf5.h>

#include "rodpull_test/cli.hpp"
#include "rodpull_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using rodpull::test::run_cli;

const char* kSmall =
    " --set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008"
    " --set preparation.relax_block_steps=5000 --set preparation.final_steps=5000";

fs::path small_bed() {
  static const fs::path dir = [] {
    const fs::path d = rodpull::test::scratch_path("rodpull_bad_beds_source");
    fs::remove_all(d);
    const auto o = run_cli("prepare --out " + d.string() + kSmall);
    EXPECT_EQ(o.rc, 0) << o.output;
    return d;
  }();
  return dir / "bed.h5";
}

/// Open a copy of the bed for writing, change its particles (the group /particles), close it.
fs::path corrupted(const std::string& name, const std::function<void(hid_t)>& change) {
  const fs::path p = rodpull::test::scratch_path("rodpull_bad_bed_" + name + ".h5");
  fs::copy_file(small_bed(), p, fs::copy_options::overwrite_existing);
  const hid_t f = H5Fopen(p.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  const hid_t g = H5Gopen2(f, "particles", H5P_DEFAULT);
  EXPECT_GE(g, 0);
  change(g);
  H5Gclose(g);
  H5Fclose(f);
  return p;
}

std::vector<double> read_doubles(hid_t f, const char* name) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  std::vector<double> v(static_cast<std::size_t>(n));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(ds);
  return v;
}

void write_doubles(hid_t f, const char* name, const std::vector<double>& v) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(ds);
}

void edit_doubles(hid_t f, const char* name, std::size_t at, double value) {
  auto v = read_doubles(f, name);
  v.at(at) = value;
  write_doubles(f, name, v);
}

void edit_u32(hid_t f, const char* name, std::size_t at, unsigned value) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  std::vector<unsigned> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
  H5Dread(ds, H5T_NATIVE_UINT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  v.at(at) = value;
  H5Dwrite(ds, H5T_NATIVE_UINT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(ds);
}

/// Replace a dataset by `rows` x `cols` doubles of `value` (or, with as_string, by strings).
void replace(hid_t f, const char* name, hsize_t rows, hsize_t cols, bool as_string = false) {
  H5Ldelete(f, name, H5P_DEFAULT);
  const hsize_t dims[2] = {rows, cols};
  const hid_t sp = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  hid_t type = H5T_NATIVE_DOUBLE;
  if (as_string) {
    type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 8);
  }
  const hid_t ds = H5Dcreate2(f, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (as_string) {
    std::vector<char> text(rows * cols * 8, '1');
    H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
    H5Tclose(type);
  } else {
    std::vector<double> v(rows * cols, 1e-4);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  }
  H5Dclose(ds);
  H5Sclose(sp);
}

std::size_t particles(hid_t f) { return read_doubles(f, "radius").size(); }

/// The index of the last grain (the file's order is the engine's spatial order, so the rod's
/// spheres may stand anywhere).
std::size_t a_grain(hid_t f) {
  const hid_t ds = H5Dopen2(f, "kinematic", H5P_DEFAULT);
  std::vector<unsigned char> kin(particles(f));
  H5Dread(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, kin.data());
  H5Dclose(ds);
  std::size_t i = kin.size() - 1;
  while (kin[i] != 0) --i;
  return i;
}

void expect_refused(const fs::path& bed, const std::string& extra, std::initializer_list<const char*> words) {
  const fs::path out = rodpull::test::scratch_path("rodpull_bad_bed_out");
  fs::remove_all(out);
  const auto o = run_cli("pull --bed " + bed.string() + " --out " + out.string() + kSmall +
                         " --set withdrawal.travel_m=2e-6" + extra);
  EXPECT_EQ(o.rc, 1) << o.output;
  for (const char* w : words) EXPECT_NE(o.output.find(w), std::string::npos) << w << "\n" << o.output;
  EXPECT_NE(o.output.find(bed.string()), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(BadBed, TheUntouchedBedIsAccepted) {
  const fs::path out = rodpull::test::scratch_path("rodpull_bad_bed_good_out");
  fs::remove_all(out);
  const auto o = run_cli("pull --bed " + small_bed().string() + " --out " + out.string() + kSmall +
                         " --set withdrawal.travel_m=2e-6");
  EXPECT_EQ(o.rc, 0) << o.output;
  fs::remove_all(out);
}

TEST(BadBed, NonFiniteValuesAreRefused) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  expect_refused(corrupted("inf_velocity", [](hid_t f) { edit_doubles(f, "velocity", 3 * a_grain(f), inf); }), "",
                 {"velocity", "finite"});
  expect_refused(corrupted("nan_position", [](hid_t f) { edit_doubles(f, "position", 3 * a_grain(f) + 2, NAN); }), "",
                 {"position", "finite"});
  expect_refused(corrupted("nan_spin", [](hid_t f) { edit_doubles(f, "angular_velocity", 0, NAN); }), "",
                 {"angular velocity", "finite"});
}

TEST(BadBed, RadiusMassIdsAndSpeciesAreChecked) {
  expect_refused(corrupted("zero_radius", [](hid_t f) { edit_doubles(f, "radius", a_grain(f), 0.0); }), "",
                 {"radius 0", "> 0"});
  expect_refused(corrupted("negative_radius", [](hid_t f) { edit_doubles(f, "radius", a_grain(f), -1e-4); }), "",
                 {"radius", "> 0"});
  expect_refused(corrupted("zero_mass", [](hid_t f) { edit_doubles(f, "mass", a_grain(f), 0.0); }), "",
                 {"mass 0", "> 0"});
  expect_refused(corrupted("duplicate_id", [](hid_t f) { edit_u32(f, "id", a_grain(f), 0); }), "",
                 {"duplicate id", "unique"});
  expect_refused(corrupted("species",
                           [](hid_t f) {
                             const hid_t ds = H5Dopen2(f, "species", H5P_DEFAULT);
                             const hid_t sp = H5Dget_space(ds);
                             std::vector<unsigned char> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
                             H5Dread(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
                             v.back() = 7;
                             H5Dwrite(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
                             H5Sclose(sp);
                             H5Dclose(ds);
                           }),
                 "", {"species 7", "allowed"});
}

TEST(BadBed, DatasetsOfTheWrongLengthOrKindAreRefused) {
  expect_refused(corrupted("short_radius", [](hid_t f) { replace(f, "radius", particles(f) - 1, 1); }), "",
                 {"'radius'", "rows"});
  expect_refused(corrupted("string_positions", [](hid_t f) { replace(f, "position", particles(f), 3, true); }), "",
                 {"'particles/position'", "numbers"});
  expect_refused(corrupted("flat_positions", [](hid_t f) { replace(f, "position", 3 * particles(f), 1); }), "",
                 {"'particles/position'", "column"});
}

TEST(BadBed, GrainsOutsideTheContainerAndAnotherScenarioAreRefused) {
  expect_refused(corrupted("outside", [](hid_t f) { edit_doubles(f, "position", 3 * a_grain(f), 0.1); }), "",
                 {"outside the scenario's container"});
  // The untouched bed under another depth, container or grain size than it was prepared for.
  expect_refused(small_bed(), " --set rod.depth_m=0.005", {"rod.depth_m", "0.008"});
  expect_refused(small_bed(), " --set container.diameter_m=0.014", {"container.diameter_m", "0.012"});
  expect_refused(small_bed(), " --set grains.diameter_m=0.0018", {"grains.diameter_m", "0.0016"});
}

// Non-finite values in every kind of state file (issue 27): a withdrawal checkpoint that resume
// would continue from, and a LAMMPS data file given as the bed.
TEST(BadBed, NonFiniteCheckpointAndDataFileAreRefused) {
  const fs::path run = rodpull::test::scratch_path("rodpull_bad_ckpt_run");
  fs::remove_all(run);
  auto o = run_cli("pull --bed " + small_bed().string() + " --out " + run.string() + kSmall +
                   " --set withdrawal.travel_m=4e-6 --set output.checkpoint_every=2000");
  ASSERT_EQ(o.rc, 0) << o.output;
  // As a run interrupted after its checkpoint: no final outputs, run.json still running.
  fs::rename(run / "timeseries.csv", run / "timeseries.csv.partial");
  for (const char* f : {"result.json", "final.h5"}) fs::remove(run / f);
  {
    std::ifstream in(run / "run.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("\"complete\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 10, "\"running\"");
    std::ofstream(run / "run.json", std::ios::trunc) << text;
  }
  const fs::path ckpt = run / "checkpoints" / "latest.h5";
  {
    const hid_t f = H5Fopen(ckpt.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gopen2(f, "particles", H5P_DEFAULT);
    edit_doubles(g, "velocity", 3 * a_grain(g), std::numeric_limits<double>::infinity());
    H5Gclose(g);
    H5Fclose(f);
  }
  o = run_cli("resume " + run.string() + " --threads 1");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("velocity"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("finite"), std::string::npos) << o.output;
  fs::remove_all(run);

  // The shared small bed as a data file, its first atom's x NaN.
  const fs::path data = rodpull::test::scratch_path("rodpull_bad_nan.data");
  {
    std::ifstream in(std::string(RODPULL_SHARED_DIR) + "/peer/lammps/small_settled.data");
    std::ofstream outf(data);
    std::string line;
    bool atoms = false, done = false;
    while (std::getline(in, line)) {
      if (line.rfind("Atoms", 0) == 0) atoms = true;
      if (atoms && !done && !line.empty() && std::isdigit(static_cast<unsigned char>(line[0]))) {
        std::istringstream w(line);
        std::vector<std::string> c;
        for (std::string x; w >> x;) c.push_back(x);
        c.at(4) = "nan";  // id type diameter density x ...
        line.clear();
        for (const auto& x : c) line += (line.empty() ? "" : " ") + x;
        done = true;
      }
      outf << line << "\n";
    }
    ASSERT_TRUE(done);
  }
  const fs::path out = rodpull::test::scratch_path("rodpull_bad_nan_out");
  fs::remove_all(out);
  o = run_cli("pull --bed " + data.string() + " --out " + out.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find(data.string()), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(data);
}

}  // namespace

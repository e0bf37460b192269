// Peer tier, experiment level: the same withdrawal run by rodpull (`pull --bed`) and by LAMMPS
// through rodpull's own export and import (`export-lammps`, `lmp -in`, `import-lammps`), from the
// same bed: the shared small settled bed (data/reference/small_settled.data.gz, 3,248 grains,
// 1,100 rod spheres, container 20 d, rod 15 d deep; the embedded default scenario describes it).
//
// The steady withdrawal force of the two run directories (result.json, rodpull's steady-force rule
// applied to each timeseries.csv) must agree within their combined statistical error. The error of
// each mean is the standard error of block averages: the steady window cut into kBlocks
// contiguous blocks, sigma = sd(block means) / sqrt(kBlocks); combined = sqrt(sigma_r^2 + sigma_l^2).
// Block means of a record that still drifts scatter with the drift, so this error is an upper
// estimate for a short pull whose force is still rising (see docs/validation.md).
//
// Length: 500 steps at rest, then 20,000 steps at the default speed (1e-2 sqrt(g d)): the rod
// travels 0.02 d. The reference records show the force still rising there (peak at ~0.05 d); a
// steady state needs >= 0.1 d, i.e. >= 1e5 steps per engine, about 3-4 minutes each on this
// machine, beyond the peer tier's budget. The comparison is therefore of the same rising record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <hdf5.h>
#include <nlohmann/json.hpp>

#include "lammps_run.hpp"
#include "rodpull/analysis/csv.hpp"
#include "rodpull/io/lammps/dump.hpp"
#include "rodpull_test/cli.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kBed = std::string(RODPULL_SHARED_DIR) + "/peer/lammps/small_settled.data";
constexpr int kBlocks = 10;
/// Field measurements of the two engines (pressures, N_jam, the normal load): the per-atom forces
/// of both agree to ~1e-11 relative after 2,300 steps and the rod-force records to ~5e-10 after
/// 20,500 (docs/validation.md); pressures and N_jam are sums of the same contact forces, so 1e-8
/// leaves a margin of 20 over that divergence while a lost or mis-timed contact (~1e-4) fails.
constexpr double kFieldTolerance = 1e-8;

struct Record {
  std::vector<double> step, time, dz, force, normal, contacts, n_jam;
};

Record read_timeseries(const fs::path& file) {
  const analysis::CsvTable t = analysis::read_csv(file.string());
  const std::size_t cs = t.require_column("step"), ct = t.require_column("time_s"),
                    cd = t.require_column("rod_displacement_m"), cf = t.require_column("force_N"),
                    cn = t.require_column("normal_force_N"), cc = t.require_column("rod_contacts"),
                    cj = t.require_column("N_jam_N");
  Record r;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    r.step.push_back(t.number(i, cs));
    r.time.push_back(t.number(i, ct));
    r.dz.push_back(t.number(i, cd));
    r.force.push_back(t.number(i, cf));
    r.normal.push_back(t.number(i, cn));
    r.contacts.push_back(t.number(i, cc));
    r.n_jam.push_back(t.number(i, cj));
  }
  return r;
}

json read_json(const fs::path& file) { return json::parse(std::ifstream(file)); }

/// Largest |F_a - F_b| over the samples of two records of the same steps, relative to the
/// largest |F_b|.
double relative_force_deviation(const Record& a, const Record& b) {
  double fmax = 0.0, max_df = 0.0;
  for (std::size_t i = 0; i < b.step.size(); ++i) {
    fmax = std::max(fmax, std::fabs(b.force[i]));
    max_df = std::max(max_df, std::fabs(a.force[i] - b.force[i]));
  }
  return max_df / fmax;
}

/// Every dataset of an HDF5 file's root group, as doubles (flattened), by name.
std::map<std::string, std::vector<double>> read_h5_datasets(const fs::path& file) {
  std::map<std::string, std::vector<double>> out;
  const hid_t f = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  H5Literate(
      f, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t g, const char* name, const H5L_info_t*, void* data) -> herr_t {
        const hid_t ds = H5Dopen(g, name, H5P_DEFAULT);
        if (ds < 0) return 0;
        const hid_t space = H5Dget_space(ds);
        const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
        std::vector<double> v(n);
        if (n > 0) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(space);
        H5Dclose(ds);
        (*static_cast<std::map<std::string, std::vector<double>>*>(data))[name] = std::move(v);
        return 0;
      },
      &out);
  H5Fclose(f);
  return out;
}

/// Largest |a - b| over the entries finite in both, and whether both have NaN at the same places.
struct Deviation {
  double max_abs = 0.0, scale = 0.0;
  bool same_nan = true;
};
Deviation compare(const std::vector<double>& a, const std::vector<double>& b) {
  Deviation d;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (std::isfinite(a[k]) != std::isfinite(b[k])) d.same_nan = false;
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    d.max_abs = std::max(d.max_abs, std::fabs(a[k] - b[k]));
    d.scale = std::max(d.scale, std::fabs(a[k]));
  }
  return d;
}

/// The field measurements of two run directories of the same withdrawal (rodpull's `pull` and a
/// LAMMPS run imported): fields.h5 dataset by dataset and the field keys of result.json, to
/// `tolerance` relative to each dataset's largest value (window geometry and counts: exactly).
void expect_same_fields(const fs::path& rodpull_run, const fs::path& lammps_run, double tolerance) {
  const auto fr = read_h5_datasets(rodpull_run / "fields.h5");
  const auto fl = read_h5_datasets(lammps_run / "fields.h5");
  ASSERT_GT(fr.size(), 10u) << "fields.h5 of the rodpull run";
  ASSERT_EQ(fl.size(), fr.size()) << "fields.h5 of the imported LAMMPS run has other datasets";
  double worst_pressure = 0.0;
  for (const auto& [name, r] : fr) {
    ASSERT_TRUE(fl.contains(name)) << name;
    const auto& l = fl.at(name);
    ASSERT_EQ(l.size(), r.size()) << name;
    const Deviation d = compare(r, l);
    EXPECT_TRUE(d.same_nan) << name << ": empty windows differ";
    const bool exact = name.find("count") != std::string::npos || name.find("status") != std::string::npos ||
                       name.find("_m") == name.size() - 2 || name.find("edges") != std::string::npos ||
                       name.find("frames") != std::string::npos || name.find("time") != std::string::npos;
    const double rel = d.scale > 0.0 ? d.max_abs / d.scale : d.max_abs;
    if (name.find("crossing_m") == std::string::npos && exact) {  // crossings are interpolated
      EXPECT_EQ(d.max_abs, 0.0) << name;
    } else {
      EXPECT_LE(rel, tolerance) << name;
      if (name.find("_Pa") != std::string::npos) worst_pressure = std::max(worst_pressure, rel);
    }
    std::printf("peer fields: %-22s %5zu values, max |diff| %.3e (%.3e of max %.4e)\n", name.c_str(), r.size(),
                d.max_abs, rel, d.scale);
  }
  std::printf("peer fields: largest pressure deviation %.3e relative\n", worst_pressure);

  const json jr = read_json(rodpull_run / "result.json");
  const json jl = read_json(lammps_run / "result.json");
  for (const char* k : {"N_jam_N", "N_jam_static_N", "mu_jam", "N_direct_N", "mu_direct", "jam_radius_m",
                        "jam_radius_spread_m", "n_jam"}) {
    ASSERT_EQ(jr[k].is_null(), jl[k].is_null()) << k;
    if (jr[k].is_null()) continue;
    const double a = jr[k].get<double>(), b = jl[k].get<double>();
    std::printf("peer fields: result.json %-20s rodpull %.12e LAMMPS %.12e (%.2e relative)\n", k, a, b,
                std::fabs(a - b) / std::fabs(a));
    EXPECT_LE(std::fabs(a - b), tolerance * std::fabs(a)) << k;
  }
  for (const char* k : {"jam_depths_found", "jam_depths_no_excess", "jam_depths_beyond", "fields_frames_averaged",
                        "stress_split", "stress_walls", "jam_radius_origin"})
    EXPECT_EQ(jr[k], jl[k]) << k;
}

/// Standard error of the mean force over [t0, t1] from kBlocks contiguous block averages.
double block_error(const Record& r, double t0, double t1) {
  std::vector<double> f;
  for (std::size_t i = 0; i < r.time.size(); ++i)
    if (r.time[i] >= t0 && r.time[i] <= t1) f.push_back(r.force[i]);
  const std::size_t per = f.size() / kBlocks;
  if (per == 0) return std::nan("");
  std::vector<double> means;
  for (int b = 0; b < kBlocks; ++b) {
    double s = 0.0;
    for (std::size_t k = 0; k < per; ++k) s += f[b * per + k];
    means.push_back(s / static_cast<double>(per));
  }
  double m = 0.0;
  for (double x : means) m += x / kBlocks;
  double var = 0.0;
  for (double x : means) var += (x - m) * (x - m) / (kBlocks - 1);
  return std::sqrt(var / kBlocks);
}

/// The native run counts its grain-rod contacts that slide (at most the contacts, some while
/// the rod moves); the import leaves the column empty (its contact dumps give normal forces only).
void expect_sliding_counted_natively(const fs::path& dir, const Record& r) {
  const auto cells = [](const fs::path& file, const std::string& name) {
    const analysis::CsvTable t = analysis::read_csv(file.string());
    const std::size_t col = t.require_column(name);
    std::vector<std::string> out;
    for (const auto& row : t.rows) out.push_back(row.at(col));
    return out;
  };
  const auto native = cells(dir / "rodpull_run" / "timeseries.csv", "rod_sliding_contacts");
  const auto imported = cells(dir / "lammps_run" / "timeseries.csv", "rod_sliding_contacts");
  ASSERT_EQ(native.size(), r.step.size());
  std::size_t sliding_rows = 0;
  for (std::size_t i = 0; i < native.size(); ++i) {
    const double n = std::stod(native[i]);
    EXPECT_LE(n, r.contacts[i]) << "row " << i;
    sliding_rows += n > 0 ? 1 : 0;
    EXPECT_EQ(imported.at(i), "") << "row " << i;
  }
  EXPECT_GT(sliding_rows, 0u) << "the pulled rod's contacts slide";
}

/// The particle dumps of both runs of `dir`, frame by frame (both in rodpull's layout).
void expect_same_dumps(const fs::path& dir) {
  // The dumps, frame by frame (both in rodpull's layout): same steps, ids and
  // types; positions to 1e-8 d; forces (rod spheres included: LAMMPS's come from store/force
  // before fix freeze) to 1e-5 of the frame's largest force (the dumps print 7 digits).
  std::vector<io::ParticleFrame> dl, dr;
  io::for_each_dump_frame(dir / "lammps_run" / "dumps" / "withdrawal.dump", {"fx", ""},
                          [&](const io::ParticleFrame& f) { dl.push_back(f); });
  io::for_each_dump_frame(dir / "rodpull_run" / "dumps" / "withdrawal.dump", {"fx", ""},
                          [&](const io::ParticleFrame& f) { dr.push_back(f); });
  // output.dump_frames (20) spaces the frames of both: the bed, then every 1,000 of the 20,000 steps.
  ASSERT_EQ(dr.size(), 21u);
  ASSERT_EQ(dl.size(), dr.size());
  double max_dx = 0.0, max_dfi = 0.0;
  for (std::size_t k = 0; k < dr.size(); ++k) {
    EXPECT_EQ(dl[k].step, dr[k].step);
    std::map<ParticleId, std::size_t> at;
    for (std::size_t i = 0; i < dr[k].particles.size(); ++i) at[dr[k].particles.id[i]] = i;
    ASSERT_EQ(at.size(), dl[k].particles.size());
    double fscale = 0.0;
    for (const Vec3& f : dr[k].particles.force) fscale = std::max(fscale, norm(f));
    for (std::size_t i = 0; i < dl[k].particles.size(); ++i) {
      const ParticleStore& a = dl[k].particles;
      const ParticleStore& b = dr[k].particles;
      const std::size_t j = at.at(a.id[i]);
      EXPECT_EQ(a.species[i], b.species[j]);
      max_dx = std::max(max_dx, norm(a.x[i] - b.x[j]) / 1e-3);
      max_dfi = std::max(max_dfi, norm(a.force[i] - b.force[j]) / fscale);
    }
  }
  std::printf("peer withdrawal dumps: max |dx| %.3e d, max |dF_i| / max |F_i| %.3e\n", max_dx, max_dfi);
  EXPECT_LT(max_dx, 1e-8);
  EXPECT_LT(max_dfi, 1e-5);
}

/// Import-lammps refuses, with exit 1 and nothing written, a broken copy of the LAMMPS run of
/// `dir`: a contact missing, a dump cut short or holding a NaN, an older deck's outputs, a run too
/// short for the steady-force rule.
void expect_broken_imports_refused(const fs::path& dir) {
  // A contact missing from the pair dump is caught by the stress/atom check: exit 1, nothing written.
  const fs::path broken = dir / "lammps_broken";
  fs::copy(dir / "lammps", broken, fs::copy_options::recursive);
  {
    std::ifstream in(broken / "field_pairs.dump");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Drop the first pair of the first frame and decrement its entry count.
    const std::size_t count_at = text.find("ITEM: NUMBER OF ENTRIES\n") + 24;
    const std::size_t count_end = text.find('\n', count_at);
    const long n = std::stol(text.substr(count_at, count_end - count_at));
    const std::size_t row = text.find('\n', text.find("ITEM: ENTRIES")) + 1;
    text.erase(row, text.find('\n', row) + 1 - row);
    text.replace(count_at, count_end - count_at, std::to_string(n - 1));
    std::ofstream(broken / "field_pairs.dump") << text;
  }
  const auto bad = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
  EXPECT_EQ(bad.rc, 1) << bad.output;
  EXPECT_NE(bad.output.find("stress/atom"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "broken_run"));
  // A grain-rod contact the rod-zone dumps lack at a row (a grain that reached the rod between two
  // updates of the zone): the record's count over all pairs says so, and the import refuses.
  {
    fs::remove_all(broken);
    fs::copy(dir / "lammps", broken, fs::copy_options::recursive);
    const fs::path record = broken / "rodforce.txt";
    std::ifstream in(record);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    // The third data row's last column (rod_contacts) one higher.
    std::size_t row = 0;
    for (int data_rows = 0; data_rows < 3;) {
      if (text[row] != '#') ++data_rows;
      if (data_rows < 3) row = text.find('\n', row) + 1;
    }
    const std::size_t end = text.find('\n', row), last = text.rfind(' ', end) + 1;
    const long contacts = std::lround(std::stod(text.substr(last, end - last)));
    text.replace(last, end - last, std::to_string(contacts + 1));
    std::ofstream(record, std::ios::trunc) << text;
    const auto missed = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
    EXPECT_EQ(missed.rc, 1) << missed.output;
    EXPECT_NE(missed.output.find("--diagnostics full"), std::string::npos) << missed.output;
    EXPECT_FALSE(fs::exists(dir / "broken_run"));
  }
  // A particle dump cut short (a LAMMPS run killed while writing it), or with a NaN in it: refused
  // before anything is written (it wrote result.json and fields.h5, then exited 1).
  {
    fs::remove_all(broken);
    fs::copy(dir / "lammps", broken, fs::copy_options::recursive);
    const fs::path dump = broken / "withdrawal.dump";
    std::ifstream in(dump);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::ofstream(dump, std::ios::trunc) << text.substr(0, text.size() - text.size() / 3);
    const auto cut = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
    EXPECT_EQ(cut.rc, 1) << cut.output;
    EXPECT_NE(cut.output.find("withdrawal.dump"), std::string::npos) << cut.output;
    EXPECT_FALSE(fs::exists(dir / "broken_run"));
    // The same dump whole, but one velocity NaN.
    const std::size_t atoms = text.find("ITEM: ATOMS");
    const std::size_t row = text.find('\n', atoms) + 1;
    std::string line = text.substr(row, text.find('\n', row) - row);
    std::istringstream fields(line);
    std::vector<std::string> cols;
    for (std::string c; fields >> c;) cols.push_back(c);
    ASSERT_GT(cols.size(), 7u);
    cols[6] = "nan";  // vx (id type radius x y z vx ...)
    std::string bad_line;
    for (const auto& c : cols) bad_line += (bad_line.empty() ? "" : " ") + c;
    std::string nan_text = text;
    nan_text.replace(row, line.size(), bad_line);
    std::ofstream(dump, std::ios::trunc) << nan_text;
    const auto nan = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
    EXPECT_EQ(nan.rc, 1) << nan.output;
    EXPECT_NE(nan.output.find("finite"), std::string::npos) << nan.output;
    EXPECT_FALSE(fs::exists(dir / "broken_run"));
  }
  // A run of a deck without the per-contact output (an older export) is refused the same way.
  fs::remove(broken / "rod_pairs.dump");
  const auto old = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
  EXPECT_EQ(old.rc, 1) << old.output;
  EXPECT_NE(old.output.find("rod_pairs.dump"), std::string::npos) << old.output;
  EXPECT_FALSE(fs::exists(dir / "broken_run"));
  // A valid but short LAMMPS run (`-var steps 200`: 3 samples) is refused before anything is
  // written (issue 27: it wrote scenario.toml and timeseries.csv, then failed on the steady rule).
  fs::remove_all(broken);
  fs::copy(dir / "lammps", broken, fs::copy_options::recursive);
  ASSERT_EQ(peer::run_lammps(broken, "in.rodpull", "-var steps 200"), 0) << "see " << (broken / "log.lammps");
  const auto short_run = test::run_cli("import-lammps " + broken.string() + " --out " + (dir / "broken_run").string());
  EXPECT_EQ(short_run.rc, 1) << short_run.output;
  EXPECT_NE(short_run.output.find("3 sample(s)"), std::string::npos) << short_run.output;
  EXPECT_FALSE(fs::exists(dir / "broken_run"));
  fs::remove_all(broken);
}

class PeerWithdrawal : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!peer::lammps_available()) FAIL() << peer::kMissingLammps;
  }
  static fs::path fresh(const std::string& name) {
    const fs::path dir = fs::path(RODPULL_PEER_WORKDIR) / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
  }
  /// The same withdrawal from the shared small bed by both engines: export, lmp, import
  /// (DIR/lammps_run) and rodpull's pull --bed (DIR/rodpull_run). The deck's full diagnostics:
  /// a field frame at each of rodpull's own field steps, so the fields compare frame for frame.
  static void withdraw_with_both(const fs::path& dir, const std::string& sets) {
    const auto ex =
        test::run_cli("export-lammps --diagnostics full --bed " + kBed + " --out " + (dir / "lammps").string() + sets);
    ASSERT_EQ(ex.rc, 0) << ex.output;
    ASSERT_EQ(peer::run_lammps(dir / "lammps", "in.rodpull"), 0) << "see " << (dir / "lammps" / "log.lammps");
    const auto im =
        test::run_cli("import-lammps " + (dir / "lammps").string() + " --out " + (dir / "lammps_run").string());
    ASSERT_EQ(im.rc, 0) << im.output;
    const auto pu =
        test::run_cli("pull --bed " + kBed + " --out " + (dir / "rodpull_run").string() + sets + " --threads 1");
    ASSERT_EQ(pu.rc, 0) << pu.output;
  }
};

TEST_F(PeerWithdrawal, MeanForceFromTheSharedSmallBedAgreesWithinTheCombinedError) {
  const fs::path dir = fresh("withdrawal");
  fs::create_directories(dir);
  // 20,000 steps of 1.0101525e-6 s at 9.8995e-4 m/s.
  const std::string sets =
      " --set withdrawal.rest_steps=500 --set withdrawal.travel_m=2.0e-5 --set output.sample_every=100";
  withdraw_with_both(dir, sets);
  if (HasFatalFailure()) return;

  const Record l = read_timeseries(dir / "lammps_run" / "timeseries.csv");
  const Record r = read_timeseries(dir / "rodpull_run" / "timeseries.csv");
  ASSERT_EQ(l.step.size(), r.step.size());
  ASSERT_GT(r.step.size(), 200u);
  double fmax = 0.0, max_df = 0.0, max_ddz = 0.0, max_dn = 0.0, max_dj = 0.0;
  for (std::size_t i = 0; i < r.step.size(); ++i) {
    ASSERT_EQ(l.step[i], r.step[i]) << "row " << i;
    EXPECT_EQ(l.contacts[i], r.contacts[i]) << "grain-rod contacts, row " << i;
    // The import sums the force pass's grain-rod normal forces from its rod-zone dumps
    // (io/lammps/contacts.hpp), as rodpull sums its own.
    max_dn = std::max(max_dn, std::fabs(l.normal[i] - r.normal[i]) / r.normal[i]);
    max_dj = std::max(max_dj, std::fabs(l.n_jam[i] - r.n_jam[i]) / r.n_jam[i]);
    EXPECT_NEAR(l.time[i], r.time[i], 1e-12 * r.time.back()) << "row " << i;
    fmax = std::max(fmax, std::fabs(r.force[i]));
    max_df = std::max(max_df, std::fabs(l.force[i] - r.force[i]));
    max_ddz = std::max(max_ddz, std::fabs(l.dz[i] - r.dz[i]));
  }
  EXPECT_EQ(r.dz[5], 0.0) << "the rod rests for the first 500 steps";
  expect_sliding_counted_natively(dir, r);
  EXPECT_LT(max_ddz, 1e-15) << "the rod's path [m]";

  const json jl = read_json(dir / "lammps_run" / "result.json");
  const json jr = read_json(dir / "rodpull_run" / "result.json");
  for (const auto& [key, value] : jr.items()) EXPECT_TRUE(jl.contains(key)) << "result.json key " << key;
  const double fl = jl["force_mean_N"].get<double>(), fr = jr["force_mean_N"].get<double>();
  const double el = block_error(l, jl["steady_start_s"].get<double>(), jl["steady_end_s"].get<double>());
  const double er = block_error(r, jr["steady_start_s"].get<double>(), jr["steady_end_s"].get<double>());
  const double combined = std::hypot(el, er);
  std::printf(
      "peer withdrawal: <F> rodpull %.9e N, LAMMPS %.9e N, |diff| %.3e N (%.3e relative); block errors "
      "%.3e / %.3e N, combined %.3e N\n",
      fr, fl, std::fabs(fl - fr), std::fabs(fl - fr) / fr, er, el, combined);
  std::printf(
      "peer withdrawal: samples %zu, max |dF| %.3e N (%.3e of max |F| %.4e N); normal load: max relative "
      "deviation %.3e; N_jam: %.3e\n",
      r.step.size(), max_df, max_df / fmax, fmax, max_dn, max_dj);
  EXPECT_LT(max_dn, kFieldTolerance);
  EXPECT_LT(max_dj, kFieldTolerance);
  ASSERT_TRUE(std::isfinite(combined));
  EXPECT_GT(fr, 0.0);
  EXPECT_LE(std::fabs(fl - fr), 2.0 * combined);
  // Same bed, same physics, same arithmetic up to rounding: the records themselves agree.
  EXPECT_LT(max_df / fmax, 1e-3);
  EXPECT_EQ(jl["n_grains"], jr["n_grains"]);
  EXPECT_DOUBLE_EQ(jl["phi_global"].get<double>(), jr["phi_global"].get<double>());

  expect_same_dumps(dir);

  // The fields (paper §3.3) of the same withdrawal, by rodpull's measurement code in both.
  expect_same_fields(dir / "rodpull_run", dir / "lammps_run", kFieldTolerance);
  const json check = read_json(dir / "lammps_run" / "run.json")["contact_forces"];
  std::printf(
      "peer fields: import check: %d field frames, %d rod frames, pressure vs LAMMPS stress/atom %.3e, "
      "end-of-step velocities would change normal forces by up to %.3e of the largest\n",
      check["field_frames"].get<int>(), check["rod_frames"].get<int>(),
      check["pressure_vs_stress_atom_max_relative"].get<double>(),
      check["half_step_effect_max_relative"].get<double>());
  EXPECT_EQ(check["field_frames"].get<int>(), 21);  // step 0 and every 1,000 steps
  EXPECT_EQ(check["rod_frames"].get<int>(), static_cast<int>(r.step.size()));
  EXPECT_LE(check["pressure_vs_stress_atom_max_relative"].get<double>(), 1e-9);
  // The force pass's velocities matter at the tolerance above (end-of-step ones: ~1e-4).
  EXPECT_GT(check["half_step_effect_max_relative"].get<double>(), 100 * kFieldTolerance);

  expect_broken_imports_refused(dir);
}

// The container shaken vertically through the whole withdrawal (vibration.*: Gamma 10 at 1 kHz,
// A = 2.5 um, wall speed 1.6 cm/s, 16 times the pull's), 2,020 steps from the shared small bed:
// exported as fix wall/gran ... wiggle z on both walls, run by lmp and imported, against
// rodpull's own pull. The force records agree to round-off, the container's displacement columns
// (the import computes them from the scenario, rodpull from its engine) to the last bits, and so
// do <F> over whole periods and the fields. The F_end window is half the record: a whole period.
TEST_F(PeerWithdrawal, ShakenWithdrawalFromTheSharedSmallBedAgrees) {
  const fs::path dir = fresh("shaken");
  const std::string sets =
      " --set withdrawal.travel_m=2e-6 --set output.sample_every=10 --set measure.field_every=500"
      " --set vibration.frequency_hz=1000 --set vibration.gamma=10 --set output.steady_window_fraction=0.5";
  withdraw_with_both(dir, sets);
  if (HasFatalFailure()) return;
  const Record l = read_timeseries(dir / "lammps_run" / "timeseries.csv");
  const Record r = read_timeseries(dir / "rodpull_run" / "timeseries.csv");
  ASSERT_EQ(l.step.size(), r.step.size());
  ASSERT_GE(r.step.back() - r.step.front(), 2000.0);
  double fmax = 0.0;
  for (const double f : r.force) fmax = std::max(fmax, std::fabs(f));
  const double dev = relative_force_deviation(l, r);
  const analysis::CsvTable lt = analysis::read_csv((dir / "lammps_run" / "timeseries.csv").string());
  const analysis::CsvTable rt = analysis::read_csv((dir / "rodpull_run" / "timeseries.csv").string());
  const std::size_t lc = lt.require_column("container_displacement_m"),
                    rc = rt.require_column("container_displacement_m");
  double amplitude = 0.0, max_dc = 0.0;
  for (std::size_t i = 0; i < rt.rows.size(); ++i) {
    amplitude = std::max(amplitude, rt.number(i, rc));
    max_dc = std::max(max_dc, std::fabs(lt.number(i, lc) - rt.number(i, rc)));
  }
  std::printf("peer shaken withdrawal: %zu samples, max |dF| / max |F| = %.3e, container swing %.3g m, |d| %.3g\n",
              r.step.size(), dev, amplitude, max_dc);
  EXPECT_LT(dev, 1e-6);
  const double a = 10.0 * 9.8 / std::pow(2.0 * M_PI * 1000.0, 2.0);
  EXPECT_NEAR(amplitude, 2.0 * a, 0.01 * a) << "the container must swing 2 A";
  EXPECT_EQ(max_dc, 0.0);
  const json lr = read_json(dir / "lammps_run" / "result.json"), rr = read_json(dir / "rodpull_run" / "result.json");
  EXPECT_EQ(rr["vibration_periods_averaged"].get<int>(), lr["vibration_periods_averaged"].get<int>());
  EXPECT_NEAR(lr["force_mean_whole_periods_N"].get<double>(), rr["force_mean_whole_periods_N"].get<double>(),
              1e-6 * fmax);
  expect_same_fields(dir / "rodpull_run", dir / "lammps_run", kFieldTolerance);
}

// Gas blown up through the shared small bed during a 2,020-step withdrawal, for each drag law:
// exported as atom-style variables and fix addforce (Di Felice with LAMMPS's log10, exp and
// powers), run by lmp and imported, against rodpull's pull. U = 0.8 U_mf for Di Felice (the
// drag carries ~0.8 of the weight); Stokes with a gas 1,000 times as viscous as air at 2 cm/s
// (~0.26 of the weight). Both change the record: compared with the same pull without gas.
TEST_F(PeerWithdrawal, GasFlowWithdrawalFromTheSharedSmallBedAgrees) {
  const std::string pull = " --set withdrawal.travel_m=2e-6 --set output.sample_every=10";
  const fs::path still = fresh("gas_none");
  const auto pu = test::run_cli("pull --bed " + kBed + " --out " + still.string() + pull + " --threads 1");
  ASSERT_EQ(pu.rc, 0) << pu.output;
  const Record none = read_timeseries(still / "timeseries.csv");
  const std::pair<const char*, const char*> cases[] = {
      {"gas_di_felice", " --set gas.velocity_over_umf=0.8"},
      {"gas_stokes",
       " --set gas.drag_law=stokes --set gas.viscosity_pa_s=0.0181 --set gas.superficial_velocity_m_s=0.02"},
  };
  for (const auto& [name, gas] : cases) {
    const fs::path dir = fresh(name);
    const std::string sets = pull + gas;
    withdraw_with_both(dir, sets);
    if (HasFatalFailure()) return;
    const Record l = read_timeseries(dir / "lammps_run" / "timeseries.csv");
    const Record r = read_timeseries(dir / "rodpull_run" / "timeseries.csv");
    ASSERT_EQ(l.step.size(), r.step.size());
    ASSERT_GE(r.step.back() - r.step.front(), 2000.0);
    const double dev = relative_force_deviation(l, r);
    std::printf("peer %s withdrawal: %zu samples, max |dF| / max |F| = %.3e\n", name, r.step.size(), dev);
    EXPECT_LT(dev, 1e-6) << name;
    expect_same_fields(dir / "rodpull_run", dir / "lammps_run", kFieldTolerance);
    const double off = relative_force_deviation(none, r);
    std::printf("peer %s: max |F - F(no gas)| / max |F| = %.3g\n", name, off);
    EXPECT_GT(off, 1e-2) << name << ": the gas must change the record";
  }
}

TEST_F(PeerWithdrawal, OwnMassRodWithoutFixFreezeGivesTheSameRecord) {
  // rod.mass_rule = own_mass: a plain fix move, the rod force from compute reduce over the rod's
  // stored forces (no fix freeze). Rod contacts are then almost undamped: half the time step.
  const fs::path dir = fresh("own_mass");
  const std::string sets =
      " --set rod.mass_rule=own_mass --set preparation.time_step_factor=1 "
      "--set simulation.time_step_s=5e-7 --set withdrawal.travel_m=1e-6 --set output.sample_every=20";
  withdraw_with_both(dir, sets);
  if (HasFatalFailure()) return;
  const Record l = read_timeseries(dir / "lammps_run" / "timeseries.csv");
  const Record r = read_timeseries(dir / "rodpull_run" / "timeseries.csv");
  ASSERT_EQ(l.step.size(), r.step.size());
  const double dev = relative_force_deviation(l, r);
  std::printf("peer own-mass rod: %zu samples, max |dF| / max |F| = %.3e\n", r.step.size(), dev);
  EXPECT_LT(dev, 1e-6);
  // The half-step correction with m_eff = m_grain m_rod / (m_grain + m_rod) (no fix freeze).
  expect_same_fields(dir / "rodpull_run", dir / "lammps_run", kFieldTolerance);
}

TEST_F(PeerWithdrawal, ScenarioExportPreparesTheBedLikeRodpull) {
  // A scenario exported without a bed: LAMMPS runs rodpull's preparation protocol from rodpull's
  // poured grains, then the withdrawal. Each phase boundary is a new LAMMPS run (a setup force
  // evaluation), so the beds are statistically, not bitwise, the same: compared are the grains
  // kept by the trim and the packing fraction, against rodpull's `prepare` of the same scenario.
  // Short phases (sedimentation capped at 20,000 steps) keep it within the tier's budget.
  const fs::path dir = fresh("scenario");
  const std::string sets =
      " --set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008"
      " --set rod.above_m=0.004 --set preparation.max_sediment_steps=20000 --set preparation.relax_block_steps=2000"
      " --set preparation.max_relax_blocks=2 --set preparation.final_steps=1000 --set withdrawal.travel_m=1e-6";
  const auto ex = test::run_cli("export-lammps --out " + (dir / "lammps").string() + sets);
  ASSERT_EQ(ex.rc, 0) << ex.output;
  ASSERT_EQ(peer::run_lammps(dir / "lammps", "in.rodpull"), 0) << "see " << (dir / "lammps" / "log.lammps");
  const auto im =
      test::run_cli("import-lammps " + (dir / "lammps").string() + " --out " + (dir / "lammps_run").string());
  ASSERT_EQ(im.rc, 0) << im.output;
  const auto pr = test::run_cli("prepare --out " + (dir / "rodpull_bed").string() + sets + " --threads 1");
  ASSERT_EQ(pr.rc, 0) << pr.output;
  const json l = read_json(dir / "lammps_run" / "result.json");
  const json r = read_json(dir / "rodpull_bed" / "preparation.json");
  const double nl = l["n_grains"].get<double>(), nr = r["grains_kept"].get<double>();
  const double pl = l["phi_global"].get<double>(), pp = r["phi_global"].get<double>();
  std::printf("peer preparation: grains kept LAMMPS %.0f, rodpull %.0f; phi_global %.4f vs %.4f\n", nl, nr, pl, pp);
  EXPECT_LE(std::fabs(nl - nr), 0.03 * nr);
  EXPECT_LE(std::fabs(pl - pp), 0.01);
  const json run = read_json(dir / "lammps_run" / "run.json");
  EXPECT_EQ(run["steps"].get<double>(), 1000.0);
  // Steps count on from the preparation (at least 1,000 sedimentation + 2,000 relaxation + 1,000 final).
  EXPECT_GE(run["total_steps"].get<double>(), 5000.0);
}

TEST_F(PeerWithdrawal, ExportedDeckGivesTheSameRecordWithTwoMpiRanks) {
  const fs::path dir = fresh("mpi");
  // 300 steps; field frames every 100 steps, so that the import checks its contact forces against
  // LAMMPS's stress/atom on two ranks after steps too (ghosts' velocities lag there).
  const std::string sets =
      " --set withdrawal.travel_m=3.0e-7 --set output.sample_every=10 --set measure.field_every=100";
  for (const char* run : {"np1", "np2"}) {
    const auto ex = test::run_cli("export-lammps --bed " + kBed + " --out " + (dir / run).string() + sets);
    ASSERT_EQ(ex.rc, 0) << ex.output;
  }
  ASSERT_EQ(peer::run_lammps(dir / "np1", "in.rodpull"), 0);
  ASSERT_EQ(peer::run_lammps_mpi(dir / "np2", "in.rodpull", 2), 0) << "see " << (dir / "np2" / "lmp.out");
  for (const char* run : {"np1", "np2"}) {
    const auto im = test::run_cli("import-lammps " + (dir / run).string() + " --out " + (dir / run).string() + "_run");
    ASSERT_EQ(im.rc, 0) << im.output;
  }
  EXPECT_EQ(read_json(dir / "np2_run" / "run.json")["mpi_ranks"], 2);
  EXPECT_EQ(read_json(dir / "np2_run" / "run.json")["contact_forces"]["field_frames"], 4);
  // The standard diagnostics: the rod zone updated every 10 steps (the rows), each row's contacts
  // checked by the import against the record's count over all pairs.
  EXPECT_EQ(read_json(dir / "np2" / "export.json")["rod_zone_update_every"], 10);
  const Record a = read_timeseries(dir / "np1_run" / "timeseries.csv");
  const Record b = read_timeseries(dir / "np2_run" / "timeseries.csv");
  ASSERT_EQ(a.step.size(), b.step.size());
  double fmax = 0.0, max_df = 0.0;
  for (std::size_t i = 0; i < a.step.size(); ++i) {
    fmax = std::max(fmax, std::fabs(a.force[i]));
    max_df = std::max(max_df, std::fabs(a.force[i] - b.force[i]));
  }
  std::printf("peer mpi: 1 vs 2 ranks over %zu samples: max |dF| / max |F| = %.3e\n", a.step.size(), max_df / fmax);
  EXPECT_LT(max_df / fmax, 1e-9);
  // Pair and property/local on two ranks (ghost pairs output once) give the same fields.
  expect_same_fields(dir / "np1_run", dir / "np2_run", kFieldTolerance);
}

}  // namespace
}  // namespace rodpull

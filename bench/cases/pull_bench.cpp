// Withdrawal-phase benchmark: a settled LAMMPS bed read from its data file, the rod pulled up at
// 1e-3 sqrt(g d) with Table 1 physics and the settings of the paper's LAMMPS pull deck (in.pull)
// (skin 0.1 d, the rod as fix freeze + fix move: m_eff = m_grain). Prints throughput, neighbour
// rebuilds, peak RSS and the withdrawal force Fw = -F_z(rod) in rho g d^3.
//
//   rodpull_pull_bench --data small_settled.data --container-diameter 20 --steps 50000 --threads 2
//       [--record fw.dat] [--reference rodforce_small_np1_data.dat]
//
// The force record has the layout of in.pull's (step, t/tau, dz/d, Fw, Fx, Fy; each line the mean
// of 10 samples taken every 10 steps), so --reference compares it line by line with LAMMPS.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "rodpull/core/constants.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/engine/simulation.hpp"
#include "rodpull/io/lammps/data.hpp"

namespace {

using namespace rodpull;

struct Options {
  std::string data, record, reference;
  double container_diameter_d = 20.0;  ///< [d]
  double skin_d = 0.1;                 ///< [d]
  std::uint64_t steps = 50000;
  int threads = 1;
  double gravity = 9.8;  ///< [m/s^2]
  /// SimulationConfig::pair_sums_from: the bed size from which the pair pass forms the sums.
  std::uint64_t pair_sums_from = SimulationConfig{}.pair_sums_from;
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "rodpull_pull_bench: %s\nusage: rodpull_pull_bench --data FILE [--container-diameter "
               "D_in_d] [--steps N] [--threads T] [--skin S_in_d] [--gravity G_m_s2] [--record FILE] "
               "[--reference FILE] [--pair-sums-from N]\n",
               msg);
  std::exit(1);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (k + 1 >= argc) usage(("missing value after " + a).c_str());
    const char* v = argv[++k];
    if (a == "--data")
      o.data = v;
    else if (a == "--record")
      o.record = v;
    else if (a == "--reference")
      o.reference = v;
    else if (a == "--container-diameter")
      o.container_diameter_d = std::atof(v);
    else if (a == "--skin")
      o.skin_d = std::atof(v);
    else if (a == "--steps")
      o.steps = std::strtoull(v, nullptr, 10);
    else if (a == "--threads")
      o.threads = std::atoi(v);
    else if (a == "--gravity")
      o.gravity = std::atof(v);
    else if (a == "--pair-sums-from")
      o.pair_sums_from = std::strtoull(v, nullptr, 10);
    else
      usage(("unknown option " + a).c_str());
  }
  if (o.data.empty()) usage("--data is required");
  if (o.threads < 1 || o.steps == 0 || !(o.container_diameter_d > 0.0)) usage("bad value");
  return o;
}

/// Peak resident set size [KiB] (VmHWM of /proc/self/status); 0 where unavailable.
long peak_rss_kib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

SimulationConfig table1(double container_diameter, double skin) {
  SimulationConfig cfg;
  cfg.contact = {paper::k_n(), paper::k_t(), paper::gamma(), paper::gamma(), paper::mu_contact};
  cfg.container.radius = 0.5 * container_diameter;
  cfg.container.wall = cfg.contact;
  cfg.container.wall.mu = paper::mu_wall;
  cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
  cfg.dt = paper::time_step();
  cfg.skin = skin;
  cfg.kinematic_mass = KinematicMass::infinite;
  return cfg;
}

struct RecordLine {
  double t_tau, dz_d, fw, fx, fy;
};

/// LAMMPS record (step -> line), comments skipped.
std::map<std::uint64_t, RecordLine> read_record(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot open force record " + file);
  std::map<std::uint64_t, RecordLine> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::uint64_t step;
    RecordLine r;
    if (s >> step >> r.t_tau >> r.dz_d >> r.fw >> r.fx >> r.fy) out[step] = r;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  const double d = paper::length_unit_m;
  const double f0 = paper::density_kg_m3 * paper::gravity_m_s2 * d * d * d;  // rho g d^3 [N]
  const double tau = paper::tau();
  omp_set_num_threads(o.threads);

  LammpsData data = read_lammps_data(o.data);
  SimulationConfig cfg = table1(o.container_diameter_d * d, o.skin_d * d);
  cfg.gravity = {0.0, 0.0, -o.gravity};
  cfg.pair_sums_from = o.pair_sums_from;
  for (std::size_t i = 0; i < data.particles.size(); ++i)
    if (!data.particles.kinematic[i] && std::hypot(data.particles.x[i].x, data.particles.x[i].y) > cfg.container.radius)
      throw InputError("grains lie outside the container: pass the right --container-diameter");
  Simulation sim(cfg, std::move(data.particles));
  // As in.pull: setup with the data file's rod velocity (0), then fix move from step 0 on.
  sim.setup();
  sim.set_kinematic_velocity({0.0, 0.0, paper::pull_speed()});

  std::map<std::uint64_t, RecordLine> rec;
  RecordLine acc{};
  int samples = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t s = 1; s <= o.steps; ++s) {
    // As the product's withdrawal: the pairs' forces are stored only for a step whose state is
    // observed (there, one in output.sample_every = 100 by default; here the last, for the
    // contact count). in.pull has no per-pair output either.
    sim.step(s == o.steps ? PairResults::store : PairResults::skip);
    if (s % 10 == 0) {
      const Vec3 f = sim.kinematic_force();
      const double t = static_cast<double>(s) * cfg.dt;
      acc.t_tau += t / tau;
      acc.dz_d += t * paper::pull_speed() / d;
      acc.fw += -f.z / f0, acc.fx += f.x / f0, acc.fy += f.y / f0;
      if (++samples == 10) {
        rec[s] = {acc.t_tau / 10, acc.dz_d / 10, acc.fw / 10, acc.fx / 10, acc.fy / 10};
        acc = {};
        samples = 0;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::size_t n = sim.particles().size();
  std::printf("engine rodpull\ndata %s\nparticles %zu\nsteps %llu\nthreads %d\n", o.data.c_str(), n,
              static_cast<unsigned long long>(o.steps), o.threads);
  std::printf("wall_s %.3f\nparticle_steps_per_s %.4e\nrebuilds %llu\npairs %zu\n", wall,
              static_cast<double>(n) * static_cast<double>(o.steps) / wall,
              static_cast<unsigned long long>(sim.neighbors().rebuild_count()), sim.neighbors().pairs().size());
  // Listed pairs in contact at the last step: what a smaller skin could save.
  std::printf("contacts %zu\n", sim.contact_count());
  std::printf("peak_rss_kib %ld\nFw_end_rhogd3 %.6f\n", peak_rss_kib(), -sim.kinematic_force().z / f0);

  if (!o.record.empty()) {
    std::ofstream out(o.record);
    out << "# rodpull: Fw = -Fz(grains on rod)/(rho g d^3), Fx, Fy; averages of 10 samples\n"
        << "# step t_since_pull_start/sqrt(d/g) rod_displacement/d Fw Fx Fy\n";
    char buf[160];
    for (const auto& [s, r] : rec) {
      std::snprintf(buf, sizeof buf, "%llu %.6g %.6g %.6g %.6g %.6g\n", static_cast<unsigned long long>(s), r.t_tau,
                    r.dz_d, r.fw, r.fx, r.fy);
      out << buf;
    }
  }
  if (!o.reference.empty()) {
    // Deviation of Fw from the LAMMPS record over the common steps, absolute [rho g d^3] and
    // relative to the LAMMPS value; also the relative deviation of the lateral force |F_xy|.
    const auto ref = read_record(o.reference);
    double max_abs = 0.0, max_rel = 0.0, max_rel_xy = 0.0;
    std::uint64_t worst = 0, compared = 0;
    for (const auto& [s, r] : rec) {
      const auto it = ref.find(s);
      if (it == ref.end()) continue;
      ++compared;
      const double dev = std::fabs(r.fw - it->second.fw);
      if (dev > max_abs) max_abs = dev, worst = s;
      max_rel = std::max(max_rel, dev / std::fabs(it->second.fw));
      const double xy_ref = std::hypot(it->second.fx, it->second.fy);
      max_rel_xy = std::max(max_rel_xy, std::hypot(r.fx - it->second.fx, r.fy - it->second.fy) / xy_ref);
    }
    std::printf("reference %s\nreference_lines_compared %llu\n", o.reference.c_str(),
                static_cast<unsigned long long>(compared));
    std::printf("Fw_max_abs_dev_rhogd3 %.3e (step %llu)\nFw_max_rel_dev %.3e\nFxy_max_rel_dev %.3e\n", max_abs,
                static_cast<unsigned long long>(worst), max_rel, max_rel_xy);
  }
  return 0;
} catch (const rodpull::InputError& e) {
  std::fprintf(stderr, "rodpull_pull_bench: %s\n", e.what());
  return 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "rodpull_pull_bench: %s\n", e.what());
  return 2;
}

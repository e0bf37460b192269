#include "rodpull/io/lammps/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <unordered_map>

#include <fmt/core.h>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/integrate/verlet.hpp"
#include "rodpull/io/lammps/dump.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

namespace {

void require_pair_columns(const LocalFrame& f, const std::filesystem::path& file) {
  if (f.columns.size() != 2)
    throw InputError(fmt::format("{}: frame at step {} has {} columns; expected 2 (the atom ids of each pair)",
                                 file.string(), f.step, f.columns.size()));
}

/// The pair forces of one frame's pair dump: pair gran/hertz/history's normal law from the
/// dumped state with the force pass's velocities (v - dv). Returns the largest change that the
/// full-step velocities would make, relative to the largest normal force.
double normal_pair_forces(const LocalFrame& pf, const std::filesystem::path& pairs, const std::filesystem::path& atoms,
                          const std::unordered_map<ParticleId, std::uint32_t>& index, ParticleId id_shift,
                          const ParticleStore& p, const std::vector<Vec3>& dv, const LammpsContactLaw& law,
                          ContactFrame& out) {
  require_pair_columns(pf, pairs);
  const ContactParams normal{law.k_n, 0.0, law.gamma_n, 0.0, 0.0};  // the normal law's coefficients
  out.contacts.pairs.reserve(pf.rows());
  double fmax = 0.0, dmax = 0.0;
  for (std::size_t row = 0; row < pf.rows(); ++row) {
    std::uint32_t ij[2];
    for (int s = 0; s < 2; ++s) {
      const double id = pf.at(row, s);
      const auto it = index.find(static_cast<ParticleId>(id) - id_shift);
      if (it == index.end() || !out.present[it->second])
        throw InputError(
            fmt::format("{}: pair atom id {} at step {} is not in {}", pairs.string(), id, pf.step, atoms.string()));
      ij[s] = it->second;
    }
    const std::uint32_t i = ij[0], j = ij[1];
    const Vec3 del = p.x[i] - p.x[j];
    const double r = norm(del);
    if (r == 0.0) continue;
    const double ri = p.radius[i], rj = p.radius[j], radsum = ri + rj;
    // m_eff of pair gran: the other partner's mass against a frozen rod sphere.
    const double meff =
        effective_mass(p.mass[i], p.mass[j], law.rod_frozen && p.kinematic[i], law.rod_frozen && p.kinematic[j]);
    // pair gran/hertz/history's normal force (the one law of contact/), with the force pass's
    // velocities.
    const double overlap = std::max(0.0, radsum - r), rinv = 1.0 / r;
    const double reff = ri * rj / radsum;
    const double ccel = hertz_normal_ccel(rinv, rinv * rinv, overlap, reff,
                                          dot((p.v[i] - dv[i]) - (p.v[j] - dv[j]), del), meff, normal);
    const double ccel_full_step =
        hertz_normal_ccel(rinv, rinv * rinv, overlap, reff, dot(p.v[i] - p.v[j], del), meff, normal);
    fmax = std::max(fmax, std::fabs(ccel * r));
    dmax = std::max(dmax, std::fabs((ccel_full_step - ccel) * r));
    out.contacts.pairs.push_back({i, j, ccel * del});
  }
  return fmax > 0.0 ? dmax / fmax : 0.0;
}

}  // namespace

std::size_t for_each_contact_frame(const std::filesystem::path& atoms, const std::filesystem::path& pairs,
                                   const ParticleStore& bed, ParticleId id_shift, const LammpsContactLaw& law,
                                   bool field_dumps, const std::function<RodPlacement(std::uint64_t)>& rod,
                                   const std::function<void(const ContactFrame&)>& on_frame) {
  std::unordered_map<ParticleId, std::uint32_t> index;
  for (std::size_t i = 0; i < bed.size(); ++i) index[bed.id[i]] = static_cast<std::uint32_t>(i);
  const bool walls = field_dumps, want_trace = field_dumps;
  // Velocities are required (the damping term): as the first extra columns.
  DumpColumns cols{"f_fall", "", {"vx", "vy", "vz"}};
  if (field_dumps)
    for (const char* c :
         {"f_walls[2]", "f_walls[3]", "f_walls[4]", "f_floor[2]", "f_floor[3]", "f_floor[4]", "v_strace"})
      cols.extra.push_back(c);
  const std::size_t n_extra = cols.extra.size();

  LocalDumpReader pair_reader(pairs);
  LocalFrame pf;
  ParticleStore p = bed;
  std::vector<Vec3> dv(bed.size());  // full-step minus force-pass velocity
  std::size_t frames = 0;
  for_each_dump_frame(atoms, cols, [&](const ParticleFrame& af) {
    if (!pair_reader.next(pf))
      throw InputError(fmt::format("{} ends before step {} of {}", pairs.string(), af.step, atoms.string()));
    if (pf.step != af.step)
      throw InputError(fmt::format("{} has step {} where {} has step {}: the two dumps must hold the same steps",
                                   pairs.string(), pf.step, atoms.string(), af.step));
    ContactFrame out;
    out.step = af.step;
    out.particles = &p;
    out.present.assign(p.size(), 0);
    if (walls) {
      out.contacts.wall_side.assign(p.size(), Vec3{});
      out.contacts.wall_floor.assign(p.size(), Vec3{});
    }
    if (want_trace) out.lammps_pressure.assign(p.size(), std::numeric_limits<double>::quiet_NaN());
    std::fill(dv.begin(), dv.end(), Vec3{});
    // The half kick after the force pass: none at the setup (step 0), none for the rod.
    const double half_dt = af.step == 0 ? 0.0 : 0.5 * law.dt;
    const ParticleStore& a = af.particles;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const auto it = index.find(a.id[k] - id_shift);
      if (it == index.end())
        throw InputError(fmt::format("{}: atom id {} at step {} is not in the bed", atoms.string(), a.id[k], af.step));
      const std::uint32_t i = it->second;
      p.x[i] = a.x[k];
      p.v[i] = a.v[k];
      p.force[i] = a.force[k];
      out.present[i] = 1;
      if (!p.kinematic[i]) dv[i] = (half_dt / p.mass[i]) * a.force[k];
      const double* e = af.extra.data() + k * n_extra + 3;  // after vx vy vz
      if (walls) {
        out.contacts.wall_side[i] = {e[0], e[1], e[2]};
        out.contacts.wall_floor[i] = {e[3], e[4], e[5]};
      }
      if (want_trace) {
        const double r = p.radius[i];
        out.lammps_pressure[i] = -e[6] / (3.0 * (4.0 / 3.0 * std::numbers::pi * r * r * r));
      }
    }
    if (rod) {
      const RodPlacement at = rod(af.step);
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p.kinematic[i]) {
          p.x[i] = integrate::placed(bed.x[i], Vec3{0.0, 0.0, at.dz});
          p.v[i] = {0.0, 0.0, at.vz};
          out.present[i] = 1;
        }
    }
    out.max_half_step_effect = normal_pair_forces(pf, pairs, atoms, index, id_shift, p, dv, law, out);
    on_frame(out);
    ++frames;
  });
  if (pair_reader.next(pf))
    throw InputError(
        fmt::format("{} has a frame at step {} beyond the last of {}", pairs.string(), pf.step, atoms.string()));
  return frames;
}

}  // namespace rodpull::io

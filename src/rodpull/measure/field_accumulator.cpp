#include "rodpull/measure/field_accumulator.hpp"

#include <utility>

namespace rodpull::measure {

FieldAccumulator::FieldAccumulator(FieldSetup setup, const Simulation& before)
    : FieldAccumulator(setup, before.particles(), particle_pressure(before, setup.stress)) {}

FieldAccumulator::FieldAccumulator(FieldSetup setup, const ParticleStore& before, std::span<const double> p)
    : setup_(std::move(setup)), map_(setup_.grid.depth.count * setup_.grid.radial.count), rod_(setup_.rod_bins.count) {
  hydro_ = depth_profile(before, p, setup_.grid);
  static_map_ = pressure_map(before, p, setup_.grid);
  const RodProfile rp = rod_profile(before, p, setup_.rod_bins, setup_.rod_diameter);
  static_rod_ = rp.bins;
  n_jam_static_ = rp.n_jam;
}

RodProfile FieldAccumulator::rod(const Simulation& sim) const {
  // Only the rod spheres' stress: the same terms in the same order as the full pass gives them
  // (rod-rod pairs and walls never enter a rod sphere's stress), without every grain's tensor,
  // which cost the paper's bed a third of its withdrawal time at one sample per 100 steps.
  StressOptions o = setup_.stress;
  o.rod_only = true;
  return rod(sim.particles(), particle_pressure(sim, o));
}

RodProfile FieldAccumulator::rod(const ParticleStore& p, std::span<const double> pressure) const {
  return rod_profile(p, pressure, setup_.rod_bins, setup_.rod_diameter);
}

namespace {

StressOptions rod_only(StressSplit split) {
  StressOptions o;
  o.split = split;
  o.include_walls = false;
  o.include_kinetic = false;
  o.rod_only = true;
  return o;
}

}  // namespace

NJamBySplit FieldAccumulator::n_jam_by_split(const Simulation& sim) const {
  return {rod(sim.particles(), particle_pressure(sim, rod_only(StressSplit::contact_point))).n_jam,
          rod(sim.particles(), particle_pressure(sim, rod_only(StressSplit::lammps))).n_jam};
}

NJamBySplit FieldAccumulator::n_jam_by_split(const ParticleStore& p, const Container& box,
                                             const ContactForces& c) const {
  return {rod(p, particle_pressure(p, box, box.home(), c, rod_only(StressSplit::contact_point))).n_jam,
          rod(p, particle_pressure(p, box, box.home(), c, rod_only(StressSplit::lammps))).n_jam};
}

std::pair<double, NJamBySplit> FieldAccumulator::n_jam_all(const Simulation& sim) const {
  const NJamBySplit by = n_jam_by_split(sim);
  switch (setup_.stress.split) {
    case StressSplit::contact_point:
      return {by.contact_point, by};
    case StressSplit::lammps:
      return {by.lammps, by};
    case StressSplit::radical_plane:
      break;
  }
  return {rod(sim).n_jam, by};
}

void FieldAccumulator::frame(double time_s, const Simulation& sim) {
  frame(time_s, sim.particles(), particle_pressure(sim, setup_.stress));
}

void FieldAccumulator::frame(double time_s, const ParticleStore& p, std::span<const double> pressure) {
  map_.add(time_s, pressure_map(p, pressure, setup_.grid));
  rod_.add(time_s, rod_profile(p, pressure, setup_.rod_bins, setup_.rod_diameter).bins);
}

FieldSummary FieldAccumulator::finish(double t0, double t1, double buried_depth) const {
  FieldSummary s;
  s.hydro_mean = hydro_.mean();
  s.hydro_count = hydro_.count;
  s.static_map_mean = static_map_.mean();
  s.static_map_count = static_map_.count;
  const WindowSums steady = map_.average(t0, t1, &s.average_start_s, &s.average_end_s, &s.frames_averaged);
  s.steady_map_mean = steady.mean();
  s.steady_map_count = steady.count;
  s.r_jam = jam_ratio(s.steady_map_mean, s.hydro_mean, setup_.grid.radial.count);
  s.rod_static_mean = static_rod_.mean();
  s.rod_steady_mean = rod_.average(t0, t1).mean();
  s.buried_depth = buried_depth;
  s.jam = jam_radius(s.r_jam, setup_.grid, buried_depth);
  // The static bed's own ratio, judged over the rod's buried length before the pull.
  s.r_jam_static = jam_ratio(s.static_map_mean, s.hydro_mean, setup_.grid.radial.count);
  s.r_jam_excess = jam_excess(s.r_jam, s.r_jam_static);
  s.jam_static = jam_radius(s.r_jam_static, setup_.grid, buried_depth);
  s.jam_excess = jam_radius(s.r_jam_excess, setup_.grid, buried_depth);
  s.n_jam_static = n_jam_static_;
  return s;
}

}  // namespace rodpull::measure

#pragma once
/// \file What a withdrawal measures beyond the rod force (paper §3.3-3.4): the static pressure
/// profile of the bed before pulling, time averages of the pressure map and of the pressure on
/// the rod, N_jam of each sample, and at the end R_jam and the jammed radius over the steady
/// window. The withdrawal loop calls `rod` at every timeseries sample and `frame` every few
/// steps; `finish` takes the steady window once the run is over.
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/pressure_field.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::measure {

struct FieldSetup {
  StressOptions stress;
  FieldGrid grid;
  RodBins rod_bins;
  double rod_diameter = 0.0;  ///< D [m]
  std::string radial_origin;  ///< "axis" or "rod_surface" (for the files)
};

/// Everything the fields file and result.json need, over the steady window.
struct FieldSummary {
  std::vector<double> hydro_mean, hydro_count;            ///< <P_hydro(z)> of the static bed [Pa], grains
  std::vector<double> static_map_mean, static_map_count;  ///< P(r', z) of the static bed [Pa]
  std::vector<double> steady_map_mean, steady_map_count;  ///< <P(r', z)> over the steady window [Pa]
  std::vector<double> r_jam;                              ///< Eq. (4), [depth][radial]
  std::vector<double> r_jam_static;  ///< the static bed's P_static(r', z)/<P_hydro(z)> - 1, [depth][radial]
  std::vector<double> r_jam_excess;  ///< the pull-induced excess r_jam - r_jam_static, [depth][radial]
  JamRadius jam_static;              ///< crossing of r_jam_static (stress locked in by the pouring)
  JamRadius jam_excess;              ///< crossing of r_jam_excess
  std::vector<double> rod_static_mean, rod_steady_mean;  ///< pressure on the rod by depth bin [Pa]
  JamRadius jam;
  double buried_depth = 0.0;                          ///< h at the end of the steady window [m]
  double average_start_s = 0.0, average_end_s = 0.0;  ///< span of the frames averaged [s]
  std::size_t frames_averaged = 0;
  double n_jam_static = 0.0;  ///< N_jam of the static bed [N]
};

/// N_jam by each lever arm of the rod spheres' stress (physics.md §2.2): the paper's Eq. (3) with the
/// contact point at R_i - delta/2 (0.125 d from a rod sphere's centre), and LAMMPS's
/// compute stress/atom, which gives each partner half the distance (0.46-0.66 d). The paper ran
/// LAMMPS, so its N_jam may be either; the ratio is 3.7-5.3 (physics.md §2.3).
struct NJamBySplit {
  double contact_point = 0.0;  ///< [N]
  double lammps = 0.0;         ///< [N]
};

class FieldAccumulator {
 public:
  /// `before`: the bed before the withdrawal (the static reference of Eq. 4).
  FieldAccumulator(FieldSetup setup, const Simulation& before);
  /// The same from a state and its particle pressures P_i [Pa] computed elsewhere (an imported
  /// LAMMPS run: particle_pressure of its contact forces).
  FieldAccumulator(FieldSetup setup, const ParticleStore& before, std::span<const double> pressure);

  /// Pressure on the rod now, and N_jam (one timeseries sample).
  [[nodiscard]] RodProfile rod(const Simulation& sim) const;
  [[nodiscard]] RodProfile rod(const ParticleStore& p, std::span<const double> pressure) const;
  /// N_jam now by each split (the rod spheres' stress only; walls never touch the rod).
  [[nodiscard]] NJamBySplit n_jam_by_split(const Simulation& sim) const;
  [[nodiscard]] NJamBySplit n_jam_by_split(const ParticleStore& p, const Container& box,
                                           const ContactForces& contacts) const;
  /// N_jam by the scenario's split and by each split (one timeseries row), without a pass done
  /// twice: the scenario's split is one of the two, unless it is the radical plane.
  [[nodiscard]] std::pair<double, NJamBySplit> n_jam_all(const Simulation& sim) const;
  /// Add one frame of the pressure map and of the rod profile at withdrawal time t [s].
  void frame(double time_s, const Simulation& sim);
  void frame(double time_s, const ParticleStore& p, std::span<const double> pressure);
  /// Averages over the frames inside [t0, t1], R_jam and the jammed radius for that buried depth.
  [[nodiscard]] FieldSummary finish(double t0, double t1, double buried_depth) const;

  [[nodiscard]] const FieldSetup& setup() const { return setup_; }
  [[nodiscard]] const BlockAverage& map_blocks() const { return map_; }
  [[nodiscard]] const BlockAverage& rod_blocks() const { return rod_; }
  /// The time averages, for a checkpoint to restore (io::write_field_state / read_field_state).
  BlockAverage& map_blocks() { return map_; }
  BlockAverage& rod_blocks() { return rod_; }

 private:
  FieldSetup setup_;
  WindowSums hydro_, static_map_, static_rod_;
  double n_jam_static_ = 0.0;
  BlockAverage map_, rod_;
};

}  // namespace rodpull::measure

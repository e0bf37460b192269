#pragma once
/// \file A validated scenario and the engine configurations it implies.
#include <string>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/geometry/lattice_fill.hpp"
#include "rodpull/geometry/rod.hpp"
#include "rodpull/scenario/keys.hpp"

namespace rodpull::scenario {

/// Typed view of the resolved values, after the cross-key checks.
struct Scenario {
  Values values;
  std::string source;  ///< file name (or "embedded default") for messages

  double density = 0.0, gravity = 0.0;
  ContactParams contact, wall;
  double dt = 0.0, skin = 0.0;
  double grain_diameter = 0.0, polydispersity = 0.0;
  SizeDistribution distribution = SizeDistribution::uniform;
  double container_radius = 0.0, fill_height = 0.0;
  RodSpec rod;         ///< at its initial position
  double depth = 0.0;  ///< h0
  KinematicMass mass_rule = KinematicMass::infinite;
  bool force_control = false;
  double pull_speed = 0.0, travel = 0.0, force_rate = 0.0, duration = 0.0;
  std::uint64_t rest_steps = 0;
  std::uint64_t withdrawal_steps = 0;  ///< total steps of the withdrawal phase
  /// The container's vibration (vibration.*), its first and end steps counted from the start of
  /// the withdrawal phase; not enabled() when there is none.
  Vibration vibration;
  double vibration_gamma = 0.0;      ///< A (2 pi f)^2 / g
  double vibration_frequency = 0.0;  ///< f [Hz]
  GasFlow gas;                       ///< gas.*: the gas's flow through the bed (not enabled(): none)
  double gas_umf = 0.0;              ///< U_mf of the model: the drag law carries a grain [m/s]
  double gas_umf_ergun = 0.0;        ///< Ergun's U_mf at gas.porosity, for reference [m/s]
};

/// Check every cross-key condition and derive the typed fields. Throws InputError that names
/// the source, the keys, their values and the condition.
Scenario resolve(const Values& v, const std::string& source);

/// Engine configuration of the withdrawal phase.
SimulationConfig withdrawal_config(const Scenario& s);

/// Steps between particle frames of the withdrawal: output.dump_every, or where it is 0 the
/// withdrawal's steps divided into output.dump_frames intervals (at least 1); 0 means only the
/// first and the last frame. rodpull and its exported LAMMPS deck dump on the same steps.
std::uint64_t dump_interval(const Scenario& s);

/// Hertz contact time of a head-on collision at speed v (physics.md T2) [s].
double hertz_contact_time(double k_n, double r_eff, double m_eff, double v);

/// Smallest contact time of any contact the scenario can produce at speed v [s].
double shortest_contact_time(const Scenario& s, double v);

/// Targets of preparation.target_phi_core that the preparation can reach (with room for the
/// tolerance), 1.6 mm grains: on the 7.5 Dg calibration beds the deposition friction alone gives
/// phi_core 0.573 at mu_prep = 1 to 0.618 at 0.05. Targets above kTargetPhiFrictionMax are
/// calibrated with the number of taps after a deposition at 0.05 (preparation.taps, scan up to
/// 20 taps at Gamma 1), on beds up to 15 Dg wide: there the taps reach 0.639-0.642, where a
/// 7.5 Dg bed levels off at 0.628-0.632 (wall layering). A target that the scenario's own
/// calibration bed does not reach is rejected after the search, with the range it measured.
inline constexpr double kTargetPhiMin = 0.575;
inline constexpr double kTargetPhiFrictionMax = 0.615;
inline constexpr double kTargetPhiMax = 0.64;
/// Width of the tapped calibration bed, at most (in grain diameters).
inline constexpr double kTapBedWidthDg = 15.0;
/// The most taps the tap calibration tries.
inline constexpr std::uint64_t kTapsMax = 20;

/// Steps per contact required by the stability check.
inline constexpr double kStepsPerContact = 10.0;
/// Time steps per period of the container's vibration, at least.
inline constexpr double kStepsPerPeriod = 20.0;

}  // namespace rodpull::scenario

#pragma once
/// \file Packing-fraction control (spec §4.1, D8): the preparation friction mu_prep that gives a
/// target phi_core, found by bisection on small calibration beds.
///
/// phi_core falls as mu_prep rises (frictionless deposition packs densest). The search works on
/// log(mu_prep) in [kMuPrepMin, kMuPrepMax]: it brackets the target with the two ends, then
/// bisects (with regula falsi steps while they make progress) until a bed is within the
/// tolerance. Every bed it prepared is returned, so callers can cache them: the curve of a
/// calibration bed is deterministic (same seed, same bits).
#include <functional>
#include <vector>

#include "rodpull/scenario/scenario.hpp"

namespace rodpull::scenario {

/// The friction range of the search. Below 0.05 the bed is no denser (measured: phi_core 0.617
/// at 0 and 0.618 at 0.05 on the 7.5 Dg calibration bed) but never settles by the KE criterion.
inline constexpr double kMuPrepMin = 0.05;
inline constexpr double kMuPrepMax = 1.0;

/// One calibration bed: its preparation friction and the phi_core it reached.
struct PhiPoint {
  double mu_prep = 0.0;
  double phi_core = 0.0;
};

struct MuPrepSearch {
  bool reached = false;       ///< a bed within the tolerance was found
  double mu_prep = 0.0;       ///< the best bed's friction
  double phi_core = 0.0;      ///< and its phi_core
  double phi_densest = 0.0;   ///< phi_core at kMuPrepMin: the densest the protocol gets here
  double phi_loosest = 0.0;   ///< phi_core at kMuPrepMax
  std::vector<PhiPoint> evaluated;  ///< beds prepared by this search (not those given as known)
};

/// Find mu_prep with |phi_core(mu_prep) - target| <= tolerance. `known` are beds already
/// prepared (e.g. from a cache); `phi_of` prepares a calibration bed. At most `max_beds` new beds.
MuPrepSearch find_mu_prep(double target, double tolerance, const std::vector<PhiPoint>& known,
                          const std::function<double(double)>& phi_of, int max_beds = 12);

/// The calibration bed of a scenario: the same grains, material, rod and protocol in a small
/// container (at most 7.5 Dg wide, filled at most 12.5 Dg high, rod at most 5 Dg deep) — the
/// scenario itself when it is that small — with the given mu_prep and no target.
Scenario calibration_scenario(const Scenario& s, double mu_prep);

/// The scenario's keys that decide a calibration bed, as text: two scenarios with the same text
/// have the same phi_core(mu_prep) curve (the cache key).
std::string calibration_identity(const Scenario& s);

}  // namespace rodpull::scenario

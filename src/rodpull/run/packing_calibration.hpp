#pragma once
/// \file preparation.target_phi_core: the calibration that finds the preparation setting for the
/// target, with its cache of calibration beds. Targets up to kTargetPhiFrictionMax set the
/// deposition friction mu_prep (bisection); denser ones the number of taps after a deposition at
/// kMuPrepMin (scan, scenario/packing_control.hpp).
///
/// The cache is one JSON file, phi_calibration.json, in $RODPULL_CACHE_DIR, else
/// $XDG_CACHE_HOME/rodpull, else ~/.cache/rodpull. It holds, for each calibration bed (keyed by
/// the full text of every key that shapes it: grains, material, rod, protocol, seed, and the
/// knob), the (mu_prep, phi_core) or (taps, phi_core) pairs prepared so far. Those pairs are exact (the preparation is
/// deterministic), so any later search can use them. It is written atomically (temporary +
/// rename) after merging with what is on disk at that moment; an unreadable or corrupt file is
/// left untouched (with a warning) and the calibration runs without it. Deleting it only costs
/// recomputation.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

struct CalibratedScenario {
  scenario::Scenario scenario;  ///< with preparation.mu_prep (and .taps) set (unchanged without a target)
  nlohmann::json record;        ///< what was done, for preparation.json (null without a target)
  /// The calibration beds' (mu_prep, phi_core) curve: the slope of the first correction step.
  std::vector<std::pair<double, double>> friction_curve;
};

/// Without a target: `s` as it is. With one: the calibrated mu_prep or taps (from the cache or new
/// calibration beds, which are added to the cache). When the scenario's bed is its own
/// calibration bed, InputError naming the key, the value and the range measured when the target
/// is out of the protocol's reach for these grains; a larger bed reaches other values (it is
/// denser), so there the closest setting is returned and prepare_bed_at_target decides.
CalibratedScenario calibrate_packing(const scenario::Scenario& s);

using BedAttempt = scenario::BedPoint;

/// The bed of a target, found by feedback on the bed itself.
struct TargetBed {
  scenario::Scenario scenario;         ///< with the preparation.mu_prep and .taps of the bed kept
  Simulation sim;                      ///< the bed kept: within the tolerance, or else the closest
  scenario::PreparationReport report;  ///< of the bed kept
  nlohmann::json record;               ///< the calibration record with the attempts added
  bool reached = false;
  double phi_core = 0.0;
};

/// Tolerance on the prepared bed's own phi_core: the +-0.003 promised. It is measured on the bed
/// kept, so no margin is needed (the calibration beds keep theirs: they only stand for the bed).
inline constexpr double kBedTolerance = 0.003;
/// Preparations of the scenario's own bed at most (friction steps, then the taps' single
/// deposition counts as one).
inline constexpr int kMaxBedAttempts = 5;

/// Prepare the scenario's own bed at the target of `cal` (calibrate_packing's result).
///
/// A calibration bed is smaller than the bed it stands for, and the two differ by a few 1e-3 to
/// 2e-2 in phi_core (the small bed's core is closer to its walls; measured: 0.598 on the default
/// bed against 0.589 on its calibration bed, 0.615 against 0.598 on the paper's bed). So the bed
/// itself is measured and the setting corrected: the deposition friction where the calibration
/// curve moved by the first bed's offset reaches the target, then by Newton steps in
/// log(mu_prep) on the secant of the two closest beds (scenario::next_mu_prep); the densest
/// friction too loose, the bed is tapped one tap at a time (each count finished on a copy).
/// Beds at mu_prep >= scenario::kQuasiStaticFromMuPrep are relaxed quasi-statically (unless the
/// scenario already relaxes so). At most kMaxBedAttempts beds; without one within kBedTolerance
/// the closest is returned with reached = false.
TargetBed prepare_bed_at_target(const CalibratedScenario& cal, const scenario::PreparationProgress& progress = {});

/// Where the cache lives (see above); empty when no location is known.
std::string calibration_cache_path();

}  // namespace rodpull::run

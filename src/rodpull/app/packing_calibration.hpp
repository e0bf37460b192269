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
#include <string>

#include <nlohmann/json.hpp>

#include "rodpull/scenario/scenario.hpp"

namespace rodpull::app {

struct CalibratedScenario {
  scenario::Scenario scenario;  ///< with preparation.mu_prep (and .taps) set (unchanged without a target)
  nlohmann::json record;        ///< what was done, for preparation.json (null without a target)
};

/// Without a target: `s` as it is. With one: the calibrated mu_prep or taps (from the cache or new
/// calibration beds, which are added to the cache). InputError naming the key, the value and the
/// range measured when the target is out of the protocol's reach for these grains.
CalibratedScenario calibrate_packing(const scenario::Scenario& s);

/// Where the cache lives (see above); empty when no location is known.
std::string calibration_cache_path();

}  // namespace rodpull::app

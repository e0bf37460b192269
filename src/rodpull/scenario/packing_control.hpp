#pragma once
/// \file Packing-fraction control (physics.md §4.1, D8): the preparation friction mu_prep that gives a
/// target phi_core, found by bisection on small calibration beds.
///
/// phi_core falls as mu_prep rises (frictionless deposition packs densest). The search works on
/// log(mu_prep) in [kMuPrepMin, kMuPrepMax]: it brackets the target with the two ends, then
/// bisects (with regula falsi steps while they make progress) until a bed is within the
/// tolerance. Every bed it prepared is returned, so callers can cache them: the curve of a
/// calibration bed is deterministic (same seed, same bits).
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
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
  bool reached = false;             ///< a bed within the tolerance was found
  double mu_prep = 0.0;             ///< the best bed's friction
  double phi_core = 0.0;            ///< and its phi_core
  double phi_densest = 0.0;         ///< phi_core at kMuPrepMin: the densest the protocol gets here
  double phi_loosest = 0.0;         ///< phi_core at kMuPrepMax
  std::vector<PhiPoint> evaluated;  ///< beds prepared by this search (not those given as known)
};

/// Tapping, for targets denser than friction alone gives (above kTargetPhiFrictionMax): the bed
/// is deposited at kMuPrepMin, then tapped preparation.taps times (scenario/tapping.hpp, with the
/// scenario's tap_amplitude, tap_period_s and tap_mu). phi_core rises with the taps and levels
/// off: on the 7.5 Dg calibration bed (Gamma 1, frictionless taps) from 0.618 untapped to 0.629
/// after 4 taps and 0.628-0.632 from 7 to 24 taps (0.608 -> 0.628-0.631 for another seed).
/// The search scans the tap count up from 0 (at most kTapsMax, scenario.hpp) and stops after
/// the first bed within the tolerance as soon as a further tap brings phi_core no closer.

/// One tapped calibration bed: its number of taps and the phi_core it reached.
struct TapPoint {
  std::uint64_t taps = 0;
  double phi_core = 0.0;
};

struct TapSearch {
  bool reached = false;             ///< a bed within the tolerance was found
  std::uint64_t taps = 0;           ///< the chosen bed's taps (the closest one the scan saw)
  double phi_core = 0.0;            ///< and its phi_core
  double phi_untapped = 0.0;        ///< phi_core with no taps
  double phi_densest = 0.0;         ///< the largest phi_core of the beds looked at
  std::vector<TapPoint> evaluated;  ///< beds prepared by this search (not those given as known)
};

/// Scan taps = 0, 1, ... max_taps (phi_of is called with increasing counts, so a caller can tap
/// one bed further and further) until a bed is within the tolerance and the next is no closer.
/// An untapped bed already denser than target + tolerance ends the scan at once (taps only
/// compact). `known` as for find_mu_prep.
TapSearch find_taps(double target, double tolerance, const std::vector<TapPoint>& known,
                    const std::function<double(std::uint64_t)>& phi_of, std::uint64_t max_taps = kTapsMax);

/// The preparation knob a target is calibrated with.
enum class PackingKnob {
  friction,  ///< preparation.mu_prep (bisection), the scenario's own taps
  taps,      ///< preparation.taps (scan) at mu_prep = kMuPrepMin
};
PackingKnob knob_for_target(double target);

/// Find mu_prep with |phi_core(mu_prep) - target| <= tolerance. `known` are beds already
/// prepared (e.g. from a cache); `phi_of` prepares a calibration bed. At most `max_beds` new beds.
MuPrepSearch find_mu_prep(double target, double tolerance, const std::vector<PhiPoint>& known,
                          const std::function<double(double)>& phi_of, int max_beds = 12);

/// The calibration bed of a scenario: the same grains, material, rod and protocol in a small
/// container (at most 7.5 Dg wide, filled at most 12.5 Dg high, rod at most 5 Dg deep) — the
/// scenario itself when it is that small — with the given mu_prep and no target.
Scenario calibration_scenario(const Scenario& s, double mu_prep);
/// The tapped calibration bed: calibration_scenario(s, kMuPrepMin) with that many taps, at most
/// kTapBedWidthDg wide instead of 7.5 Dg.
Scenario tap_calibration_scenario(const Scenario& s, std::uint64_t taps);

/// The scenario's keys that decide a calibration bed, as text: two scenarios with the same text
/// have the same phi_core(knob) curve (the cache key). Every key but the knob's, the target and
/// those of the withdrawal, the output and the threads; the tap knob's text starts with a line
/// naming it, so the two curves of one scenario never share a key.
std::string calibration_identity(const Scenario& s, PackingKnob knob = PackingKnob::friction);

/// The same for the scenario's own bed (not its calibration bed), whatever its mu_prep and taps:
/// the key of the beds prepare_bed_at_target (run/packing_calibration.hpp) made of it, each
/// cached as (mu_prep, taps, phi_core).
std::string bed_identity(const Scenario& s);

/// bed_identity without its seed: the beds of two scenarios that differ only in
/// simulation.seed (replicas) share it. Their phi_core(mu_prep) curves agree far better than a
/// calibration bed's with the bed's: at the paper's geometry (51 d, Dg/D 1.422) two seeds gave
/// 0.6272 and 0.6274 at mu_prep 0.05, 0.6226 at 0.0807 and 0.6219 at 0.0817, where the 7.5 Dg
/// calibration bed is 0.009-0.019 looser (docs/scenario.md).
std::string seed_sibling_identity(const std::string& bed_identity);

/// A bed of the scenario itself (not a calibration bed) and the phi_core it reached.
struct BedPoint {
  double mu_prep = 0.0;
  std::uint64_t taps = 0;
  double phi_core = 0.0;
  double wall_s = 0.0;        ///< what preparing it cost [s]
  bool quasi_static = false;  ///< relaxed quasi-statically (quasi_static_relaxation)
};

/// phi_core falls with log(mu_prep): about -0.015 per unit from 0.618 at 0.05 to 0.573 at 1 on
/// the calibration beds. The slope used where no beds give one.
inline constexpr double kDefaultSlope = -0.015;

/// d phi_core / d log(mu_prep) of a (mu_prep, phi_core) curve at mu: the least-squares line
/// through the points within a factor 3 of mu (the curve is a trend plus a few 1e-3 of noise);
/// kDefaultSlope where they do not give a falling one.
double curve_slope(const std::vector<std::pair<double, double>>& curve, double mu);

/// A (mu_prep, phi_core) curve made non-increasing in log(mu_prep) by pooling adjacent points
/// that violate it (isotonic least squares), linear between the pooled points: the trend of
/// calibration beds whose phi_core scatters by a few 1e-3 from bed to bed.
class MonotoneCurve {
 public:
  explicit MonotoneCurve(const std::vector<std::pair<double, double>>& curve);
  /// Two pooled points at least: a trend to move and invert.
  [[nodiscard]] bool usable() const { return knots_.size() >= 2; }
  /// phi_core at mu (the end values beyond the points).
  [[nodiscard]] double phi_at(double mu) const;
  /// phi_core of its loosest pooled point (at the largest mu_prep).
  [[nodiscard]] double loosest() const { return knots_.back().second; }
  /// log(mu_prep) where the curve reaches phi; beyond its ends, kDefaultSlope from the end point.
  [[nodiscard]] double log_mu_at(double phi) const;

 private:
  std::vector<std::pair<double, double>> knots_;  ///< (log mu, phi), strictly rising x
};

/// The next mu_prep for a bed from its beds prepared so far (all untapped): from two beds or
/// more, a Newton step in log(mu) from the closest bed on the secant of the two closest when it
/// falls, else on the slope of the calibration beds' `curve` there; from one bed whose offset
/// from the calibration curve (MonotoneCurve) puts the target beyond the loosest calibration
/// bed, where the curve moved by that offset reaches it.
/// Kept inside the bracket the beds give (10 % in from its ends) and inside
/// [kMuPrepMin, kMuPrepMax].
double next_mu_prep(const std::vector<BedPoint>& beds, double target,
                    const std::vector<std::pair<double, double>>& curve);

/// The quasi-static relaxation of loose beds (docs/scenario.md, "Loose beds"): quenched every
/// kQuasiStaticBlockSteps steps, at most kQuasiStaticMaxBlocks blocks. A deposit at a large
/// mu_prep, left to move 10,000 steps (the default block) between quenches after the friction
/// is restored, slumps and packs: the paper's bed never fell below 0.597 that way, and stays at
/// 0.591 quenched every 1,000 steps (docs/scenario.md). At smaller friction the two relaxations
/// differ little: 0.6003 at mu_prep 0.264 quasi-statically, 0.5994 at 0.289 with the default.
inline constexpr std::uint64_t kQuasiStaticBlockSteps = 1000;
inline constexpr std::uint64_t kQuasiStaticMaxBlocks = 600;
/// A target search (run/packing_calibration.hpp) relaxes its beds of at least this mu_prep
/// quasi-statically. Measured on the paper's bed with the default blocks: 0.5994 at mu_prep
/// 0.29, then 0.5968, 0.5973 and 0.5972 at 0.54, 0.94 and 0.99, so friction above ~0.5 buys
/// nothing there; quasi-statically 0.5938, 0.5916, 0.5913 and 0.5909 at 0.45, 0.62, 0.84 and 1.
inline constexpr double kQuasiStaticFromMuPrep = 0.5;
/// `s` with the quasi-static relaxation.
Scenario quasi_static_relaxation(const Scenario& s);
/// Whether `s` relaxes with blocks no longer than the quasi-static one.
bool relaxes_quasi_statically(const Scenario& s);

/// The friction above which the rest of the range is short enough to extrapolate into.
inline constexpr double kMuPrepSaturated = 0.9;

/// Whether the friction cannot make this bed loose enough: its untapped bed of the largest
/// mu_prep (>= kMuPrepSaturated) is denser than target + tolerance, and stays so at kMuPrepMax
/// on the secant through it and the bed of the next lower friction. Friction saturates on the
/// paper's bed (bench/results/d219e2e/prepare_paper.md: phi_core 0.5968, 0.5973 and 0.5972 at mu_prep
/// 0.54, 0.94 and 0.99 for target 0.59); the bracket of next_mu_prep would otherwise creep
/// toward kMuPrepMax one bed (minutes, at the paper's size) at a time.
bool loosest_friction_too_dense(const std::vector<BedPoint>& beds, double target, double tolerance);

}  // namespace rodpull::scenario

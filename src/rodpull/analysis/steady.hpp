#pragma once
/// \file The steady-force rule of paper §3.1 (docs/analysis.md) and the yield
/// point of a creep-meter record (paper Fig. 3).
#include <optional>
#include <string>
#include <vector>

namespace rodpull::analysis {

/// A force-time record: samples in time order. Displacement δz is optional.
struct ForceRecord {
  std::string source;                  ///< file it came from (for messages)
  std::vector<double> time_s;          ///< strictly increasing [s]
  std::vector<double> force_N;         ///< withdrawal force F [N]
  std::vector<double> displacement_m;  ///< rod displacement δz [m]; empty when absent
};

/// Which columns of a record CSV hold time, force and (optionally) displacement. An empty
/// displacement name means "use `displacement_m` if present, otherwise none".
struct RecordColumns {
  std::string time = "time_s";
  std::string force = "force_N";
  std::string displacement;
};

/// Reads a record CSV. Throws InputError for a missing column, a non-number, fewer than two
/// samples or times that do not strictly increase.
ForceRecord read_force_record(const std::string& path, const RecordColumns& columns = {});

/// Result of the steady-force rule.
struct SteadyForce {
  double force_mean_N = 0;       ///< ⟨F⟩, mean over the steady window [N]
  double force_std_N = 0;        ///< standard deviation over the steady window [N]
  double steady_start_s = 0;     ///< time of the window's first sample [s]
  double steady_end_s = 0;       ///< time of the last sample [s]
  double F_end_N = 0;            ///< mean over the last `window` seconds [N]
  double sigma_end_N = 0;        ///< standard deviation over the last `window` seconds [N]
  std::size_t first_index = 0;   ///< index of the window's first sample
  std::size_t sample_count = 0;  ///< samples in the steady window
};

/// The paper's rule: F_end and σ_end are the mean and standard deviation (n − 1 normalised) of
/// the samples with t ≥ t_last − window_s; the steady window is the longest contiguous run of
/// samples ending at the last one with |F − F_end| < 3 σ_end (≤ when σ_end = 0, so a constant
/// record is steady throughout); ⟨F⟩ is its mean. Throws InputError when window_s ≤ 0, when the
/// record is not longer than the window, or when the last window holds fewer than 2 samples.
SteadyForce steady_force(const ForceRecord& record, double window_s = 5.0);

/// The first slip (paper Fig. 3): under force control F follows the ramp R·t with δz ≈ 0
/// until the grains yield, after which δz grows.
struct YieldPoint {
  double time_s = 0;         ///< onset of the slip [s] (see find_yield)
  double force_N = 0;        ///< F at that sample [N]
  double ramp_rate_N_s = 0;  ///< R, least-squares slope of F(t) before the yield [N/s]
  double travel_m = 0;       ///< total displacement of the record δz(end) − δz(0) [m]
  std::size_t index = 0;
};

/// Locates the yield point; std::nullopt when the record has no displacement or the rod never
/// moved (travel ≤ 0). Detection: the first sample where δz − δz(0) exceeds 1 % of the total
/// travel (far above the nm-scale creep of the static regime, far below the mm-scale slip).
/// Onset: from there back to the first sample of the contiguous run above the static regime's
/// mean + 5 standard deviations (taken over the first half of the samples before detection).
std::optional<YieldPoint> find_yield(const ForceRecord& record);

/// Mean displacement δz − δz(0) over the steady window [m] (0 without a displacement column):
/// the buried depth at measurement is h = h0 − this (spec decision D7).
double steady_displacement(const ForceRecord& record, const SteadyForce& steady);

/// The mean of F over whole periods of a periodic forcing (a vibrated container): over the last
/// n = floor((t1 - t0) / period) periods before t1, [t1 - n period, t1], as the time integral of
/// the record (trapezoids, the start interpolated) divided by n period. A plain mean over a
/// window that holds a fraction of a period more is biased by that fraction's part of the
/// oscillation.
struct PeriodMean {
  double force_mean_N = 0;  ///< [N]
  std::size_t periods = 0;  ///< n
  double start_s = 0;       ///< t1 - n period [s]
};
/// std::nullopt when [t0, t1] holds no whole period, or lies outside the record.
std::optional<PeriodMean> period_mean(const ForceRecord& record, double t0, double t1, double period);

}  // namespace rodpull::analysis

#pragma once
/// \file Pressure fields around the rod (paper §3.3, Eq. 4; physics.md §2.3): the static profile
/// <P_hydro(z)>, the time-averaged map <P(r', z)>, the pressure on the rod by depth and N_jam,
/// R_jam = <P>/<P_hydro> - 1 and the jammed radius where R_jam crosses zero.
///
/// Depth z is measured down from the free surface of the bed. Windows overlap: a window of
/// centre c and half-width w takes every particle whose centre lies in [c - w, c + w], as the
/// paper's "r' +- 2.55d, z +- 2d" averages. Means are over particles (each P_i counts once).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rodpull/core/particles.hpp"

namespace rodpull::measure {

/// Windows of half-width `half_width` centred at first + k step, k = 0 .. count-1 [m].
struct Windows {
  double first = 0.0, step = 0.0, half_width = 0.0;
  std::size_t count = 0;
  [[nodiscard]] double centre(std::size_t k) const { return first + static_cast<double>(k) * step; }
  [[nodiscard]] double lo(std::size_t k) const { return centre(k) - half_width; }
  [[nodiscard]] double hi(std::size_t k) const { return centre(k) + half_width; }
  /// Calls visit(k) for every window containing x.
  template <class F>
  void for_each_containing(double x, F&& visit) const;
};

/// Where the fields are sampled.
struct FieldGrid {
  double surface_z = 0.0;      ///< height of the free surface; depth = surface_z - z [m]
  double radial_origin = 0.0;  ///< r' = sqrt(x^2 + y^2) - radial_origin (0: axis; D/2: rod surface) [m]
  Windows depth;               ///< in depth below the surface
  Windows radial;              ///< in r'
};

/// Windows centred at step, 2 step, ... up to `extent` (at least one window) [m].
Windows windows_up_to(double extent, double step, double half_width);

/// Sums of P_i and particle counts per window; `sum` and `count` have the same layout.
struct WindowSums {
  std::vector<double> sum;  ///< [Pa]
  std::vector<double> count;
  /// Mean per window [Pa]; NaN where no particle fell in.
  [[nodiscard]] std::vector<double> mean() const;
  void add(const WindowSums& o);
  void clear();
};

/// Grain pressures by depth window (all radii): the profile of paper Fig. 7a.
WindowSums depth_profile(const ParticleStore& p, std::span<const double> pressure, const FieldGrid& g);
/// Grain pressures by (depth, radial) window, row-major [depth][radial].
WindowSums pressure_map(const ParticleStore& p, std::span<const double> pressure, const FieldGrid& g);

/// Depth bins of the rod for N_jam: [k dh, (k+1) dh) below the surface, the last one ending at
/// the buried depth (physics.md §2.3).
struct RodBins {
  double surface_z = 0.0;  ///< [m]
  double bin = 0.0;        ///< dh [m]
  std::size_t count = 0;   ///< bins down to the initial buried depth
};

/// Pressure on the rod by depth (rod spheres binned by the depth of their centre).
struct RodProfile {
  WindowSums bins;            ///< P_i of rod spheres per depth bin
  double buried_depth = 0.0;  ///< h: surface to the rod's lowest point [m]
  /// N_jam = sum over bins of (mean P of the bin) pi D (bin width inside the buried length) [N];
  /// empty bins count zero.
  double n_jam = 0.0;
};

RodProfile rod_profile(const ParticleStore& p, std::span<const double> pressure, const RodBins& bins,
                       double rod_diameter);

/// Time averages kept in at most 2 * max_blocks blocks of consecutive frames, so that the mean over
/// any final window of the run (known only at its end) can be taken in bounded memory: when the
/// blocks are full, neighbours merge and each block holds twice as many frames.
class BlockAverage {
 public:
  explicit BlockAverage(std::size_t size, std::size_t max_blocks = 128);
  void add(double time_s, const WindowSums& frame);
  /// Pooled sums of the blocks that lie entirely in [t0, t1]; *first, *last: their time span,
  /// *frames: how many frames they hold.
  [[nodiscard]] WindowSums average(double t0, double t1, double* first = nullptr, double* last = nullptr,
                                   std::size_t* frames = nullptr) const;
  struct Block {
    double t_first = 0.0, t_last = 0.0;
    std::size_t frames = 0;
    WindowSums sums;
  };
  [[nodiscard]] const std::vector<Block>& blocks() const { return blocks_; }
  [[nodiscard]] std::size_t frames_per_block() const { return per_block_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  /// Continue from saved blocks (a checkpoint): the same averages as if never interrupted.
  /// Throws RunError when a block's layout does not match `size`.
  void restore(std::vector<Block> blocks, std::size_t frames_per_block);

 private:
  std::size_t size_, max_blocks_, per_block_ = 1;
  std::vector<Block> blocks_;
};

/// R_jam(r', z) = <P(r', z)>/<P_hydro(z)> - 1 (paper Eq. 4), layout [depth][radial]; NaN where a
/// window is empty or P_hydro <= 0.
std::vector<double> jam_ratio(std::span<const double> map_mean, std::span<const double> hydro_mean,
                              std::size_t n_radial);

/// What the outward scan of R_jam found at one depth.
enum class Crossing : int {
  found = 0,      ///< R_jam goes from > 0 to <= 0
  no_excess = 1,  ///< R_jam <= 0 already at the innermost window with data
  beyond = 2,     ///< R_jam > 0 in every window with data: the zone reaches past the last one
  excluded = 3,   ///< depth window not inside the buried length, or no data
};

/// Fewer depths with a crossing than this give no headline radius (status "few_depths").
inline constexpr std::size_t kMinHeadlineDepths = 3;

struct JamRadius {
  std::vector<double> crossing;  ///< per depth window: r' of the first crossing [m], NaN if none
  std::vector<Crossing> status;
  /// per depth window: for a censored depth (beyond), the centre of its outermost window with
  /// data, which the radius exceeds [m]; NaN otherwise
  std::vector<double> censored_at;
  double mean = 0.0;            ///< mean crossing over the depths where one was found [m]; NaN if none
  double spread = 0.0;          ///< their standard deviation [m] (0 for one depth, NaN for none)
  double standard_error = 0.0;  ///< spread / sqrt(found) [m]; NaN below 2 depths
  /// mean over the found and the censored depths, each censored one counted at censored_at: a
  /// lower bound of the depth-mean radius when some depths are censored [m]; NaN if none of either
  double lower_bound = 0.0;
  std::size_t found = 0, no_excess = 0, beyond = 0;
  /// What the radius may be reported as:
  /// - "measured": crossings at >= kMinHeadlineDepths depths, none censored: the headline is `mean`;
  /// - "lower_bound": some depths censored (the zone reaches past the last window): the radius is
  ///   at least `lower_bound`, and `mean` (over the others) is biased low;
  /// - "few_depths": crossings at 1 or 2 depths only, none censored: not a headline value;
  /// - "none": no depth has an excess next to the rod.
  std::string status_text;
};

/// The jammed radius: at each depth window that lies inside the buried length [0, buried_depth],
/// scan R_jam outward from the rod and interpolate linearly the first crossing of zero.
JamRadius jam_radius(std::span<const double> r_jam, const FieldGrid& g, double buried_depth);

/// R_jam of the static bed, P(r', z)/<P_hydro(z)> - 1 (stress locked in by the pouring), and the
/// pull-induced excess R_jam - R_static = (<P(r', z)> - P_static(r', z)) / <P_hydro(z)>; NaN where
/// either window is empty or P_hydro <= 0. Layout [depth][radial].
std::vector<double> jam_excess(std::span<const double> r_jam, std::span<const double> r_static);

template <class F>
void Windows::for_each_containing(double x, F&& visit) const {
  if (count == 0 || step <= 0.0) return;
  // Windows k with |x - centre(k)| <= half_width.
  const double k_lo = std::ceil((x - half_width - first) / step);
  const double k_hi = std::floor((x + half_width - first) / step);
  const double lo_k = std::max(k_lo, 0.0);
  const double hi_k = std::min(k_hi, static_cast<double>(count) - 1.0);
  for (double k = lo_k; k <= hi_k; k += 1.0) visit(static_cast<std::size_t>(k));
}

}  // namespace rodpull::measure

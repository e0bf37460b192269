#include "rodpull/measure/pressure_field.hpp"

#include <limits>
#include <utility>

#include <numbers>
#include "rodpull/core/error.hpp"

namespace rodpull::measure {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double cylindrical_radius(const Vec3& x) { return std::sqrt(x.x * x.x + x.y * x.y); }
}  // namespace

Windows windows_up_to(double extent, double step, double half_width) {
  Windows w;
  w.first = step;
  w.step = step;
  w.half_width = half_width;
  w.count = step > 0.0 && extent >= step ? static_cast<std::size_t>(std::floor(extent / step + 1e-9)) : 1;
  return w;
}

std::vector<double> WindowSums::mean() const {
  std::vector<double> m(sum.size(), kNaN);
  for (std::size_t k = 0; k < sum.size(); ++k)
    if (count[k] > 0) m[k] = sum[k] / count[k];
  return m;
}

void WindowSums::add(const WindowSums& o) {
  if (sum.empty()) {
    *this = o;
    return;
  }
  for (std::size_t k = 0; k < sum.size(); ++k) {
    sum[k] += o.sum[k];
    count[k] += o.count[k];
  }
}

void WindowSums::clear() {
  std::fill(sum.begin(), sum.end(), 0.0);
  std::fill(count.begin(), count.end(), 0.0);
}

WindowSums depth_profile(const ParticleStore& p, std::span<const double> pressure, const FieldGrid& g) {
  WindowSums w{std::vector<double>(g.depth.count, 0.0), std::vector<double>(g.depth.count, 0.0)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    g.depth.for_each_containing(g.surface_z - p.x[i].z, [&](std::size_t k) {
      w.sum[k] += pressure[i];
      w.count[k] += 1.0;
    });
  }
  return w;
}

WindowSums pressure_map(const ParticleStore& p, std::span<const double> pressure, const FieldGrid& g) {
  const std::size_t nr = g.radial.count;
  WindowSums w{std::vector<double>(g.depth.count * nr, 0.0), std::vector<double>(g.depth.count * nr, 0.0)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    const double rp = cylindrical_radius(p.x[i]) - g.radial_origin;
    g.depth.for_each_containing(g.surface_z - p.x[i].z, [&](std::size_t kz) {
      g.radial.for_each_containing(rp, [&](std::size_t kr) {
        w.sum[kz * nr + kr] += pressure[i];
        w.count[kz * nr + kr] += 1.0;
      });
    });
  }
  return w;
}

RodProfile rod_profile(const ParticleStore& p, std::span<const double> pressure, const RodBins& b,
                       double rod_diameter) {
  RodProfile out;
  out.bins = {std::vector<double>(b.count, 0.0), std::vector<double>(b.count, 0.0)};
  double bottom = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.kinematic[i]) continue;
    bottom = std::min(bottom, p.x[i].z - p.radius[i]);
    const double depth = b.surface_z - p.x[i].z;
    if (depth < 0.0 || b.bin <= 0.0) continue;
    const auto k = static_cast<std::size_t>(depth / b.bin);
    if (k >= b.count) continue;
    out.bins.sum[k] += pressure[i];
    out.bins.count[k] += 1.0;
  }
  out.buried_depth = std::isfinite(bottom) ? std::max(0.0, b.surface_z - bottom) : 0.0;
  // N_jam = int_0^h P_rod(h') pi D dh' with P_rod the bin mean (paper §3.3).
  for (std::size_t k = 0; k < b.count; ++k) {
    if (out.bins.count[k] == 0.0) continue;
    const double lo = static_cast<double>(k) * b.bin;
    const double width = std::clamp(out.buried_depth - lo, 0.0, b.bin);
    out.n_jam += out.bins.sum[k] / out.bins.count[k] * std::numbers::pi * rod_diameter * width;
  }
  return out;
}

BlockAverage::BlockAverage(std::size_t size, std::size_t max_blocks)
    : size_(size), max_blocks_(std::max<std::size_t>(max_blocks, 1)) {}

void BlockAverage::add(double time_s, const WindowSums& frame) {
  if (blocks_.empty() || blocks_.back().frames >= per_block_) {
    if (blocks_.size() >= 2 * max_blocks_) {
      // Merge neighbours: half as many blocks, each twice as long.
      std::vector<Block> merged;
      for (std::size_t k = 0; k + 1 < blocks_.size(); k += 2) {
        Block m = blocks_[k];
        m.t_last = blocks_[k + 1].t_last;
        m.frames += blocks_[k + 1].frames;
        m.sums.add(blocks_[k + 1].sums);
        merged.push_back(std::move(m));
      }
      blocks_.swap(merged);
      per_block_ *= 2;
    }
    if (blocks_.empty() || blocks_.back().frames >= per_block_) {
      Block b;
      b.t_first = time_s;
      b.sums = {std::vector<double>(size_, 0.0), std::vector<double>(size_, 0.0)};
      blocks_.push_back(std::move(b));
    }
  }
  Block& b = blocks_.back();
  b.t_last = time_s;
  b.frames += 1;
  b.sums.add(frame);
}

void BlockAverage::restore(std::vector<Block> blocks, std::size_t frames_per_block) {
  for (const Block& b : blocks)
    if (b.sums.sum.size() != size_ || b.sums.count.size() != size_)
      throw RunError("field blocks: a saved block does not match the window layout");
  blocks_ = std::move(blocks);
  per_block_ = std::max<std::size_t>(frames_per_block, 1);
}

WindowSums BlockAverage::average(double t0, double t1, double* first, double* last, std::size_t* frames) const {
  WindowSums out{std::vector<double>(size_, 0.0), std::vector<double>(size_, 0.0)};
  double f = kNaN, l = kNaN;
  std::size_t n = 0;
  for (const Block& b : blocks_) {
    if (b.t_first < t0 || b.t_last > t1) continue;
    out.add(b.sums);
    if (n == 0) f = b.t_first;
    l = b.t_last;
    n += b.frames;
  }
  if (first) *first = f;
  if (last) *last = l;
  if (frames) *frames = n;
  return out;
}

std::vector<double> jam_ratio(std::span<const double> map_mean, std::span<const double> hydro_mean,
                              std::size_t n_radial) {
  std::vector<double> r(map_mean.size(), kNaN);
  for (std::size_t k = 0; k < map_mean.size(); ++k) {
    const double h = hydro_mean[k / n_radial];
    if (std::isfinite(map_mean[k]) && std::isfinite(h) && h > 0.0) r[k] = map_mean[k] / h - 1.0;
  }
  return r;
}

JamRadius jam_radius(std::span<const double> r_jam, const FieldGrid& g, double buried_depth) {
  const std::size_t nz = g.depth.count, nr = g.radial.count;
  JamRadius out;
  out.crossing.assign(nz, kNaN);
  out.censored_at.assign(nz, kNaN);
  out.status.assign(nz, Crossing::excluded);
  double sum = 0.0, sum2 = 0.0, bound_sum = 0.0;
  for (std::size_t kz = 0; kz < nz; ++kz) {
    if (g.depth.lo(kz) < 0.0 || g.depth.hi(kz) > buried_depth) continue;
    // Outward scan over the windows with data; the first sign change is the edge of the zone.
    std::size_t prev = nr;
    bool any = false;
    for (std::size_t kr = 0; kr < nr; ++kr) {
      const double v = r_jam[kz * nr + kr];
      if (!std::isfinite(v)) continue;
      if (!any) {
        any = true;
        if (v <= 0.0) {
          out.status[kz] = Crossing::no_excess;
          break;
        }
        out.status[kz] = Crossing::beyond;
      } else if (v <= 0.0) {
        const double vp = r_jam[kz * nr + prev];
        const double c0 = g.radial.centre(prev), c1 = g.radial.centre(kr);
        out.crossing[kz] = c0 + (c1 - c0) * vp / (vp - v);
        out.status[kz] = Crossing::found;
        break;
      }
      prev = kr;
    }
    switch (out.status[kz]) {
      case Crossing::found:
        ++out.found;
        sum += out.crossing[kz];
        sum2 += out.crossing[kz] * out.crossing[kz];
        bound_sum += out.crossing[kz];
        break;
      case Crossing::no_excess:
        ++out.no_excess;
        break;
      case Crossing::beyond:
        ++out.beyond;
        out.censored_at[kz] = g.radial.centre(prev);
        bound_sum += out.censored_at[kz];
        break;
      case Crossing::excluded:
        break;
    }
  }
  out.standard_error = kNaN;
  if (out.found == 0) {
    out.mean = out.spread = kNaN;
  } else {
    const double n = static_cast<double>(out.found);
    out.mean = sum / n;
    out.spread = out.found > 1 ? std::sqrt(std::max(0.0, (sum2 - n * out.mean * out.mean) / (n - 1.0))) : 0.0;
    if (out.found > 1) out.standard_error = out.spread / std::sqrt(n);
  }
  const std::size_t bounded = out.found + out.beyond;
  out.lower_bound = bounded > 0 ? bound_sum / static_cast<double>(bounded) : kNaN;
  if (out.beyond > 0)
    out.status_text = "lower_bound";
  else if (out.found >= kMinHeadlineDepths)
    out.status_text = "measured";
  else if (out.found > 0)
    out.status_text = "few_depths";
  else
    out.status_text = "none";
  return out;
}

std::vector<double> jam_excess(std::span<const double> r_jam, std::span<const double> r_static) {
  std::vector<double> out(r_jam.size(), kNaN);
  for (std::size_t k = 0; k < r_jam.size() && k < r_static.size(); ++k)
    if (std::isfinite(r_jam[k]) && std::isfinite(r_static[k])) out[k] = r_jam[k] - r_static[k];
  return out;
}

}  // namespace rodpull::measure

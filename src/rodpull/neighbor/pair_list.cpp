#include "rodpull/neighbor/pair_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "rodpull/core/error.hpp"
#include "rodpull/core/parallel.hpp"

namespace rodpull {

bool NeighborList::moved_beyond_half_skin(double max_d2) const { return max_d2 > 0.25 * skin_ * skin_; }

bool NeighborList::needs_rebuild(const ParticleStore& p) const {
  if (builds_ == 0 || x_at_build_.size() != p.size()) return true;
  double max_d2 = 0.0;
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static) reduction(max : max_d2) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) max_d2 = std::max(max_d2, norm2(p.x[i] - x_at_build_[i]));
  return moved_beyond_half_skin(max_d2);
}

int NeighborList::Grid::index(const Vec3& x) const {
  auto clampi = [](int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); };
  const int ix = clampi(static_cast<int>(std::floor((x.x - lo.x) / cell)), nx);
  const int iy = clampi(static_cast<int>(std::floor((x.y - lo.y) / cell)), ny);
  const int iz = clampi(static_cast<int>(std::floor((x.z - lo.z) / cell)), nz);
  return (iz * ny + iy) * nx + ix;
}

NeighborList::Grid NeighborList::make_grid(const ParticleStore& p) const {
  Grid g;
  if (p.size() == 0) {
    g.cell = 1.0;
    return g;
  }
  Vec3 lo = p.x[0], hi = p.x[0];
  double rmax = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = {std::min(lo.x, p.x[i].x), std::min(lo.y, p.x[i].y), std::min(lo.z, p.x[i].z)};
    hi = {std::max(hi.x, p.x[i].x), std::max(hi.y, p.x[i].y), std::max(hi.z, p.x[i].z)};
    rmax = std::max(rmax, p.radius[i]);
    sum += p.x[i].x + p.x[i].y + p.x[i].z + p.radius[i];  // NaN or inf stays in the sum
  }
  // A cell at least as wide as the largest cutoff, so that 27 cells hold every candidate.
  double cell = 2.0 * rmax + skin_;
  const Vec3 ext = hi - lo;
  // A non-finite position or radius makes the loop below endless or the cell index undefined
  // (seen: an infinite velocity in a bed file sent it spinning); states are validated at load,
  // so this is a run gone bad.
  if (!std::isfinite(sum) || !(std::isfinite(cell) && cell > 0.0)) {
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(std::isfinite(p.x[i].x) && std::isfinite(p.x[i].y) && std::isfinite(p.x[i].z) &&
            std::isfinite(p.radius[i])))
        throw RunError("neighbour list: particle id " + std::to_string(p.id[i]) +
                       " has a non-finite position or radius");
    throw RunError("neighbour list: non-finite extent of the particles");
  }
  // Stray particles (a grain thrown high while pouring) must not inflate the grid.
  const double max_cells = 8.0 * static_cast<double>(p.size()) + 1000.0;
  for (;;) {
    const double n = (std::floor(ext.x / cell) + 1) * (std::floor(ext.y / cell) + 1) * (std::floor(ext.z / cell) + 1);
    if (n <= max_cells) break;
    cell *= 1.26;
  }
  g.lo = lo;
  g.cell = cell;
  g.nx = static_cast<int>(std::floor(ext.x / cell)) + 1;
  g.ny = static_cast<int>(std::floor(ext.y / cell)) + 1;
  g.nz = static_cast<int>(std::floor(ext.z / cell)) + 1;
  return g;
}

std::vector<std::uint32_t> NeighborList::spatial_order(const ParticleStore& p) const {
  const Grid g = make_grid(p);
  std::vector<int> cell(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) cell[i] = g.index(p.x[i]);
  std::vector<std::uint32_t> perm(p.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) { return cell[a] < cell[b]; });
  return perm;
}

std::vector<SavedHistory> NeighborList::save_history(const ParticleStore& p) const {
  std::vector<SavedHistory> saved;
  const PairList& pl = pairs_;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const Vec3& s = pl.shear[k];
    if (s.x == 0.0 && s.y == 0.0 && s.z == 0.0) continue;
    const ParticleId a = p.id[pl.first[k]];
    const ParticleId b = p.id[pl.second[k]];
    // s_ji = -s_ij: store oriented from the lower id.
    saved.push_back({pair_key(a, b), a < b ? s : -s});
  }
  std::sort(saved.begin(), saved.end(), [](const SavedHistory& l, const SavedHistory& r) { return l.key < r.key; });
  return saved;
}

void NeighborList::build(const ParticleStore& p, std::span<const SavedHistory> saved) {
  const std::size_t n = p.size();
  const Grid g = make_grid(p);
  const int ncell = g.nx * g.ny * g.nz;

  // Counting sort of particles into cells.
  std::vector<int> cell_of(n);
  std::vector<std::uint32_t> cell_start(static_cast<std::size_t>(ncell) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = g.index(p.x[i]);
    ++cell_start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
  std::vector<std::uint32_t> members(n);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  const double skin = skin_;
  // Visits candidate partners j > i of particle i in a fixed order (cells, then index), so the
  // list, and every sum over it, is the same whatever the thread count.
  auto for_candidates = [&](std::size_t i, auto&& emit) {
    const int c = cell_of[i];
    const int ix = c % g.nx, iy = (c / g.nx) % g.ny, iz = c / (g.nx * g.ny);
    const bool rod_i = p.species[i] == Species::rod;
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = iz + dz;
      if (z < 0 || z >= g.nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = iy + dy;
        if (y < 0 || y >= g.ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = ix + dx;
          if (x < 0 || x >= g.nx) continue;
          const int cc = (z * g.ny + y) * g.nx + x;
          for (std::uint32_t m = cell_start[cc]; m < cell_start[cc + 1]; ++m) {
            const std::uint32_t j = members[m];
            if (j <= i) continue;
            // Rod spheres are one rigid body: rod-rod pairs never interact.
            if (rod_i && p.species[j] == Species::rod) continue;
            const double cut = p.radius[i] + p.radius[j] + skin;
            if (norm2(p.x[i] - p.x[j]) < cut * cut) emit(j);
          }
        }
      }
    }
  };

  PairList& pl = pairs_;
  pl.offset.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t count = 0;
    for_candidates(i, [&](std::uint32_t) { ++count; });
    pl.offset[i + 1] = count;
  }
  std::partial_sum(pl.offset.begin(), pl.offset.end(), pl.offset.begin());
  const std::size_t npairs = pl.offset[n];
  pl.first.resize(npairs);
  pl.second.resize(npairs);
  pl.shear.assign(npairs, Vec3{});
  pl.force.assign(npairs, Vec3{});
  pl.n_cross_ft.assign(npairs, Vec3{});

#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t k = pl.offset[i];
    for_candidates(i, [&](std::uint32_t j) {
      pl.first[k] = static_cast<std::uint32_t>(i);
      pl.second[k] = j;
      if (!saved.empty()) {
        const ParticleId a = p.id[i], b = p.id[j];
        const std::uint64_t key = pair_key(a, b);
        auto it = std::lower_bound(saved.begin(), saved.end(), key,
                                   [](const SavedHistory& h, std::uint64_t v) { return h.key < v; });
        if (it != saved.end() && it->key == key) pl.shear[k] = a < b ? it->shear : -it->shear;
      }
      ++k;
    });
  }

  build_transposed_index(pl, n);
  x_at_build_ = p.x;
  ++builds_;
  ++generation_;
}

void NeighborList::build_transposed_index(PairList& pl, std::size_t n) {
  // For each particle, the pairs in which it is the second partner, in pair order, for the
  // per-particle reduction.
  const std::size_t npairs = pl.size();
  pl.rev_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < npairs; ++k) ++pl.rev_offset[pl.second[k] + 1];
  std::partial_sum(pl.rev_offset.begin(), pl.rev_offset.end(), pl.rev_offset.begin());
  pl.rev_pair.resize(npairs);
  std::vector<std::uint32_t> fill(pl.rev_offset.begin(), pl.rev_offset.end() - 1);
  for (std::size_t k = 0; k < npairs; ++k) pl.rev_pair[fill[pl.second[k]]++] = static_cast<std::uint32_t>(k);
}

void NeighborList::restore(const ParticleStore& p, PairList pairs, std::vector<Vec3> x_at_build,
                           std::uint64_t rebuilds) {
  const std::size_t n = p.size();
  const std::size_t npairs = pairs.first.size();
  if (pairs.second.size() != npairs || pairs.shear.size() != npairs || pairs.force.size() != npairs ||
      pairs.n_cross_ft.size() != npairs || x_at_build.size() != n)
    throw std::invalid_argument("pair list arrays of different lengths");
  pairs.offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::uint32_t i = pairs.first[k], j = pairs.second[k];
    if (j >= n || i >= j || (k > 0 && i < pairs.first[k - 1]))
      throw std::invalid_argument("pair list not in build order");
    ++pairs.offset[i + 1];
  }
  std::partial_sum(pairs.offset.begin(), pairs.offset.end(), pairs.offset.begin());
  build_transposed_index(pairs, n);
  pairs_ = std::move(pairs);
  x_at_build_ = std::move(x_at_build);
  builds_ = rebuilds + 1;
  ++generation_;
}

}  // namespace rodpull

#pragma once
/// \file Half pair list with a skin, in CSR order, carrying tangential history across rebuilds.
///
/// A pair (i, j), i < j, is listed when |x_i - x_j| < R_i + R_j + skin at the build. The list is
/// rebuilt only when some particle has moved more than skin/2 since, so no contact can be
/// missed in between. History is keyed by the ordered pair of persistent ids, never by index,
/// so it survives rebuilds and any reordering of the particles.
#include <cstdint>
#include <span>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// The pairs, their history and the per-pair results of the last force pass.
struct PairList {
  std::vector<std::uint32_t> offset;      ///< pairs of first partner i: [offset[i], offset[i+1])
  std::vector<std::uint32_t> first;       ///< i of each pair
  std::vector<std::uint32_t> second;      ///< j of each pair (j > i)
  std::vector<Vec3> shear;                ///< history, oriented as the force on i
  std::vector<std::uint32_t> rev_offset;  ///< pairs whose second partner is j: rev_pair[rev_offset[j]..]
  std::vector<std::uint32_t> rev_pair;
  std::vector<Vec3> force;       ///< force on i of each pair (last evaluation)
  std::vector<Vec3> n_cross_ft;  ///< n x F_t of each pair; torque on each partner is -R n x F_t

  [[nodiscard]] std::size_t size() const { return first.size(); }
};

/// History of one contact, oriented from the lower id to the higher id.
struct SavedHistory {
  std::uint64_t key;
  Vec3 shear;
};

inline std::uint64_t pair_key(ParticleId a, ParticleId b) {
  const ParticleId lo = a < b ? a : b;
  const ParticleId hi = a < b ? b : a;
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

/// Cell-grid neighbour search producing a PairList.
class NeighborList {
 public:
  explicit NeighborList(double skin_m = 0.0) : skin_(skin_m) {}

  void set_skin(double skin_m) { skin_ = skin_m; }
  [[nodiscard]] double skin() const { return skin_; }

  /// True when the largest displacement since the last build exceeds skin/2.
  [[nodiscard]] bool needs_rebuild(const ParticleStore& p) const;
  /// The rebuild criterion itself, for a caller that measured the largest squared
  /// displacement since the build in its own pass (Simulation::step).
  [[nodiscard]] bool moved_beyond_half_skin(double max_d2) const;

  /// Spatial order (particles sorted by grid cell), to apply with ParticleStore::permute before
  /// build() for memory locality. The history is kept by ids, so any order is safe.
  [[nodiscard]] std::vector<std::uint32_t> spatial_order(const ParticleStore& p) const;

  /// Snapshot of the history of the current list, keyed by ids; valid across a permute().
  [[nodiscard]] std::vector<SavedHistory> save_history(const ParticleStore& p) const;

  /// Rebuild the list for the current positions, restoring history from `saved`.
  void build(const ParticleStore& p, std::span<const SavedHistory> saved);

  /// Rebuild keeping the current list's history (no reordering in between).
  void rebuild(const ParticleStore& p) { build(p, save_history(p)); }

  /// Positions at the last build (same index order as the particles): they decide when the
  /// next rebuild happens, so a resumed run needs them to rebuild on the same steps.
  [[nodiscard]] const std::vector<Vec3>& positions_at_build() const { return x_at_build_; }

  /// Reinstate a list exactly as it was saved: the same pairs in the same order (the order
  /// fixes the summation order of the forces, hence the bits), their history and last forces,
  /// and the positions at that build. `pairs.first` must be sorted (as build() leaves it);
  /// offsets and the transposed index are derived. Throws std::invalid_argument if the arrays
  /// do not fit the particles.
  void restore(const ParticleStore& p, PairList pairs, std::vector<Vec3> x_at_build, std::uint64_t rebuilds);

  [[nodiscard]] const PairList& pairs() const { return pairs_; }
  [[nodiscard]] PairList& pairs() { return pairs_; }
  /// Builds after the first one (the first is part of setup, as LAMMPS counts).
  [[nodiscard]] std::uint64_t rebuild_count() const { return builds_ > 0 ? builds_ - 1 : 0; }
  void set_rebuild_count(std::uint64_t n) { builds_ = n + 1; }
  [[nodiscard]] bool built() const { return builds_ > 0; }
  /// Changes whenever the pairs change (build or restore), so that data derived from the list
  /// (per-pair constants, wall candidates) knows when to be derived again.
  [[nodiscard]] std::uint64_t generation() const { return generation_; }

 private:
  struct Grid {
    Vec3 lo;
    double cell = 0.0;
    int nx = 1, ny = 1, nz = 1;
    [[nodiscard]] int index(const Vec3& x) const;
  };
  [[nodiscard]] Grid make_grid(const ParticleStore& p) const;
  static void build_transposed_index(PairList& pl, std::size_t n);

  double skin_;
  PairList pairs_;
  std::vector<Vec3> x_at_build_;
  std::uint64_t builds_ = 0;
  std::uint64_t generation_ = 0;
};

}  // namespace rodpull

#pragma once
/// \file The pair pass of a force evaluation: the Hertz-with-history law (hertz_history.hpp) for
/// a range of listed pairs, written so the compiler vectorises it.
///
/// Why a second body of the law: the pair pass is most of a step (about 65 % in a settled bed),
/// and the scalar hertz_history has three branches per pair that keep the compiler from using
/// SIMD. This body computes every lane and selects at the end, in the same operations and the
/// same order as hertz_history, and its file is compiled without floating-point contraction
/// (no FMA), so each pair gets the same bits as hertz_history on every CPU and every clone
/// (tests/unit/test_pair_forces.cpp checks that bit for bit, for both bodies below).
///
/// Two bodies: on an AVX-512 CPU (x86-64-v4, detected at run time) the per-particle inputs are
/// read as packed 32-byte rows, eight at a time, and transposed in registers; elsewhere the
/// portable body (clones for x86-64-v3 and the baseline) reads the same rows lane by lane.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// Four doubles of one particle, 32-byte aligned, so that the AVX-512 pair pass reads each with
/// one load and transposes eight of them in registers: with three separate doubles per vector
/// the compiler assembles every lane from scalar loads, which was most of the pass.
struct alignas(32) PackedRow {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
};

/// Per-particle inputs of the pair and wall passes, packed: (x, y, z, R), (v, m) and
/// (omega, 0). The mass is the wall law's effective mass: a wall candidate then reads three rows,
/// where it read six arrays. The laws form R omega from the first and the third row, the product
/// they formed from the arrays. The rows hold the state itself, not a product of it, so that a
/// step can leave the next step's half-kicked state in them alone (Simulation, `ahead_`).
struct PackedParticles {
  std::vector<PackedRow> position_radius, velocity, spin;

  void resize(std::size_t n) {
    position_radius.resize(n);
    velocity.resize(n);
    spin.resize(n);
  }
  void set(std::size_t i, const Vec3& x, double r, const Vec3& v, const Vec3& omega, double m) {
    position_radius[i] = {x.x, x.y, x.z, r};
    velocity[i] = {v.x, v.y, v.z, m};
    spin[i] = {omega.x, omega.y, omega.z, 0.0};
  }
};

/// The sums of one particle's pair results: the force on it and the sum of its pairs' n x F_t.
/// One cache line each, so that the pair pass's additions to a second partner, the leading edge
/// of what it writes, touch one line.
struct alignas(64) PairSums {
  Vec3 force, n_cross_ft;
};
static_assert(sizeof(PairSums) == 64, "the AVX-512 bodies read and write PairSums as one 512-bit row");

/// Where the pair sums of each particle are: row (i - base) & mask, a thread's ring in
/// FusedForces; base 0 and mask all ones, a plain array. The passes copy it into a local before
/// their loops: their stores to the sums may alias the pass, whose fields would be loaded again
/// after each.
struct SumsRing {
  PairSums* rows = nullptr;
  std::size_t base = 0, mask = ~std::size_t{0};
  [[nodiscard]] PairSums& operator[](std::size_t i) const { return rows[(i - base) & mask]; }
};

/// Inputs and outputs of the pair pass. Per-particle arrays are indexed by first/second; per-pair
/// arrays by the pair index k.
struct PairPass {
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const double* m_eff = nullptr;  ///< effective mass of the pair (physics.md §1.6), fixed at the build
  const PackedRow* position_radius = nullptr;
  const PackedRow* velocity = nullptr;
  const PackedRow* spin = nullptr;
  Vec3* shear = nullptr;       ///< history, updated in place
  Vec3* force = nullptr;       ///< force on the first partner
  Vec3* n_cross_ft = nullptr;  ///< n x F_t
  ContactParams law;
  double dt = 0.0;
  /// Ask for the second partners' rows a block ahead. In a large bed they come from memory:
  /// the second partner of a pair lies up to a cross-section of the bed above the first, the
  /// leading edge of the rows the pass reads, and the hardware does not foresee it. In a small
  /// bed they are in cache, and the requests only cost. The pairs' history and effective masses
  /// are asked for a block ahead too (measured: bench/ENGINE.md, "Measured choices", prefetch).
  bool prefetch = false;
  /// Per-particle sums formed in the pass, where the pair's results are still in registers
  /// (FusedForces::evaluate): for each pair in pair order, -F and n x F_t are added to the
  /// sums of its second partner, then F and n x F_t to those of its first partner, each only for
  /// a partner in [sum_lo, sum_hi). A particle's second-partner pairs all come before its
  /// first-partner pairs, so its sums are formed in the order of the gather over PairList
  /// (second-partner pairs, then first-partner pairs, each in pair order) and round alike. The
  /// sums of [sum_lo, sum_hi) must be zero before, and name only particles whose pairs are all in
  /// this pass's range. Null rows: no sums.
  SumsRing sums{};
  std::size_t sum_lo = 0, sum_hi = 0;
  /// With sums: also store every pair's results in `force` and `n_cross_ft`. Without, only those
  /// of the pairs with a partner outside [sum_lo, sum_hi), which the caller gathers; the others
  /// keep what they held. Only observers of a step read them (stresses, the rod's normal load,
  /// checkpoints), and their stores were a seventh of the full bed's step. Without sums, the
  /// results are always stored.
  bool store_results = true;
};

/// Inputs and outputs of the wall pass: the candidates of one wall (the grains that can touch it
/// before the next rebuild), each named by its particle index.
struct WallPass {
  const std::uint32_t* index = nullptr;        ///< candidate particles
  const PackedRow* position_radius = nullptr;  ///< PackedParticles' rows, indexed by particle
  const PackedRow* velocity = nullptr;
  const PackedRow* spin = nullptr;
  /// Per candidate (as `index`): its history with this wall, updated in place. Kept in the
  /// candidates' order, not the particles': in a bed larger than the caches a per-particle array
  /// cost a miss from memory per candidate, half of the wall pass (394,100 particles).
  Vec3* shear = nullptr;
  Vec3* force = nullptr;       ///< per candidate: this wall's force on it
  Vec3* n_cross_ft = nullptr;  ///< per candidate: n x F_t
  ContactParams law;
  double dt = 0.0;
  /// Where the container is and how fast it moves (geometry/container.hpp, ContainerPose): the
  /// cylinder's axis, subtracted from the grains' x and y, and the walls' velocity, subtracted
  /// from theirs. Zero for a container at rest, which leaves the bits of a fixed wall.
  double axis_x = 0.0, axis_y = 0.0;
  Vec3 wall_velocity{};
};

/// The container's walls (geometry/container.hpp): the cylinder's radius or the floor's present
/// height goes with it.
enum class WallKind { cylinder, floor };

/// Wall contacts of candidates [begin, end), with the same bits as wall_force() of
/// cylinder_contact() or floor_contact(): a grain off the wall gets zero force and history.
/// Why a second body: a wall contact in the scalar law cost as much as ten pairs in the pair
/// pass, an eighth of the full bed's step for its ~5,000 grains at the side wall.
void evaluate_walls(const WallPass& pass, WallKind wall, double where, std::size_t begin, std::size_t end, bool update);

/// Evaluate pairs [begin, end). `update` false: a setup evaluation (history neither
/// accumulated nor projected), as hertz_history. Pairs not touching get zero force and history.
/// Uses the AVX-512 body where the CPU has it.
void evaluate_pairs(const PairPass& pass, std::size_t begin, std::size_t end, bool update);
/// The same with the portable body (AVX2 or baseline clone), for tests on AVX-512 machines.
void evaluate_pairs_portable(const PairPass& pass, std::size_t begin, std::size_t end, bool update);

}  // namespace rodpull

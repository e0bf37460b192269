#pragma once
/// \file The pair pass of a force evaluation: the Hertz-with-history law (hertz_history.hpp) for
/// a range of listed pairs, written so the compiler vectorises it.
///
/// Why a second body of the law: the pair pass is most of a step (about 65 % in a settled bed),
/// and the scalar hertz_history has three branches per pair that keep the compiler from using
/// SIMD. This body computes every lane and selects at the end, in the same operations and the
/// same order as hertz_history, and its file is compiled without floating-point contraction
/// (no FMA), so each pair gets the same bits as hertz_history on every CPU and every clone
/// (tests/unit/test_pair_forces.cpp checks that bit for bit). The function is built for
/// x86-64-v4 (AVX-512), x86-64-v3 (AVX2) and the portable baseline, and the loader picks one.
#include <cstddef>
#include <cstdint>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// Inputs and outputs of the pair pass. Per-particle arrays are indexed by first/second; per-pair
/// arrays by the pair index k.
struct PairPass {
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const double* r_eff = nullptr;  ///< R_i R_j / (R_i + R_j), fixed at the list build
  const double* m_eff = nullptr;  ///< effective mass of the pair (spec §1.6), fixed at the build
  const Vec3* x = nullptr;
  const Vec3* v = nullptr;
  const Vec3* omega = nullptr;
  const double* radius = nullptr;
  Vec3* shear = nullptr;       ///< history, updated in place
  Vec3* force = nullptr;       ///< force on the first partner
  Vec3* n_cross_ft = nullptr;  ///< n x F_t
  ContactParams law;
  double dt = 0.0;
};

/// Evaluate pairs [begin, end). `update` false: a setup evaluation (history neither
/// accumulated nor projected), as hertz_history. Pairs not touching get zero force and history.
void evaluate_pairs(const PairPass& pass, std::size_t begin, std::size_t end, bool update);

}  // namespace rodpull

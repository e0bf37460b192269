#pragma once
/// \file Tapping (physics.md §4.1): the container is given short vertical pulses; between two pulses
/// the bed flies up, lands and settles, and every landing lets grains drop into the holes below
/// them, so the bed compacts tap by tap.
///
/// The pulse is idealised as instantaneous: in the container's frame (the frame of the floor,
/// the wall and the rod, which is fixed to the container) every grain receives the same upward
/// velocity v0 = Gamma sqrt(g Dg) at once. A bed at rest then leaves the floor together and, in
/// free flight, its centre of mass rises by v0^2 / (2 g) before it falls back.
#include <cstdint>
#include <functional>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::scenario {

/// Add v0 [m/s] to the vertical velocity of every grain (kinematic particles untouched): the
/// grains' momentum grows by M v0, their kinetic energy by M v0^2 / 2 + v0 P_z.
void tap(Simulation& sim, double v0);

struct TapProtocol {
  std::uint64_t taps = 0;          ///< number of taps
  double v0 = 0.0;                 ///< upward velocity given by a tap [m/s]
  std::uint64_t period_steps = 0;  ///< steps from one tap to the next (flight, landing, settling)
};

/// Tap `sim` (set up, at its current friction and time step) p.taps times; after each period
/// the grains are quenched, so every tap starts from a bed at rest. Drag is off while tapping
/// (a free flight). `progress(taps done)` is called after each tap.
void tap_bed(Simulation& sim, const TapProtocol& p, const std::function<void(std::uint64_t)>& progress = {});

}  // namespace rodpull::scenario

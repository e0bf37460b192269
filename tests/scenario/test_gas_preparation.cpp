// The preparation gas (preparation.gas_velocity_over_umf): while the bed is deposited, an upward
// gas carries the share of each grain's weight that its drag at rest gives, and the walls, the
// floor and the rod carry the rest; the gas is off once the bed is deposited.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rodpull/scenario/prepare.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::scenario {
namespace {

Scenario tiny_bed_with_gas(double over_umf) {
  Values v;
  v.set("container.diameter_m", 9e-3, "test");
  v.set("container.fill_height_m", 6e-3, "test");
  v.set("rod.depth_m", 3e-3, "test");
  v.set("rod.above_m", 2e-3, "test");
  v.set("preparation.mu_prep", 0.5, "test");
  // Long enough to come to rest (the balance below says whether it did); the lightened grains
  // creep for longer than KE/(M g d) 1e-9 allows, so the step cap ends the gas's deposition.
  v.set("preparation.ke_sediment", 1e-9, "test");
  v.set("preparation.max_sediment_steps", 300000LL, "test");
  v.set("preparation.gas_velocity_over_umf", over_umf, "test");
  return resolve(v, "test");
}

struct Balance {
  double support = 0.0;  ///< upward force of floor, side wall and rod on the grains [N]
  double weight = 0.0;   ///< M g [N]
  double lift = 0.0;     ///< the gas's drag on the grains at rest, from the drag law alone [N]
  double gas_u = 0.0;    ///< the gas's superficial velocity during the deposition [m/s]
};

/// The vertical balance of the grains at the last check of the sedimentation.
Balance deposited_balance(const Scenario& s, bool* gas_off_after) {
  GasFlow gas = s.gas;
  gas.superficial_velocity = s.values.real("preparation.gas_velocity_over_umf") *
                             fluidization_velocity(gas, s.grain_diameter, s.density, s.gravity);
  Balance b;
  PreparationReport rep;
  const Simulation bed = deposit_bed(s, &rep, [&](const char* phase, std::uint64_t, const Simulation& sim) {
    if (std::string(phase) != "sediment") return;
    const ParticleStore& p = sim.particles();
    b = {};
    b.gas_u = sim.config().gas.superficial_velocity;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.kinematic[i]) continue;
      b.support += sim.wall_force_floor()[i].z + sim.wall_force_side()[i].z;
      b.weight += p.mass[i] * s.gravity;
      if (gas.enabled()) b.lift += gas_drag(gas, p.radius[i], {}).z;
    }
    b.support -= sim.kinematic_force().z;  // the rod's reaction on the grains
  });
  *gas_off_after = !bed.config().gas.enabled();
  EXPECT_NEAR(b.gas_u, gas.superficial_velocity, 1e-12);
  return b;
}

TEST(GasPreparation, TheGasCarriesItsShareOfTheWeightWhileTheBedIsDeposited) {
  bool off = false;
  const Balance none = deposited_balance(tiny_bed_with_gas(0.0), &off);
  EXPECT_NEAR(none.support, none.weight, 1e-3 * none.weight);
  const Balance gas = deposited_balance(tiny_bed_with_gas(0.7), &off);
  // Di Felice's drag grows faster than linearly with U: 0.7 U_mf carries about 0.6 of the weight.
  EXPECT_GT(gas.lift, 0.4 * gas.weight);
  EXPECT_LT(gas.lift, 0.8 * gas.weight);
  EXPECT_NEAR(gas.support, gas.weight - gas.lift, 1e-3 * gas.weight);
  test::measured("gas preparation: support / (M g - lift) at 0.7 U_mf", gas.support / (gas.weight - gas.lift), 1.0, "");
  // Off once deposited: what follows (taps, relaxation) acts on the full weight.
  EXPECT_TRUE(off);
}

}  // namespace
}  // namespace rodpull::scenario

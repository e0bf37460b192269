// Packing fraction from exact volumes (physics.md §4.2) against analytic values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rodpull/measure/packing.hpp"

namespace rodpull::measure {
namespace {

TEST(Packing, SphereSlabVolumeAnalytic) {
  const double R = 1.0;
  EXPECT_NEAR(sphere_slab_volume(0.0, R, -2, 2), 4.0 / 3.0 * std::numbers::pi, 1e-14);
  EXPECT_NEAR(sphere_slab_volume(0.0, R, 0, 2), 2.0 / 3.0 * std::numbers::pi, 1e-14);
  // Cap of height h: pi h^2 (3R - h)/3.
  const double h = 0.3;
  EXPECT_NEAR(sphere_slab_volume(0.0, R, R - h, 5), std::numbers::pi * h * h * (3 * R - h) / 3, 1e-14);
}

TEST(Packing, AnnulusCutsSumToTheWholeSphere) {
  // A sphere split by three annuli and two slabs: the pieces add up to 4/3 pi R^3.
  const double R = 0.7, s = 1.1, zc = 0.2;
  double sum = 0.0;
  for (auto [r1, r2] : {std::pair{0.0, 0.9}, std::pair{0.9, 1.3}, std::pair{1.3, 3.0}})
    for (auto [z1, z2] : {std::pair{-1.0, 0.35}, std::pair{0.35, 2.0}})
      sum += sphere_annulus_slab_volume(s, zc, R, r1, r2, z1, z2);
  EXPECT_NEAR(sum, 4.0 / 3.0 * std::numbers::pi * R * R * R, 1e-9);
  // Half-space cut by a huge annulus inner radius through the centre line: a circle of radius
  // r1 = s with large curvature radius approaches a plane through the centre -> ~half.
  const double half = sphere_annulus_slab_volume(100.0, 0.0, R, 0.0, 100.0, -5, 5);
  EXPECT_NEAR(half / (4.0 / 3.0 * std::numbers::pi * R * R * R), 0.5, 0.01);
}

TEST(Packing, HandPlacedLatticeMatchesAnalyticFraction) {
  // Simple cubic lattice of spacing a and radius R: phi = (4/3 pi R^3)/a^3 in the bulk.
  const double a = 1e-3, R = 0.45e-3;
  ParticleStore p;
  ParticleId id = 0;
  for (int i = -14; i <= 14; ++i)
    for (int j = -14; j <= 14; ++j)
      for (int k = 0; k < 30; ++k) {
        const Vec3 x{i * a, j * a, (k + 0.5) * a};
        if (std::hypot(x.x, x.y) < 13.5e-3) p.add(id++, Species::grain, R, 2500.0, x);
      }
  const double expected = 4.0 / 3.0 * std::numbers::pi * R * R * R / (a * a * a);
  // Slab boundaries on lattice mid-planes make the cut exact in z; the curved annulus edges
  // average out over many cells.
  const double phi = region_packing_fraction(p, 2e-3, 11e-3, 5e-3, 25e-3);
  EXPECT_NEAR(phi, expected, 0.003);
  const PackingFractions pf = packing_fractions(p, 14e-3, 1.125e-3, 0.9e-3, 3.0);
  EXPECT_NEAR(pf.surface_height, 30e-3, 0.5e-3);
  // The core's z limits are not on lattice mid-planes here, hence the wider tolerance.
  EXPECT_NEAR(pf.phi_core, expected, 0.006);
}

}  // namespace
}  // namespace rodpull::measure

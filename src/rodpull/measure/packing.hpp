#pragma once
/// \file Packing fraction from exact sphere-region volumes (physics.md §4.2).
#include <vector>

#include "rodpull/core/particles.hpp"

namespace rodpull::measure {

/// Volume of a sphere (centre height zc, radius R) inside the slab z1 <= z <= z2 [m^3].
double sphere_slab_volume(double zc, double R, double z1, double z2);

/// Volume of a sphere inside the annulus r1 <= r <= r2 (about the z axis) and the slab [m^3];
/// `s` is the horizontal distance of the centre from the axis. Gauss-Legendre in the polar angle.
double sphere_annulus_slab_volume(double s, double zc, double R, double r1, double r2, double z1, double z2);

/// Overlap area of two circles of radii a and b whose centres are a distance s apart [m^2].
double circle_overlap_area(double a, double b, double s);

struct PackingFractions {
  double phi_global = 0.0;      ///< sum V_i / (pi Rc^2 H_s), the experiment's M/(rho V) analogue
  double phi_core = 0.0;        ///< exact volumes in the core region (away from walls, floor, surface, rod)
  double surface_height = 0.0;  ///< H_s: where phi(z) falls to half its bulk value [m]
  double core_r1 = 0.0, core_r2 = 0.0, core_z1 = 0.0, core_z2 = 0.0;  ///< the core region [m]
  double margin = 0.0;  ///< distance of the core from each boundary actually used [m]
};

/// phi of the grains (kinematic particles excluded) in a cylinder of radius Rc with a floor at
/// z = 0, around a rod of diameter D. The core excludes `margin` (default 3 Dg) next to each
/// boundary (physics.md §4.2 suggests 3-5 Dg), less in a container too narrow for it.
PackingFractions packing_fractions(const ParticleStore& p, double container_radius, double rod_diameter,
                                   double grain_diameter, double margin_in_grains = 3.0);

/// phi in the given annulus-slab region from exact volumes.
double region_packing_fraction(const ParticleStore& p, double r1, double r2, double z1, double z2);

}  // namespace rodpull::measure

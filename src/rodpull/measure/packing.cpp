#include "rodpull/measure/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gsl/gsl_integration.h>

namespace rodpull::measure {

double sphere_slab_volume(double zc, double R, double z1, double z2) {
  const double a = std::max(z1, zc - R), b = std::min(z2, zc + R);
  if (a >= b) return 0.0;
  const double pa = a - zc, pb = b - zc;
  return std::numbers::pi * (R * R * (b - a) - (pb * pb * pb - pa * pa * pa) / 3.0);
}

double circle_overlap_area(double a, double b, double s) {
  if (a <= 0.0 || b <= 0.0) return 0.0;
  if (s >= a + b) return 0.0;
  if (s <= std::fabs(a - b)) return std::numbers::pi * std::min(a, b) * std::min(a, b);
  const double c1 = std::clamp((s * s + a * a - b * b) / (2.0 * s * a), -1.0, 1.0);
  const double c2 = std::clamp((s * s + b * b - a * a) / (2.0 * s * b), -1.0, 1.0);
  const double k = (-s + a + b) * (s + a - b) * (s - a + b) * (s + a + b);
  return a * a * std::acos(c1) + b * b * std::acos(c2) - 0.5 * std::sqrt(std::max(k, 0.0));
}

namespace {
const gsl_integration_glfixed_table* gl_table() {
  // 64 points: the integrand is smooth in theta except where a circle edge is crossed, and the
  // error there is far below the statistical noise of any bed.
  static const gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(64);
  return t;
}

struct AnnulusCut {
  double s, zc, R, r1, r2;
};

double cut_area(double theta, void* params) {
  const auto* c = static_cast<const AnnulusCut*>(params);
  const double rho = c->R * std::cos(theta);
  // dz = R cos(theta) dtheta for z = zc + R sin(theta).
  return (circle_overlap_area(rho, c->r2, c->s) - circle_overlap_area(rho, c->r1, c->s)) * c->R * std::cos(theta);
}
}  // namespace

double sphere_annulus_slab_volume(double s, double zc, double R, double r1, double r2, double z1, double z2) {
  const double a = std::max(z1, zc - R), b = std::min(z2, zc + R);
  if (a >= b) return 0.0;
  if (s - R >= r2 || s + R <= r1) return 0.0;
  if (s - R >= r1 && s + R <= r2) return sphere_slab_volume(zc, R, z1, z2);  // wholly inside radially
  AnnulusCut c{s, zc, R, r1, r2};
  gsl_function f{&cut_area, &c};
  const double ta = std::asin(std::clamp((a - zc) / R, -1.0, 1.0));
  const double tb = std::asin(std::clamp((b - zc) / R, -1.0, 1.0));
  return gsl_integration_glfixed(&f, ta, tb, gl_table());
}

double region_packing_fraction(const ParticleStore& p, double r1, double r2, double z1, double z2) {
  double solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    const double s = std::hypot(p.x[i].x, p.x[i].y);
    solid += sphere_annulus_slab_volume(s, p.x[i].z, p.radius[i], r1, r2, z1, z2);
  }
  const double vol = std::numbers::pi * (r2 * r2 - r1 * r1) * (z2 - z1);
  return vol > 0.0 ? solid / vol : 0.0;
}

PackingFractions packing_fractions(const ParticleStore& p, double Rc, double D, double Dg, double margin) {
  PackingFractions out;
  double zmax = 0.0, solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    zmax = std::max(zmax, p.x[i].z + p.radius[i]);
    solid += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
  }
  if (zmax <= 0.0) return out;
  // phi(z) in slabs of Dg/4 over the whole cross-section (minus nothing: the rod volume is
  // tiny and the same for every bed), exact slab volumes.
  const double dz = 0.25 * Dg;
  const int nbins = static_cast<int>(std::ceil(zmax / dz));
  std::vector<double> prof(nbins, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    const int lo = std::max(0, static_cast<int>(std::floor((p.x[i].z - p.radius[i]) / dz)));
    const int hi = std::min(nbins - 1, static_cast<int>(std::floor((p.x[i].z + p.radius[i]) / dz)));
    for (int b = lo; b <= hi; ++b) prof[b] += sphere_slab_volume(p.x[i].z, p.radius[i], b * dz, (b + 1) * dz);
  }
  const double area = std::numbers::pi * (Rc * Rc - 0.25 * D * D);
  for (double& x : prof) x /= area * dz;
  // Bulk value from the middle of the bed; the surface is where phi(z) falls to half of it.
  const int b1 = nbins / 4, b2 = std::max(b1 + 1, nbins / 2);
  double bulk = 0.0;
  for (int b = b1; b < b2; ++b) bulk += prof[b];
  bulk /= (b2 - b1);
  double hs = zmax;
  for (int b = nbins - 1; b > 0; --b) {
    if (prof[b] >= 0.5 * bulk) {
      const double lo = prof[b], hi = b + 1 < nbins ? prof[b + 1] : 0.0;
      const double frac = (lo - 0.5 * bulk) / std::max(lo - hi, 1e-300);
      hs = (b + 0.5 + std::clamp(frac, 0.0, 1.0)) * dz;
      break;
    }
  }
  out.surface_height = hs;
  out.phi_global = solid / (std::numbers::pi * Rc * Rc * hs);
  // A narrow container leaves no core at 3 Dg from every boundary: shrink the margin so the
  // core keeps at least 40 % of the gap between rod and wall.
  margin = std::min(margin * Dg, 0.3 * (Rc - 0.5 * D)) / Dg;
  out.margin = margin * Dg;
  out.core_r1 = 0.5 * D + margin * Dg;
  out.core_r2 = Rc - margin * Dg;
  out.core_z1 = margin * Dg;
  out.core_z2 = hs - margin * Dg;
  if (out.core_r2 > out.core_r1 && out.core_z2 > out.core_z1)
    out.phi_core = region_packing_fraction(p, out.core_r1, out.core_r2, out.core_z1, out.core_z2);
  return out;
}

}  // namespace rodpull::measure

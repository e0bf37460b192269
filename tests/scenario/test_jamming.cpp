// Stress in prepared beds (physics.md §5 T7, T8; paper §3.3): the force-virial identity of a static
// bed with a rod, N_jam of a rod at rest against the hydrostatic N_hydro, and a static column's
// pressure against (1 + 2K)/3 rho g z and Janssen's saturation length Rc / (2 mu_w K).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <fmt/core.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "rodpull/measure/packing.hpp"
#include "rodpull/measure/pressure_field.hpp"
#include "rodpull/measure/stress.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::scenario {
namespace {

Scenario bed_scenario(const std::vector<std::string>& keys) { return resolve(parse("", "test", keys), "test"); }

/// Per-grain cylindrical stress components averaged in depth bins.
struct DepthStress {
  std::vector<double> z, szz, srr, stt, p, count;
};

DepthStress depth_stress(const Simulation& sim, double surface, double bin, std::size_t nbins) {
  const auto& p = sim.particles();
  const auto s = measure::particle_stress(sim);
  DepthStress d;
  d.z.resize(nbins), d.szz.resize(nbins), d.srr.resize(nbins), d.stt.resize(nbins), d.p.resize(nbins),
      d.count.resize(nbins);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    const double depth = surface - p.x[i].z;
    if (depth < 0) continue;
    const auto k = static_cast<std::size_t>(depth / bin);
    if (k >= nbins) continue;
    const double rho = std::hypot(p.x[i].x, p.x[i].y);
    if (rho == 0) continue;
    const double er[3] = {p.x[i].x / rho, p.x[i].y / rho, 0}, et[3] = {-p.x[i].y / rho, p.x[i].x / rho, 0};
    double rr = 0, tt = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        rr += er[a] * s[i](a, b) * er[b];
        tt += et[a] * s[i](a, b) * et[b];
      }
    // Tension-positive tensor: compressive stresses are reported positive here.
    d.szz[k] += -s[i](2, 2), d.srr[k] += -rr, d.stt[k] += -tt, d.p[k] += s[i].pressure(), d.count[k] += 1;
  }
  for (std::size_t k = 0; k < nbins; ++k) {
    d.z[k] = (k + 0.5) * bin;
    if (d.count[k] > 0) d.szz[k] /= d.count[k], d.srr[k] /= d.count[k], d.stt[k] /= d.count[k], d.p[k] /= d.count[k];
  }
  return d;
}

/// Janssen's sigma_zz(z) = rho g (1 - exp(-kappa z)) / kappa with kappa = 1/Lambda, fitted for
/// kappa (GSL trust region); kappa near 0 (no wall support) is well conditioned, Lambda is not.
struct JanssenData {
  const std::vector<double>* z;
  const std::vector<double>* szz;
  double rho_g;
};

double janssen(double kappa, double z, double rho_g) {
  return std::fabs(kappa * z) < 1e-8 ? rho_g * z : rho_g * (1.0 - std::exp(-kappa * z)) / kappa;
}

int janssen_residual(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto* d = static_cast<const JanssenData*>(data);
  const double kappa = gsl_vector_get(x, 0);
  for (std::size_t k = 0; k < d->z->size(); ++k)
    gsl_vector_set(f, k, (janssen(kappa, (*d->z)[k], d->rho_g) - (*d->szz)[k]) / (d->rho_g * (*d->z)[k]));
  return GSL_SUCCESS;
}

double fit_janssen_kappa(const std::vector<double>& z, const std::vector<double>& szz, double rho_g) {
  JanssenData data{&z, &szz, rho_g};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = janssen_residual;
  fdf.df = nullptr;  // finite differences
  fdf.fvv = nullptr;
  fdf.n = z.size();
  fdf.p = 1;
  fdf.params = &data;
  const gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, z.size(), 1);
  gsl_vector* x0 = gsl_vector_alloc(1);
  gsl_vector_set(x0, 0, 10.0);  // Lambda = 0.1 m to start
  gsl_multifit_nlinear_init(x0, &fdf, w);
  int info = 0;
  gsl_multifit_nlinear_driver(200, 1e-10, 1e-10, 1e-10, nullptr, nullptr, &info, w);
  const double kappa = gsl_vector_get(w->x, 0);
  gsl_vector_free(x0);
  gsl_multifit_nlinear_free(w);
  return kappa;
}

// Spec T7 (Janssen) and the hydrostatic slope (physics.md §2.2, §5): a static column. The depth bins of
// 2 mm hold ~60 grains each; the top bin (surface roughness) and the bottom bins (floor
// layering, within 2 Dg of the floor) are left out.
TEST(StaticBed, ColumnPressureIsHydrostaticAndWallSupportFollowsJanssen) {
  // A column: the rod only 0.5 mm into the bed, so it carries almost nothing.
  const Scenario s =
      bed_scenario({"container.diameter_m=0.012", "container.fill_height_m=0.024", "rod.depth_m=0.0005",
                    "rod.above_m=0.002", "preparation.relax_block_steps=5000", "preparation.final_steps=5000"});
  PreparationReport rep;
  const Simulation sim = prepare_bed(s, &rep);
  ASSERT_TRUE(rep.settled);
  const auto pf =
      measure::packing_fractions(sim.particles(), s.container_radius, s.rod.effective_diameter(), s.grain_diameter);
  const double rho_g = s.density * s.gravity;
  const DepthStress d = depth_stress(sim, pf.surface_height, 2e-3, 12);
  std::vector<double> z, szz;
  double sum_rr = 0, sum_zz = 0;
  for (std::size_t k = 1; k + 2 < d.z.size(); ++k) {
    ASSERT_GT(d.count[k], 30);
    z.push_back(d.z[k]);
    szz.push_back(d.szz[k]);
    sum_rr += d.srr[k];
    sum_zz += d.szz[k];
  }
  const double K = sum_rr / sum_zz;  // sigma_rr / sigma_zz, measured in this bed
  // <P_i> / (rho g z) -> (1 + 2K)/3 where the walls carry little: per-grain stresses with solid
  // volumes are the continuum stress / phi, so phi cancels (physics.md §2.2). Tolerance 15 %: the bins'
  // scatter (~8 %, 60 grains), sigma_thetatheta differing from sigma_rr by ~10 % in this narrow
  // column, and the wall support (below).
  double ratio = 0;
  for (std::size_t k = 1; k + 2 < d.z.size(); ++k) ratio += d.p[k] / (rho_g * d.z[k]);
  ratio /= static_cast<double>(z.size());
  EXPECT_NEAR(ratio, (1.0 + 2.0 * K) / 3.0, 0.15 * (1.0 + 2.0 * K) / 3.0) << "K = " << K;

  // Janssen: dsigma_zz/dz = rho g - (2 mu K / Rc) sigma_zz with the wall friction mu that is
  // actually mobilised. A poured bed mobilises only part of mu_w (Janssen assumes all of it), so
  // mu is measured here as the vertical over the normal force of the side wall on the grains.
  double wall_z = 0, wall_n = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const Vec3 f = sim.wall_force_side()[i];
    wall_z += f.z;
    wall_n += std::hypot(f.x, f.y);
  }
  const double mu_mob = wall_z / wall_n;
  const double mu_w = s.wall.mu;
  const double kappa_mob = 2.0 * mu_mob * K / s.container_radius;
  const double kappa_full = 2.0 * mu_w * K / s.container_radius;
  const double kappa_fit = fit_janssen_kappa(z, szz, rho_g);
  RecordProperty("K", std::to_string(K));
  RecordProperty("mu_mobilised", std::to_string(mu_mob));
  RecordProperty("Lambda_fit_m", std::to_string(1.0 / kappa_fit));
  RecordProperty("Lambda_mobilised_m", std::to_string(1.0 / kappa_mob));
  RecordProperty("Lambda_full_m", std::to_string(1.0 / kappa_full));
  fmt::print(
      "K {:.3f}, <P>/(rho g z) {:.3f} vs (1+2K)/3 {:.3f}; mu mobilised {:.3f} of mu_w {:.2f}; Lambda fit "
      "{:.3g} m, Rc/(2 mu K) {:.3g} m (mobilised), {:.3g} m (mu_w)\n",
      K, ratio, (1 + 2 * K) / 3, mu_mob, mu_w, 1 / kappa_fit, 1 / kappa_mob, 1 / kappa_full);
  EXPECT_LT(std::fabs(mu_mob), mu_w * 1.0001) << "Coulomb: at most mu_w";
  // The poured column mobilises almost none of mu_w, and which way the walls hold it depends on
  // the pouring: over seeds 1-5 and the default, the mobilised mu was -0.011 to 0.012 (a sign
  // test failed for three of the six beds), so the profile is that of a nearly hydrostatic
  // column (Lambda of 0.2 m to several metres, against Rc/(2 mu_w K) = 15 mm for a fully
  // mobilised wall). The fitted decay rate must match the mobilised wall friction, not the full
  // one: within 15 % of the full rate, which the six beds met with |kappa_fit - kappa_mob| of at
  // most 0.08 kappa_full.
  EXPECT_NEAR(kappa_fit, kappa_mob, 0.15 * kappa_full) << "Lambda fit " << 1 / kappa_fit;
}

// A rod in an unpulled bed (the scenario tier's small bed): the force-virial identity of the
// static bed (physics.md T8) and N_jam against N_hydro (physics.md §2.3).
TEST(StaticBed, RodAtRestVirialIdentityAndNJam) {
  const Scenario s =
      bed_scenario({"container.diameter_m=0.012", "container.fill_height_m=0.02", "rod.depth_m=0.008",
                    "rod.above_m=0.004", "preparation.relax_block_steps=5000", "preparation.final_steps=5000"});
  PreparationReport rep;
  const Simulation sim = prepare_bed(s, &rep);
  ASSERT_TRUE(rep.settled);
  const auto& p = sim.particles();

  // Spec T8: for grains at rest, sum_pairs (z_i - z_j) F_ij,z + sum_i z_i F^wall_i,z
  //   - sum_rod z_k F_k,z = g sum_i m_i z_i + sum_i z_i (m a_i)_z, and
  // sum_pairs (z_i - z_j) F_ij,z = -sum_i V_i sigma_i,zz for every split (pairs only).
  double weight_moment = 0, inertia = 0, wall = 0, rod = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) {
      rod += p.x[i].z * p.force[i].z;
      continue;
    }
    weight_moment += s.gravity * p.mass[i] * p.x[i].z;
    inertia += p.x[i].z * p.force[i].z;  // the total force m a: the residual motion
    wall += p.x[i].z * (sim.wall_force_side()[i].z + sim.wall_force_floor()[i].z);
  }
  for (measure::StressSplit split :
       {measure::StressSplit::contact_point, measure::StressSplit::radical_plane, measure::StressSplit::lammps}) {
    const auto sig = measure::particle_stress(sim, {split, false, false});
    double pair_virial = 0;
    for (std::size_t i = 0; i < p.size(); ++i) pair_virial -= measure::sphere_volume(p.radius[i]) * sig[i](2, 2);
    const double lhs = pair_virial + wall - rod;
    EXPECT_NEAR(lhs, weight_moment + inertia, 1e-9 * weight_moment) << measure::split_name(split);
    // Statics: the residual motion of the settled bed is far below the weight's moment.
    EXPECT_NEAR(lhs, weight_moment, 1e-3 * weight_moment) << measure::split_name(split);
  }

  // N_jam of the bed at rest, by the run's own machinery (default split, walls included).
  const auto pressure = measure::particle_pressure(sim);
  const double D = s.rod.effective_diameter();
  const measure::RodBins bins{s.fill_height, 1e-3, 8};
  const measure::RodProfile rp = measure::rod_profile(p, pressure, bins, D);
  const double n_direct = measure::rod_load(sim).normal_N;
  const auto pf = measure::packing_fractions(p, s.container_radius, D, s.grain_diameter);
  const double n_hydro = std::numbers::pi * s.density * pf.phi_global * s.gravity * s.depth * s.depth * D / 2;
  // Geometry of Eq. (3) on the rod (physics.md §2.3): a rod sphere of radius a with lever ~a carries
  // P = sum |f_n| / (4 pi a^2); 11 spheres per ring and a ring every 0.25 mm give
  // N_jam = D dz / (11 * 4 a^2) N_direct = 0.409 N_direct. The lever is a - delta/2 and the top
  // and bottom bins are partly filled: 3 %.
  const double a = 0.5 * s.rod.sphere_diameter;
  const double geometric = D * s.rod.ring_spacing / (s.rod.spheres_per_ring * 4 * a * a);
  EXPECT_NEAR(rp.n_jam / n_direct, geometric, 0.03 * geometric);
  // Against the hydrostatic form: N_hydro = int rho phi g h' pi D dh' assumes the rod feels the
  // vertical stress of the bed; N_jam = 0.41 N_direct, and N_direct = int K_rod rho phi g h' pi D
  // dh' / <cos> with K_rod the lateral stress ratio at the rod and <cos> the mean cosine between
  // the contact normals and the radial direction (grains sit in the grooves between rings), so
  // N_jam / N_hydro = 0.41 K_rod / <cos>. K is ~1 in these poured beds (column test), <cos> ~ 0.5
  // ... 0.9, and pouring around the rod locks in extra lateral stress (N_direct / N_hydro is 2.5
  // in this bed): accept 0.41 * [0.5, 5] = [0.2, 2].
  RecordProperty("N_jam_over_N_hydro", std::to_string(rp.n_jam / n_hydro));
  RecordProperty("N_direct_over_N_hydro", std::to_string(n_direct / n_hydro));
  fmt::print(
      "N_jam {:.4g} N, N_direct {:.4g} N, N_hydro {:.4g} N: N_jam/N_hydro {:.3f}, N_jam/N_direct {:.3f} "
      "(geometry {:.3f})\n",
      rp.n_jam, n_direct, n_hydro, rp.n_jam / n_hydro, rp.n_jam / n_direct, geometric);
  EXPECT_GT(rp.n_jam / n_hydro, 0.2);
  EXPECT_LT(rp.n_jam / n_hydro, 2.0);
}

}  // namespace
}  // namespace rodpull::scenario

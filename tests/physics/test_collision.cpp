// Spec §5 T2 (elastic collision), T3 (viscoelastic restitution against the independent table
// of physics.md §8 and the Brilliantov series) and the dynamic half of T11 (time-step convergence),
// for grain-grain, grain-floor, grain-cylinder and grain-rod-sphere contacts.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "rodpull_test/collision.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

enum class Partner { grain, floor, cylinder, rod_kinematic, rod_own_mass };

constexpr double kCylinderRadius = 25.5e-3;
constexpr double kRodSphereRadius = 0.125e-3;

CollisionResult collide(double diameter, Partner partner, double v, double dt, double gamma_scale = 1.0) {
  SimulationConfig cfg = bare_config(dt);
  cfg.contact.gamma_n *= gamma_scale;
  cfg.contact.gamma_t *= gamma_scale;
  cfg.container.wall = cfg.contact;
  const double R = 0.5 * diameter;
  const double gap = 0.5 * v * dt;
  ParticleStore p;
  std::function<double(const Simulation&)> overlap, speed;
  auto by_id = [](const Simulation& s, ParticleId id) -> std::size_t {
    for (std::size_t i = 0; i < s.particles().size(); ++i)
      if (s.particles().id[i] == id) return i;
    return 0;
  };
  switch (partner) {
    case Partner::grain:
    case Partner::rod_kinematic:
    case Partner::rod_own_mass: {
      const double r1 = partner == Partner::grain ? R : kRodSphereRadius;
      const bool kin = partner == Partner::rod_kinematic;
      const Species s1 = partner == Partner::grain ? Species::grain : Species::rod;
      p.add(0, Species::grain, R, paper::density_kg_m3, {-(R + r1 + gap), 0.0, 0.0});
      p.add(1, s1, r1, paper::density_kg_m3, {0.0, 0.0, 0.0}, kin);
      p.v[0] = {v, 0.0, 0.0};
      overlap = [=](const Simulation& s) {
        const auto& x = s.particles().x;
        return R + r1 - std::fabs(x[by_id(s, 1)].x - x[by_id(s, 0)].x);
      };
      speed = [=](const Simulation& s) {
        const auto& vv = s.particles().v;
        return vv[by_id(s, 0)].x - vv[by_id(s, 1)].x;
      };
      break;
    }
    case Partner::floor:
      cfg.container.has_floor = true;
      p.add(0, Species::grain, R, paper::density_kg_m3, {0.0, 0.0, R + gap});
      p.v[0] = {0.0, 0.0, -v};
      overlap = [=](const Simulation& s) { return R - s.particles().x[0].z; };
      speed = [](const Simulation& s) { return -s.particles().v[0].z; };
      break;
    case Partner::cylinder:
      cfg.container.radius = kCylinderRadius;
      p.add(0, Species::grain, R, paper::density_kg_m3, {kCylinderRadius - R - gap, 0.0, 0.0});
      p.v[0] = {v, 0.0, 0.0};
      overlap = [=](const Simulation& s) { return s.particles().x[0].x + R - kCylinderRadius; };
      speed = [](const Simulation& s) { return s.particles().v[0].x; };
      break;
  }
  Simulation sim(cfg, std::move(p));
  return measure_collision(sim, v, overlap, speed);
}

struct ReferenceRow {
  std::string name;
  double r_eff, m_eff, v, e, tc, max_overlap;
};

std::vector<ReferenceRow> read_reference() {
  std::ifstream in(std::string(RODPULL_SHARED_DIR) + "/spec/restitution_reference.csv");
  std::vector<ReferenceRow> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    ReferenceRow r;
    std::string f;
    std::getline(ss, r.name, ',');
    for (double* dst : {&r.r_eff, &r.m_eff, &r.v, &r.e, &r.tc, &r.max_overlap}) {
      std::getline(ss, f, ',');
      *dst = std::stod(f);
    }
    rows.push_back(r);
  }
  return rows;
}

Partner partner_of(const std::string& name) {
  if (name.rfind("grain-grain", 0) == 0) return Partner::grain;
  if (name.rfind("grain-floor", 0) == 0) return Partner::floor;
  if (name.rfind("grain-cylinder", 0) == 0) return Partner::cylinder;
  if (name.find("kinematic") != std::string::npos) return Partner::rod_kinematic;
  return Partner::rod_own_mass;
}

double diameter_of(const std::string& name) {
  const auto at = name.find("D=");
  return std::stod(name.substr(at + 2)) * 1e-3;
}

TEST(Restitution, MatchesIndependentReferenceTable) {
  const auto rows = read_reference();
  ASSERT_GE(rows.size(), 40u);
  double worst_e = 0.0, worst_tc = 0.0, worst_dmax = 0.0;
  std::string worst_e_row;
  for (const ReferenceRow& row : rows) {
    const Partner partner = partner_of(row.name);
    // Own-mass rod contacts last ~20 paper steps: test them at a tenth of the step (physics.md §8).
    // The damping force sees half-step velocities (LAMMPS's scheme, physics.md §1.9), which makes
    // the restitution error first order in dt; for the nearly plastic wall impacts (e < 0.1)
    // that is ~2% at the paper's step, so those are tested at a quarter of it.
    double dt = paper::time_step();
    if (partner == Partner::rod_own_mass)
      dt *= 0.1;
    else if (row.e < 0.1)
      dt *= 0.25;
    const CollisionResult c = collide(diameter_of(row.name), partner, row.v, dt);
    SCOPED_TRACE(row.name + " v=" + label(row.v));
    EXPECT_NEAR(c.restitution, row.e, 0.01 * row.e);
    EXPECT_NEAR(c.contact_time, row.tc, 0.01 * row.tc);
    EXPECT_NEAR(c.max_overlap, row.max_overlap, 0.01 * row.max_overlap);
    if (std::fabs(c.restitution / row.e - 1.0) > worst_e) {
      worst_e = std::fabs(c.restitution / row.e - 1.0);
      worst_e_row = row.name + " v=" + label(row.v);
    }
    worst_tc = std::max(worst_tc, std::fabs(c.contact_time / row.tc - 1.0));
    worst_dmax = std::max(worst_dmax, std::fabs(c.max_overlap / row.max_overlap - 1.0));
  }
  measured_bound("T3 " + std::to_string(rows.size()) + " reference rows, worst |e/e_ref - 1| (" + worst_e_row + ")",
                 worst_e, 0.01);
  measured_bound("T3 worst |t_c/t_c,ref - 1|", worst_tc, 0.01);
  measured_bound("T3 worst |delta_max/delta_max,ref - 1|", worst_dmax, 0.01);
}

TEST(Restitution, PaperQuotedPair) {
  // 1.6 mm grain pair at 0.099 m/s with Table 1: e = 0.599 (physics.md §1.11).
  const CollisionResult c = collide(1.6e-3, Partner::grain, 0.099, paper::time_step());
  EXPECT_NEAR(c.restitution, 0.599, 0.006);
  measured("T3 restitution, 1.6 mm pair at 0.099 m/s", c.restitution, 0.599);
}

TEST(ElasticCollision, RestitutionOneAndHertzContactTime) {
  for (double v : {0.01, 0.099, 1.0}) {
    const double D = 1.0e-3, R = 0.5 * D;
    const CollisionResult c = collide(D, Partner::grain, v, paper::time_step(), 0.0);
    const double m_eff = 0.5 * sphere_mass(R);
    const double r_eff = 0.5 * R;
    const double kn = paper::k_n();
    const double dmax = std::pow(5.0 * m_eff * v * v / (4.0 * kn * std::sqrt(r_eff)), 0.4);
    const double tc = 2.94328 * dmax / v;
    SCOPED_TRACE("v=" + label(v));
    const std::string at = " (gamma 0, v=" + label(v) + " m/s)";
    measured("T2 restitution" + at, c.restitution, 1.0);
    measured("T2 contact time" + at, c.contact_time, tc, "s");
    measured("T2 max overlap" + at, c.max_overlap, dmax, "m");
    EXPECT_NEAR(c.restitution, 1.0, 1e-4);
    EXPECT_NEAR(c.contact_time, tc, 0.01 * tc);
    EXPECT_NEAR(c.max_overlap, dmax, 0.005 * dmax);
    if (v == 0.099) {
      EXPECT_NEAR(c.contact_time, 7.571e-5, 0.01 * 7.571e-5);
    }
  }
}

TEST(ElasticCollision, RestitutionErrorIsSecondOrderInDt) {
  const double D = 1.0e-3, v = 0.3;
  const double e1 = collide(D, Partner::grain, v, 4.0 * paper::time_step(), 0.0).restitution;
  const double e2 = collide(D, Partner::grain, v, 2.0 * paper::time_step(), 0.0).restitution;
  const double err1 = std::fabs(e1 - 1.0), err2 = std::fabs(e2 - 1.0);
  // Halving dt at least halves the error (O(dt^2) expected; a first-order scheme would fail).
  EXPECT_LT(err2, 0.5 * err1 + 1e-12);
  measured_bound("T11 elastic |e-1| at 2 dt over |e-1| at 4 dt", err2 / err1, 0.5);
}

TEST(Restitution, StronglyDampedImpactConvergesToTheReferenceLinearlyInDt) {
  // 2.4 mm grain on the floor at 1 m/s, e = 0.02559 in the reference table.
  const double ref = 0.02559;
  double prev_err = 0.0;
  for (double f : {1.0, 0.5, 0.25}) {
    const double e = collide(2.4e-3, Partner::floor, 1.0, f * paper::time_step()).restitution;
    const double err = std::fabs(e - ref);
    if (f < 1.0) {
      EXPECT_LT(err, 0.6 * prev_err);
      EXPECT_GT(err, 0.35 * prev_err);  // first order: the error halves with dt
    }
    measured("T3/T11 strongly damped floor impact e at dt x " + label(f), e, ref);
    prev_err = err;
  }
  EXPECT_LT(prev_err, 0.006 * ref);
}

TEST(Restitution, BrilliantovSeriesAtSmallDissipation) {
  const double C1 = 1.15344, C2 = 0.79826;
  const double D = 1.0e-3, R = 0.5 * D, v = 0.099;
  for (double scale : {0.005, 0.01, 0.02}) {
    const double m_eff = 0.5 * sphere_mass(R), r_eff = 0.5 * R;
    const double A = m_eff * paper::gamma() * scale / paper::k_n();
    const double alpha = paper::k_n() * std::sqrt(r_eff) / m_eff;
    const double eps = A * std::pow(alpha, 0.4) * std::pow(v, 0.2);
    ASSERT_LT(eps, 0.05);
    const double series = 1.0 - C1 * eps + C2 * eps * eps;
    const CollisionResult c = collide(D, Partner::grain, v, paper::time_step(), scale);
    EXPECT_NEAR(c.restitution, series, 2.0 * std::pow(eps, 3) + 2e-5) << "eps=" << eps;
    measured("T3 restitution vs Brilliantov series, eps=" + label(eps), c.restitution, series);
  }
}

TEST(TimeStepConvergence, HalvingDtChangesRestitutionBelowOnePermille) {
  for (Partner partner : {Partner::grain, Partner::floor, Partner::rod_kinematic}) {
    const double e1 = collide(1.6e-3, partner, 0.099, paper::time_step()).restitution;
    const double e2 = collide(1.6e-3, partner, 0.099, 0.5 * paper::time_step()).restitution;
    EXPECT_LT(std::fabs(e1 - e2), 1e-3 * e2);
    measured_bound("T11 |e(dt) - e(dt/2)|/e, partner " + std::to_string(static_cast<int>(partner)),
                   std::fabs(e1 - e2) / e2, 1e-3);
  }
}

}  // namespace
}  // namespace rodpull::test

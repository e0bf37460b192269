#include "rodpull/scenario/packing_control.hpp"

#include <algorithm>
#include <cmath>

namespace rodpull::scenario {

MuPrepSearch find_mu_prep(double target, double tolerance, const std::vector<PhiPoint>& known,
                          const std::function<double(double)>& phi_of, int max_beds) {
  MuPrepSearch out;
  std::vector<PhiPoint> pts = known;
  auto lookup = [&](double mu) {
    for (const PhiPoint& p : pts)
      if (p.mu_prep == mu) return p.phi_core;
    const double phi = phi_of(mu);
    pts.push_back({mu, phi});
    out.evaluated.push_back({mu, phi});
    return phi;
  };
  auto best_of = [&] {
    const PhiPoint* best = nullptr;
    for (const PhiPoint& p : pts)
      if (best == nullptr || std::fabs(p.phi_core - target) < std::fabs(best->phi_core - target)) best = &p;
    out.mu_prep = best->mu_prep;
    out.phi_core = best->phi_core;
    out.reached = std::fabs(best->phi_core - target) <= tolerance;
  };
  out.phi_densest = lookup(kMuPrepMin);
  out.phi_loosest = lookup(kMuPrepMax);
  // Outside what the protocol reaches here: the caller reports the range.
  if (target > out.phi_densest + tolerance || target < out.phi_loosest - tolerance) {
    best_of();
    return out;
  }
  // Bracket [a, b] in s = log(mu): phi(a) >= target >= phi(b), tightened by every known bed
  // that keeps the bracket (the curve is not smooth at small scales, so a bed may not).
  double a = std::log(kMuPrepMin), b = std::log(kMuPrepMax);
  double fa = out.phi_densest - target, fb = out.phi_loosest - target;
  for (const PhiPoint& p : pts) {
    const double s = std::log(p.mu_prep), f = p.phi_core - target;
    if (s > a && s < b) {
      if (f >= 0.0) a = s, fa = f;
      else b = s, fb = f;
    }
  }
  best_of();
  int beds = static_cast<int>(out.evaluated.size());
  bool falsi = true;
  std::vector<std::pair<double, double>> brackets{{a, b}};
  int probes = 0;
  while (!out.reached && beds < max_beds) {
    double s;
    if (b - a > 5e-3) {
      // Regula falsi while it shrinks the bracket well, bisection otherwise.
      s = 0.5 * (a + b);
      if (falsi && fa - fb > 0.0) s = std::clamp(a + fa / (fa - fb) * (b - a), a + 0.1 * (b - a), b - 0.1 * (b - a));
    } else {
      // The bracket closed on a jump: a small bed's phi_core scatters by a few 1e-3 from bed to
      // bed, so the curve is a trend plus noise. Probe the bracket of a few steps back at
      // well-spread points (golden-ratio sequence) until one bed is within the tolerance.
      const auto& [wa, wb] = brackets[brackets.size() > 4 ? brackets.size() - 4 : 0];
      const double u = std::fmod(0.5 + 0.6180339887498949 * ++probes, 1.0);
      s = wa + u * (wb - wa);
    }
    const double width = b - a;
    const double f = lookup(std::exp(s)) - target;
    ++beds;
    if (b - a > 5e-3 && s > a && s < b) {
      if (f >= 0.0) a = s, fa = f;
      else b = s, fb = f;
      falsi = (b - a) < 0.6 * width;
      brackets.push_back({a, b});
    }
    best_of();
  }
  return out;
}

Scenario calibration_scenario(const Scenario& s, double mu_prep) {
  Values v = s.values;
  const double dg = s.grain_diameter;
  const std::string origin = "calibration bed";
  v.set("container.diameter_m", std::min(2.0 * s.container_radius, 7.5 * dg), origin);
  v.set("container.fill_height_m", std::min(s.fill_height, 12.5 * dg), origin);
  v.set("rod.depth_m", std::min(s.depth, 5.0 * dg), origin);
  v.set("preparation.mu_prep", mu_prep, origin);
  v.set("preparation.target_phi_core", 0.0, origin);
  return resolve(v, s.source + " (calibration bed)");
}

std::string calibration_identity(const Scenario& s) {
  // Only what shapes the bed: the withdrawal, the output and the thread count do not.
  const Scenario c = calibration_scenario(s, 0.0);
  std::string id;
  for (const auto& [path, value] : c.values.all()) {
    const std::string section = path.substr(0, path.find('.'));
    if (section == "withdrawal" || section == "output" || path == "simulation.threads" ||
        path == "preparation.mu_prep" || path == "preparation.target_phi_core")
      continue;
    id += path + "=" + render_value(value) + "\n";
  }
  return id;
}

}  // namespace rodpull::scenario

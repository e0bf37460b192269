#include "rodpull/scenario/packing_control.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string_view>
#include <utility>
#include <vector>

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
      if (f >= 0.0)
        a = s, fa = f;
      else
        b = s, fb = f;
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
      if (f >= 0.0)
        a = s, fa = f;
      else
        b = s, fb = f;
      falsi = (b - a) < 0.6 * width;
      brackets.push_back({a, b});
    }
    best_of();
  }
  return out;
}

TapSearch find_taps(double target, double tolerance, const std::vector<TapPoint>& known,
                    const std::function<double(std::uint64_t)>& phi_of, std::uint64_t max_taps) {
  TapSearch out;
  bool have_best = false;
  for (std::uint64_t n = 0; n <= max_taps; ++n) {
    double phi = 0.0;
    bool cached = false;
    for (const TapPoint& p : known)
      if (p.taps == n) phi = p.phi_core, cached = true;
    if (!cached) {
      phi = phi_of(n);
      out.evaluated.push_back({n, phi});
    }
    if (n == 0) out.phi_untapped = phi;
    out.phi_densest = n == 0 ? phi : std::max(out.phi_densest, phi);
    if (!have_best || std::fabs(phi - target) < std::fabs(out.phi_core - target)) {
      out.taps = n;
      out.phi_core = phi;
      have_best = true;
    }
    // phi_core rises tap by tap, so the first bed within the tolerance tends to lie at its near
    // edge: go on while the next tap brings the bed closer, then stop (each tap costs a flight
    // and a landing of the whole bed).
    const bool inside = std::fabs(phi - target) <= tolerance;
    // Taps only compact: an untapped bed already too dense is a target for the friction.
    if (n == 0 && phi > target + tolerance) return out;
    if (out.reached && (!inside || out.taps != n)) return out;
    out.reached = out.reached || inside;
  }
  return out;
}

PackingKnob knob_for_target(double target) {
  return target > kTargetPhiFrictionMax ? PackingKnob::taps : PackingKnob::friction;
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

Scenario tap_calibration_scenario(const Scenario& s, std::uint64_t taps) {
  Values v = calibration_scenario(s, kMuPrepMin).values;
  // Wider than the friction bed: taps order the grains near a wall into layers, and in a 7.5 Dg
  // bed that layering reaches into the core (phi_core levels off at 0.63; 15 Dg: 0.64).
  v.set("container.diameter_m", std::min(2.0 * s.container_radius, kTapBedWidthDg * s.grain_diameter),
        "calibration bed");
  v.set("preparation.taps", static_cast<long long>(taps), "calibration bed");
  return resolve(v, s.source + " (calibration bed)");
}

namespace {

/// Every key of `c` that shapes its bed, as text, less those named.
std::string identity_text(const Scenario& c, std::initializer_list<const char*> skip) {
  std::string id;
  for (const auto& [path, value] : c.values.all()) {
    const std::string section = path.substr(0, path.find('.'));
    bool skipped = section == "withdrawal" || section == "output" || path == "simulation.threads" ||
                   path == "preparation.target_phi_core";
    for (const char* k : skip) skipped = skipped || path == k;
    // A key added after beds were cached, at its default (off), leaves their identity as it was.
    skipped = skipped || (path == "preparation.gas_velocity_over_umf" && c.values.real(path) == 0.0);
    if (!skipped) id += path + "=" + render_value(value) + "\n";
  }
  return id;
}

}  // namespace

std::string calibration_identity(const Scenario& s, PackingKnob knob) {
  // Only what shapes the bed: the withdrawal, the output and the thread count do not.
  const bool tapped = knob == PackingKnob::taps;
  const Scenario c = tapped ? tap_calibration_scenario(s, 0) : calibration_scenario(s, 0.0);
  const char* knob_key = tapped ? "preparation.taps" : "preparation.mu_prep";
  return (tapped ? "knob=preparation.taps\n" : "") + identity_text(c, {knob_key});
}

std::string bed_identity(const Scenario& s) {
  return "bed=scenario\n" + identity_text(s, {"preparation.mu_prep", "preparation.taps"});
}

std::string seed_sibling_identity(const std::string& bed_identity) {
  std::string out;
  std::size_t at = 0;
  while (at < bed_identity.size()) {
    const std::size_t end = std::min(bed_identity.find('\n', at), bed_identity.size());
    const std::string_view line(bed_identity.data() + at, end - at);
    if (!line.starts_with("simulation.seed=")) (out += line) += '\n';
    at = end + 1;
  }
  return out;
}

double curve_slope(const std::vector<std::pair<double, double>>& curve, double mu) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [m, phi] : curve) {
    if (m <= 0.0 || std::fabs(std::log(m / mu)) > std::log(3.0)) continue;
    const double x = std::log(m);
    n += 1, sx += x, sy += phi, sxx += x * x, sxy += x * phi;
  }
  const double det = n * sxx - sx * sx;
  if (n < 2 || det <= 1e-12) return kDefaultSlope;
  const double b = (n * sxy - sx * sy) / det;
  return b < -1e-4 ? b : kDefaultSlope;
}

MonotoneCurve::MonotoneCurve(const std::vector<std::pair<double, double>>& curve) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& [mu, phi] : curve)
    if (mu > 0.0) pts.emplace_back(std::log(mu), phi);
  std::sort(pts.begin(), pts.end());
  // Pool adjacent violators: blocks of (sum x, sum phi, count), merged while a block is denser
  // than the one before it.
  struct Block {
    double sx, sy, n;
  };
  std::vector<Block> blocks;
  for (const auto& [x, y] : pts) {
    blocks.push_back({x, y, 1.0});
    while (blocks.size() > 1) {
      const Block& b = blocks.back();
      const Block& a = blocks[blocks.size() - 2];
      if (b.sy / b.n <= a.sy / a.n) break;
      const Block merged{a.sx + b.sx, a.sy + b.sy, a.n + b.n};
      blocks.pop_back();
      blocks.back() = merged;
    }
  }
  for (const Block& b : blocks) knots_.emplace_back(b.sx / b.n, b.sy / b.n);
}

double MonotoneCurve::phi_at(double mu) const {
  const double x = std::log(mu);
  if (knots_.empty()) return 0.0;
  if (x <= knots_.front().first) return knots_.front().second;
  if (x >= knots_.back().first) return knots_.back().second;
  std::size_t k = 1;
  while (knots_[k].first < x) ++k;
  const auto& [x0, y0] = knots_[k - 1];
  const auto& [x1, y1] = knots_[k];
  return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
}

double MonotoneCurve::log_mu_at(double phi) const {
  const auto& [xf, yf] = knots_.front();
  const auto& [xl, yl] = knots_.back();
  if (phi >= yf) return xf + (phi - yf) / kDefaultSlope;
  if (phi <= yl) return xl + (phi - yl) / kDefaultSlope;
  std::size_t k = 1;
  while (knots_[k].second > phi) ++k;
  const auto& [x0, y0] = knots_[k - 1];
  const auto& [x1, y1] = knots_[k];
  return x0 + (x1 - x0) * (y0 - phi) / (y0 - y1);
}

double next_mu_prep(const std::vector<BedPoint>& beds, double target,
                    const std::vector<std::pair<double, double>>& curve) {
  std::vector<BedPoint> by_error = beds;
  std::sort(by_error.begin(), by_error.end(), [&](const BedPoint& a, const BedPoint& b) {
    return std::fabs(a.phi_core - target) < std::fabs(b.phi_core - target);
  });
  const BedPoint& best = by_error.front();
  double slope = curve_slope(curve, best.mu_prep);
  double x = std::log(best.mu_prep) + (target - best.phi_core) / slope;
  if (by_error.size() > 1) {
    const BedPoint& other = by_error[1];
    const double ds = std::log(other.mu_prep) - std::log(best.mu_prep);
    if (std::fabs(ds) > 1e-6) {
      const double secant = (other.phi_core - best.phi_core) / ds;
      if (secant < -1e-4) x = std::log(best.mu_prep) + (target - best.phi_core) / secant;
    }
  } else if (const MonotoneCurve shifted(curve); shifted.usable()) {
    // One bed whose offset from the calibration curve puts the target beyond the loosest
    // calibration bed: the curve's end moved by that offset, where the local slope (in a 7.5 Dg
    // bed a trend plus a few 1e-3 of noise) sends it in small steps. A larger bed is denser than
    // its calibration bed by a nearly constant amount (paper bed: +0.020 at mu_prep 0.18 and
    // +0.019 at 1); with the quasi-static relaxation given, target 0.59 went from 0.6080 at 0.18
    // to 0.5913 at 0.84 in one step, where the slope took three (0.264, 0.449, 0.617). Within
    // the curve's range the slope step stays: a curve of three points (the calibration's ends
    // and its answer) moved and interpolated over a factor 8 in mu_prep overshot (target 0.60:
    // 0.6154 at 0.125, then 0.5932 at 0.52).
    const double goal = target - (best.phi_core - shifted.phi_at(best.mu_prep));
    if (goal < shifted.loosest()) x = shifted.log_mu_at(goal);
  }
  double lo = std::log(kMuPrepMin), hi = std::log(kMuPrepMax);
  for (const BedPoint& b : beds) {
    const double xb = std::log(b.mu_prep);
    if (b.phi_core > target)
      lo = std::max(lo, xb);  // too dense: more friction
    else
      hi = std::min(hi, xb);
  }
  if (lo < hi) x = std::clamp(x, lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo));
  return std::exp(std::clamp(x, std::log(kMuPrepMin), std::log(kMuPrepMax)));
}

Scenario quasi_static_relaxation(const Scenario& s) {
  Values v = s.values;
  const std::string origin = "target search (quasi-static relaxation)";
  v.set("preparation.relax_block_steps", static_cast<long long>(kQuasiStaticBlockSteps), origin);
  v.set("preparation.max_relax_blocks",
        std::max<long long>(s.values.integer("preparation.max_relax_blocks"), kQuasiStaticMaxBlocks), origin);
  return resolve(v, s.source);
}

bool relaxes_quasi_statically(const Scenario& s) {
  return s.values.integer("preparation.relax_block_steps") <= static_cast<long long>(kQuasiStaticBlockSteps);
}

bool loosest_friction_too_dense(const std::vector<BedPoint>& beds, double target, double tolerance) {
  // The untapped bed of the largest friction, and the one below it.
  const BedPoint* top = nullptr;
  const BedPoint* below = nullptr;
  for (const BedPoint& b : beds) {
    if (b.taps != 0) continue;
    if (!top || b.mu_prep > top->mu_prep) {
      below = top;
      top = &b;
    } else if (b.mu_prep < top->mu_prep && (!below || b.mu_prep > below->mu_prep)) {
      below = &b;
    }
  }
  if (!top || !below || top->mu_prep < kMuPrepSaturated * (1 - 1e-9) || top->phi_core <= target + tolerance)
    return false;
  // What the rest of the range can still give: the secant of the two extended to kMuPrepMax
  // (a short way: at most a tenth of the friction). On the default bed phi_core still falls
  // there (0.5858 at 0.86, 0.5818 at 0.99); on the paper's bed it has stopped falling.
  const double secant = (top->phi_core - below->phi_core) / std::log(top->mu_prep / below->mu_prep);
  const double gain = std::max(0.0, -secant * std::log(kMuPrepMax / top->mu_prep));
  return top->phi_core - gain > target + tolerance;
}

}  // namespace rodpull::scenario

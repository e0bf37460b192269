// `rodpull law predict` and `rodpull law fit`: the constitutive law of paper §4 (Eqs. 6-8).
#include <cmath>
#include <memory>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/analysis/fit.hpp"
#include "rodpull/analysis/law.hpp"
#include "rodpull/analysis/table.hpp"
#include "rodpull/app/analysis_options.hpp"
#include "rodpull/app/commands.hpp"
#include "rodpull/app/law_fit_inputs.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/scenario/keys.hpp"

namespace rodpull::app {
namespace {

using namespace rodpull::analysis;

struct PredictOptions {
  double phi = 0, grain_diameter_m = 0, rod_diameter_m = 0, depth_m = 0;
  LawParameters law;
  Material material;
  bool json = false;
};

/// A length argument against its allowed range (InputError naming flag, value and range) and
/// its typical size (a warning when it looks like millimetres), as the scenario keys are checked.
void check_length(double v, const char* flag, double max_m, double typical_m) {
  const std::string hint = scenario::millimetre_hint(v, typical_m);
  if (!(v > 0.0) || !(v <= max_m))
    throw InputError(fmt::format("{} = {} m: out of range{}; allowed: (0, {}] m", flag, v, hint, max_m));
  if (!hint.empty()) log::warning(fmt::format("{} = {} m{}", flag, v, hint));
}

void run_predict(const PredictOptions& o) {
  // The ranges of the scenario's keys grains.diameter_m and rod.depth_m; the rod's diameter as
  // rod.ring_diameter_m. Typical sizes: the paper's (Dg 1.6 mm, D 1.125 mm, h 35 mm).
  check_length(o.grain_diameter_m, "--grain-diameter", 1.0, 1.6e-3);
  check_length(o.rod_diameter_m, "--rod-diameter", 1.0, 1.125e-3);
  check_length(o.depth_m, "--depth", 100.0, 35e-3);
  if (!(o.phi < o.law.phi_c))
    throw InputError(fmt::format("--phi = {} is out of range: Eq. (7) needs phi < phi_c = {}", o.phi, o.law.phi_c));
  const double n = law_jam_radius(o.phi, o.grain_diameter_m, o.rod_diameter_m, o.law);
  const double force = law_force(o.phi, o.grain_diameter_m, o.rod_diameter_m, o.depth_m, o.law, o.material);
  const double A = shell_pressure_scale(o.phi, o.depth_m, o.law.mu_star, o.material);
  if (o.json) {
    const nlohmann::json j = {{"force_N", force}, {"n", n}, {"jam_radius_m", n * o.grain_diameter_m}, {"A_Pa", A}};
    fmt::print("{}\n", j.dump(2));
    return;
  }
  fmt::print(
      "law predict (Eqs. 7-8): phi = {}, Dg = {} m, D = {} m, h = {} m, Dg/D = {:.4g}\n"
      "  n = {:.4g} (jammed radius n Dg = {:.4g} m)\n  <F> = {:.6g} N  (A = {:.6g} Pa)\n",
      o.phi, o.grain_diameter_m, o.rod_diameter_m, o.depth_m, o.grain_diameter_m / o.rod_diameter_m, n,
      n * o.grain_diameter_m, force, A);
}

void run_fit(const LawFitInputs& o, bool json) {
  const FittedTable f = fit_inputs(o);
  if (json) {
    fmt::print("{}\n", fit_json(f.fit, o.initial_depth).dump(2));
    return;
  }
  const auto& r = f.fit;
  fmt::print("law fit: {} points, {} size ratios, method {}, n from Eq. (6) with h = {} depth\n", r.points,
             r.size_ratios, r.method, o.initial_depth ? "initial" : "measured");
  auto line = [](const char* name, double v, double e, const char* note) {
    fmt::print("  {:<7} = {:.4g} ± {:.2g}{}\n", name, v, e, note);
  };
  line("alpha", r.law.alpha, r.stderr_.alpha, r.method == "alpha-fixed" ? " (fixed)" : "");
  line("n0", r.law.n0, r.stderr_.n0, "");
  line("phi_c", r.law.phi_c, r.stderr_.phi_c, "");
  line("beta", r.law.beta, r.stderr_.beta, "");
  fmt::print("  mu_star = {} (imposed)\n  rms of the ln n residuals = {:.3g} (dof {})\n", r.law.mu_star,
             r.rms_log_residual, r.dof);
}

}  // namespace

void register_law(CLI::App& app) {
  auto* law = app.add_subcommand("law", "The constitutive law (paper Eqs. 6-8): predict, fit");
  law->require_subcommand(1);

  auto p = std::make_shared<PredictOptions>();
  auto* predict = law->add_subcommand("predict", "Steady force and jammed radius from Eqs. 7-8");
  predict->add_option("--phi", p->phi, "Initial packing fraction phi")->required()->check(CLI::Range(0.0, 1.0));
  predict->add_option("--grain-diameter", p->grain_diameter_m, "Grain diameter Dg [m]")->required();
  predict->add_option("--rod-diameter", p->rod_diameter_m, "Rod diameter D [m]")->required();
  predict->add_option("--depth", p->depth_m, "Buried depth h [m]")->required();
  add_material_flags(predict, p->material);
  add_law_flags(predict, p->law, true);
  predict->add_flag("--json", p->json, "Print JSON: force_N, n, jam_radius_m, A_Pa");
  predict->callback([p] { run_predict(*p); });

  auto f = std::make_shared<LawFitInputs>();
  auto json = std::make_shared<bool>(false);
  auto* fit = law->add_subcommand("fit", "Fit alpha, n0, phi_c, beta of Eq. 7 with standard errors");
  add_fit_flags(fit, *f);
  fit->add_flag("--json", *json, "Print JSON: alpha, n0, phi_c, beta, mu_star, stderr{...}");
  fit->callback([f, json, fit] {
    f->alpha_given = fit->count("--alpha") > 0;
    run_fit(*f, *json);
  });
}

}  // namespace rodpull::app

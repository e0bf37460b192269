#pragma once
/// \file Flags shared by the analysis subcommands (steady, law, report): material and law
/// parameters with the paper's values as defaults (docs/analysis.md), and JSON helpers.
#include <string>

#include <fmt/core.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "rodpull/analysis/fit.hpp"
#include "rodpull/analysis/law.hpp"

namespace rodpull::app {

/// --density, --gravity [SI].
/// A check with the scenario keys' message: the value and the allowed range with its unit.
inline CLI::Validator in_range(double lo, double hi, const std::string& unit, bool lo_open = true) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        try {
          v = std::stod(text);
        } catch (...) {
          return "'" + text + "' is not a number";
        }
        const bool ok = (lo_open ? v > lo : v >= lo) && v <= hi;
        return ok ? std::string()
                  : fmt::format("{} out of range; allowed: {}{:g}, {:g}] {}", text, lo_open ? "(" : "[", lo, hi, unit);
      },
      "");
}

inline void add_material_flags(CLI::App* cmd, analysis::Material& m) {
  // The ranges of material.density_kg_m3 and material.gravity_m_s2.
  cmd->add_option("--density", m.density_kg_m3, "Grain material density rho [kg/m^3] (default 2500)")
      ->check(in_range(0, 1e5, "kg/m^3"));
  cmd->add_option("--gravity", m.gravity_m_s2, "Gravity g [m/s^2] (default 9.8)")->check(in_range(0, 100, "m/s^2"));
}

/// --mu-star, and with `all` also --n0, --phi-c, --alpha, --beta (Eqs. 7-8).
inline void add_law_flags(CLI::App* cmd, analysis::LawParameters& p, bool all) {
  cmd->add_option("--mu-star", p.mu_star, "Effective friction mu* = mu_jam kappa (default 0.1)")
      ->check(CLI::PositiveNumber);
  if (!all) return;
  cmd->add_option("--n0", p.n0, "Prefactor n0 of Eq. 7 (default 0.35)")->check(CLI::PositiveNumber);
  cmd->add_option("--phi-c", p.phi_c, "Critical packing fraction phi_c of Eq. 7 (default 0.62)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--alpha", p.alpha, "Size-ratio exponent alpha (default 0.56)");
  cmd->add_option("--beta", p.beta, "Critical exponent beta (default 1.3)");
}

/// The `law fit --json` object (interface.md keys plus the fit's diagnostics).
inline nlohmann::json fit_json(const analysis::FitResult& f, bool initial_depth) {
  nlohmann::json j;
  j["alpha"] = f.law.alpha;
  j["n0"] = f.law.n0;
  j["phi_c"] = f.law.phi_c;
  j["beta"] = f.law.beta;
  j["mu_star"] = f.law.mu_star;
  j["stderr"] = {
      {"alpha", f.stderr_.alpha}, {"n0", f.stderr_.n0}, {"phi_c", f.stderr_.phi_c}, {"beta", f.stderr_.beta}};
  j["method"] = f.method;
  j["points"] = f.points;
  j["size_ratios"] = f.size_ratios;
  j["dof"] = f.dof;
  j["rms_log_residual"] = f.rms_log_residual;
  j["depth_in_A"] = initial_depth ? "initial" : "measured";
  return j;
}

}  // namespace rodpull::app

#include "rodpull/app/law_fit_inputs.hpp"

#include "rodpull/app/analysis_options.hpp"

namespace rodpull::app {

void add_fit_flags(CLI::App* cmd, LawFitInputs& in) {
  cmd->add_option("inputs", in.inputs, "Experiment table(s) TABLE.csv and/or run directories")->required();
  cmd->add_flag("--joint", in.joint, "Fit alpha, n0, phi_c and beta together");
  cmd->add_flag("--h0", in.initial_depth, "Use the initial depth h0 in A = mu* pi rho phi g h (D7 variant)");
  add_material_flags(cmd, in.material);
  add_law_flags(cmd, in.initial, true);
  // --alpha fixes alpha; --n0, --phi-c, --beta only set the starting point.
  cmd->get_option("--alpha")->description("Fix alpha to this value (default: fitted)");
  cmd->get_option("--n0")->description("Starting n0 (default 0.35)");
  cmd->get_option("--phi-c")->description("Starting phi_c (default 0.62)");
  cmd->get_option("--beta")->description("Starting beta (default 1.3)");
  cmd->get_option("--joint")->excludes(cmd->get_option("--alpha"));
}

FittedTable fit_inputs(const LawFitInputs& in) {
  FittedTable out;
  const auto rows = analysis::read_experiment_inputs(in.inputs, in.material.density_kg_m3);
  out.rows = analysis::derive_rows(rows, in.initial.mu_star, in.material);
  std::vector<analysis::JamPoint> pts;
  for (const auto& d : out.rows)
    pts.push_back({d.row.phi, d.size_ratio, in.initial_depth ? d.n_h0 : d.n, d.row.source});
  analysis::FitOptions opt;
  opt.initial = in.initial;
  if (in.alpha_given) opt.alpha = in.initial.alpha;
  opt.joint = in.joint;
  out.fit = analysis::fit_law(pts, opt);
  return out;
}

}  // namespace rodpull::app

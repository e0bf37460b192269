#include "rodpull/run/results.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <span>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/analysis/stationarity.hpp"
#include "rodpull/analysis/steady.hpp"
#include "rodpull/io/fields_h5.hpp"
#include "rodpull/io/fields_vtk.hpp"
#include "rodpull/measure/packing.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

namespace {

/// The measurement set-up of the scenario's `measure.*` keys (physics.md §2.2-2.3).
measure::FieldSetup field_setup_of(const Scenario& s, double surface_z) {
  const scenario::Values& v = s.values;
  measure::FieldSetup f;
  f.stress.split = measure::split_from_name(v.text("measure.stress_split"));
  f.stress.include_walls = v.flag("measure.stress_walls");
  f.rod_diameter = s.rod.effective_diameter();
  f.radial_origin = v.text("measure.radial_origin");
  f.grid.surface_z = surface_z;
  f.grid.radial_origin = f.radial_origin == "axis" ? 0.0 : 0.5 * f.rod_diameter;
  f.grid.depth = measure::windows_up_to(surface_z, v.real("measure.depth_step_m"), v.real("measure.depth_window_m"));
  f.grid.radial = measure::windows_up_to(s.container_radius - f.grid.radial_origin, v.real("measure.radial_step_m"),
                                         v.real("measure.radial_window_m"));
  f.rod_bins.surface_z = surface_z;
  f.rod_bins.bin = v.real("measure.rod_bin_m");
  // Down to the rod's lowest point: the nominal depth plus the surface's offset from the fill height.
  const double buried = std::max(s.depth + (surface_z - s.fill_height), f.rod_bins.bin);
  f.rod_bins.count = static_cast<std::size_t>(std::ceil(buried / f.rod_bins.bin - 1e-9));
  return f;
}

/// The free surface of a bed: H_s of measure::packing_fractions (where phi(z) falls to half its
/// bulk value), or the fill height where that is not found [m].
double surface_of(const Scenario& s, const ParticleStore& bed) {
  const double hs =
      measure::packing_fractions(bed, s.container_radius, s.rod.effective_diameter(), s.grain_diameter).surface_height;
  return std::isfinite(hs) && hs > 0.0 ? hs : s.fill_height;
}

/// Mean of a timeseries column over rows [first, end).
double column_mean(const analysis::CsvTable& t, const std::string& name, std::size_t first) {
  const std::size_t c = t.require_column(name);
  double sum = 0.0;
  for (std::size_t k = first; k < t.rows.size(); ++k) sum += t.number(k, c);
  return t.rows.size() > first ? sum / static_cast<double>(t.rows.size() - first) : std::nan("");
}

/// Mean of a timeseries column over rows [first, end), NaN where the column is absent (a run
/// directory of an older rodpull).
double optional_column_mean(const analysis::CsvTable& t, const std::string& name, std::size_t first) {
  return t.column(name) >= 0 ? column_mean(t, name, first) : std::nan("");
}

/// A length for result.json: null where it is not a number.
json length_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The result.json keys of one jammed-radius reading (prefix "jam", "jam_static", "jam_excess"):
/// its status and the values that status allows as a headline (pressure_field.hpp, JamRadius).
/// r' is converted to the radius from the axis and to the law's n, the thickness of the annulus
/// outside the rod surface in grain diameters (Eqs. 5-6).
json jam_keys(const std::string& prefix, const measure::JamRadius& j, double radial_origin, double D, double Dg) {
  const bool headline = j.status_text == "measured";
  const double axis = j.mean + radial_origin;  // r' of the mean crossing, from the axis
  json out = {{prefix + "_radius_status", j.status_text},
              {prefix + "_depths_found", j.found},
              {prefix + "_depths_no_excess", j.no_excess},
              {prefix + "_depths_beyond", j.beyond},
              {prefix + "_radius_found_mean_m", length_or_null(j.mean)},
              {prefix + "_radius_spread_m", length_or_null(j.spread)},
              {prefix + "_radius_stderr_m", length_or_null(j.standard_error)},
              {prefix + "_radius_lower_bound_m",
               length_or_null(j.status_text == "lower_bound" ? j.lower_bound + radial_origin : std::nan(""))},
              {prefix + "_radius_axis_m", length_or_null(headline ? axis : std::nan(""))},
              {prefix + "_thickness_m", length_or_null(headline ? axis - 0.5 * D : std::nan(""))}};
  // The headline r' in the grid's own origin, as the paper's Fig. 7b reads the crossing.
  out[prefix + "_radius_m"] = length_or_null(headline ? j.mean : std::nan(""));
  out[prefix == "jam" ? "n_jam" : prefix + "_n"] = length_or_null(headline ? (axis - 0.5 * D) / Dg : std::nan(""));
  return out;
}

/// Mean of R over the used depths at the innermost radial window with data: the sign of the
/// ratio next to the rod (paper Fig. 7b: R_jam > 0 there).
double ratio_next_to_rod(std::span<const double> r, const measure::JamRadius& j, std::size_t nr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t kz = 0; kz < j.status.size(); ++kz) {
    if (j.status[kz] == measure::Crossing::excluded) continue;
    for (std::size_t kr = 0; kr < nr; ++kr)
      if (std::isfinite(r[kz * nr + kr])) {
        sum += r[kz * nr + kr];
        ++n;
        break;
      }
  }
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

/// N_jam, N_direct and their friction coefficients over the steady window and its drift test,
/// from timeseries.csv, and the fields (written to fields.h5) with the jammed radius (paper
/// §3.3-3.4) from `fields`: a native run's accumulator, or an imported LAMMPS run's (fed from its
/// per-contact dumps, io/lammps/contacts.hpp). Depths are from the bed's measured free surface
/// (fields.setup().grid.surface_z); h at the measurement is h0 - <dz> over the steady window (D7).
json jamming_results(const Scenario& s, const fs::path& dir, const analysis::ForceRecord& rec,
                     const analysis::SteadyForce& st, const measure::FieldAccumulator& fields) {
  const analysis::CsvTable ts = analysis::read_csv((dir / "timeseries.csv").string());
  const std::size_t first = st.first_index;
  const double n_jam = column_mean(ts, "N_jam_N", first);
  const double n_jam_cp = optional_column_mean(ts, "N_jam_contact_point_N", first);
  const double n_jam_lammps = optional_column_mean(ts, "N_jam_lammps_N", first);
  const double n_direct = column_mean(ts, "normal_force_N", first);
  const double surface_offset = fields.setup().grid.surface_z - s.fill_height;
  const double h0 = s.depth + surface_offset;  // from the measured surface to the rod's lowest point
  const double mean_dz = column_mean(ts, "rod_displacement_m", first);
  const double h_end = ts.number(ts.rows.size() - 1, ts.require_column("buried_depth_m")) + surface_offset;
  const std::span<const double> t_win(rec.time_s.data() + first, rec.time_s.size() - first);
  const std::span<const double> f_win(rec.force_N.data() + first, rec.force_N.size() - first);
  const analysis::DriftTest drift =
      analysis::drift_test(t_win, f_win, s.values.real("measure.drift_threshold"),
                           s.values.real("measure.drift_tolerance"), s.values.real("measure.drift_relative_limit"));
  auto ratio = [](double a, double b) { return b > 0 ? a / b : std::nan(""); };
  json out = {{"surface_offset_m", surface_offset},
              {"initial_depth_surface_m", h0},
              {"measured_depth_m", h0 - mean_dz},
              {"steady_mean_displacement_m", mean_dz},
              {"N_jam_N", n_jam},
              {"N_jam_contact_point_N", length_or_null(n_jam_cp)},
              {"N_jam_lammps_N", length_or_null(n_jam_lammps)},
              {"N_direct_N", n_direct},
              {"mu_jam", ratio(st.force_mean_N, n_jam)},
              {"mu_jam_contact_point", length_or_null(ratio(st.force_mean_N, n_jam_cp))},
              {"mu_jam_lammps", length_or_null(ratio(st.force_mean_N, n_jam_lammps))},
              {"mu_direct", ratio(st.force_mean_N, n_direct)},
              {"stress_split", s.values.text("measure.stress_split")},
              {"stress_walls", s.values.flag("measure.stress_walls")},
              {"jam_radius_origin", s.values.text("measure.radial_origin")},
              {"steady_drift_N_s", drift.slope_N_s},
              {"steady_drift_stderr_N_s", drift.slope_stderr_N_s},
              {"steady_drift_N", drift.drift_N},
              {"steady_drift_relative", drift.relative_drift},
              {"steady_relative_change", drift.relative_change},
              {"steady_relative_limit", drift.relative_limit},
              {"steady_drift_t", drift.t_statistic},
              {"steady_effective_samples", drift.effective_samples},
              {"steady_stationary", drift.stationary},
              {"steady_verdict", drift.verdict},
              {"steady_verdict_basis", drift.basis}};
  const measure::FieldSummary fs_ = fields.finish(st.steady_start_s, st.steady_end_s, h_end);
  io::write_fields((dir / "fields.h5").string(), fields, fs_, st.steady_start_s, st.steady_end_s);
  io::write_fields_vtk((dir / "fields.vtk").string(), fields, fs_);
  const double origin = fields.setup().grid.radial_origin, D = s.rod.effective_diameter(), Dg = s.grain_diameter;
  const std::size_t nr = fields.setup().grid.radial.count;
  out.update(jam_keys("jam", fs_.jam, origin, D, Dg));
  out.update(jam_keys("jam_static", fs_.jam_static, origin, D, Dg));
  out.update(jam_keys("jam_excess", fs_.jam_excess, origin, D, Dg));
  out.update({{"N_jam_static_N", fs_.n_jam_static},
              {"R_jam_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam, fs_.jam, nr))},
              {"R_jam_static_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam_static, fs_.jam, nr))},
              {"R_jam_excess_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam_excess, fs_.jam, nr))},
              {"fields_frames_averaged", fs_.frames_averaged}});
  return out;
}

/// The perturbations: the container's vibration and <F> over its whole periods inside the steady
/// window, and the gas's flow.
json perturbation_results(const Scenario& s, const analysis::ForceRecord& rec, const analysis::SteadyForce& st) {
  const Vibration& v = s.vibration;
  json out = {{"vibration_frequency_hz", s.vibration_frequency},
              {"vibration_gamma", s.vibration_gamma},
              {"vibration_amplitude_m", v.amplitude},
              {"vibration_direction", s.values.text("vibration.direction")},
              {"vibration_start_s", nullptr},
              {"vibration_end_s", nullptr},
              {"force_mean_whole_periods_N", nullptr},
              {"vibration_periods_averaged", 0},
              {"vibration_samples_per_period", nullptr}};
  out.update({{"gas_superficial_velocity_m_s", s.gas.superficial_velocity},
              {"gas_U_mf_m_s", s.gas_umf},
              {"gas_U_mf_ergun_m_s", s.gas_umf_ergun},
              {"gas_velocity_over_umf", s.gas.superficial_velocity / s.gas_umf},
              {"gas_drag_law", s.values.text("gas.drag_law")},
              {"gas_porosity", s.gas.porosity}});
  if (!v.enabled()) return out;
  // Times since the start of the withdrawal phase, as the timeseries'.
  const double start = static_cast<double>(v.first_step) * s.dt;
  const double end = static_cast<double>(std::min(v.end_step, s.withdrawal_steps)) * s.dt;
  out["vibration_start_s"] = start;
  out["vibration_end_s"] = end;
  out["vibration_samples_per_period"] =
      v.period / (static_cast<double>(s.values.integer("output.sample_every")) * s.dt);
  const double t0 = std::max(st.steady_start_s, start), t1 = std::min(st.steady_end_s, end);
  if (const auto pm = analysis::period_mean(rec, t0, t1, v.period)) {
    out["force_mean_whole_periods_N"] = pm->force_mean_N;
    out["vibration_periods_averaged"] = pm->periods;
  }
  return out;
}

}  // namespace

json run_results(const Scenario& s, const ParticleStore& before, const fs::path& dir,
                 const measure::FieldAccumulator& fields) {
  analysis::RecordColumns cols;
  cols.displacement = "rod_displacement_m";
  const analysis::ForceRecord rec = analysis::read_force_record((dir / "timeseries.csv").string(), cols);
  const double duration = rec.time_s.back() - rec.time_s.front();
  const double window = s.values.real("output.steady_window_fraction") * duration;
  const analysis::SteadyForce st = analysis::steady_force(rec, window);
  const double D = s.rod.effective_diameter();
  const auto pf = measure::packing_fractions(before, s.container_radius, D, s.grain_diameter);
  const double n_hydro = std::numbers::pi * s.density * pf.phi_global * s.gravity * s.depth * s.depth * D / 2.0;
  std::size_t grains = 0;
  for (std::size_t i = 0; i < before.size(); ++i) grains += before.kinematic[i] ? 0 : 1;
  json out = {{"n_grains", grains},
              {"grain_diameter_m", s.grain_diameter},
              {"rod_diameter_m", D},
              {"initial_depth_m", s.depth},
              {"container_diameter_m", 2.0 * s.container_radius},
              {"phi_global", pf.phi_global},
              {"phi_core", pf.phi_core},
              {"phi_core_margin_m", pf.margin},
              {"surface_height_m", pf.surface_height},
              {"pull_speed_m_s", s.pull_speed},
              {"withdrawal_mode", s.force_control ? "force" : "speed"},
              {"rod_mass_rule", s.values.text("rod.mass_rule")},
              {"inertial_number", s.pull_speed / std::sqrt(s.gravity * s.depth)},
              {"steady_start_s", st.steady_start_s},
              {"steady_end_s", st.steady_end_s},
              {"force_mean_N", st.force_mean_N},
              {"force_std_N", st.force_std_N},
              {"F_end_N", st.F_end_N},
              {"sigma_end_N", st.sigma_end_N},
              {"F_end_window_s", window},
              {"N_hydro_N", n_hydro},
              {"mu_hydro", n_hydro > 0 ? st.force_mean_N / n_hydro : 0.0},
              {"force_mean_rho_g_d3", st.force_mean_N / (s.density * s.gravity * 1e-9)}};
  out.update(jamming_results(s, dir, rec, st, fields));
  out.update(perturbation_results(s, rec, st));
  // N_hydro over the buried depth from the measured surface, as the fields' depths.
  const double h0 = out["initial_depth_surface_m"].get<double>();
  out["N_hydro_N"] = std::numbers::pi * s.density * pf.phi_global * s.gravity * h0 * h0 * D / 2.0;
  out["mu_hydro"] = st.force_mean_N / out["N_hydro_N"].get<double>();
  return out;
}

measure::FieldSetup field_setup(const Scenario& s, const ParticleStore& bed) {
  return field_setup_of(s, surface_of(s, bed));
}

}  // namespace rodpull::run

#include "rodpull/run/result_keys.hpp"

#include <array>
#include <sstream>

#include <fmt/core.h>

namespace rodpull::run {
namespace {

// To add a key: write it in results.cpp and add its row here; paste `rodpull columns --result`
// into docs/outputs.md.
const ResultKey kKeys[] = {
    {"n_grains", "–", R"md(grains in the bed)md"},
    {"grain_diameter_m, rod_diameter_m", "m", R"md(Dg and the rod's effective diameter D)md"},
    {"initial_depth_m", "m", R"md(h0)md"},
    {"container_diameter_m", "m", R"md(2 Rc)md"},
    {"phi_global, phi_core", "–", R"md(packing fractions of the prepared bed (physics.md §4.2))md"},
    {"phi_core_margin_m", "m", R"md(distance of the core region from each boundary)md"},
    {"surface_height_m", "m", R"md(free-surface height H_s where φ(z) falls to half its bulk value)md"},
    {"pull_speed_m_s", "m/s", R"md(pull speed (force mode: the largest speed))md"},
    {"withdrawal_mode", "–", R"md(`speed` or `force`)md"},
    {"rod_mass_rule", "–", R"md(`infinite` or `own_mass` (physics.md §1.6))md"},
    {"inertial_number", "–", R"md(v / sqrt(g h0))md"},
    {"steady_start_s, steady_end_s", "s", R"md(the steady window of the paper's rule (`docs/analysis.md`))md"},
    {"force_mean_N, force_std_N", "N", R"md(⟨F⟩ and its standard deviation over the steady window)md"},
    {"F_end_N, sigma_end_N", "N", R"md(mean and standard deviation over the last `F_end_window_s`)md"},
    {"F_end_window_s", "s", R"md(`output.steady_window_fraction` × withdrawal duration)md"},
    {"surface_offset_m", "m",
     R"md(H_s − the nominal fill height: how far the measured surface lies above (+) or below it)md"},
    {"initial_depth_surface_m", "m",
     R"md(h0 from the measured surface to the rod's lowest point: `initial_depth_m` + `surface_offset_m`)md"},
    {"steady_mean_displacement_m", "m", R"md(⟨δz⟩ over the steady window)md"},
    {"measured_depth_m", "m",
     R"md(h at the measurement (physics.md D7): `initial_depth_surface_m` − ⟨δz⟩; `law` and the tables use it)md"},
    {"N_hydro_N", "N", R"md(π ρ φ_global g h0² D / 2, h0 = `initial_depth_surface_m`)md"},
    {"mu_hydro", "–", R"md(⟨F⟩ / N_hydro)md"},
    {"force_mean_rho_g_d3", "–", R"md(⟨F⟩ / (ρ g d³), d = 1 mm)md"},
    {"N_jam_N", "N", R"md(mean of `N_jam_N` over the steady window)md"},
    {"N_direct_N", "N", R"md(mean of `normal_force_N` over the steady window)md"},
    {"mu_jam", "–", R"md(⟨F⟩ / N_jam)md"},
    {"N_jam_contact_point_N, N_jam_lammps_N", "N", R"md(N_jam by each lever arm, over the steady window)md"},
    {"mu_jam_contact_point, mu_jam_lammps", "–",
     R"md(⟨F⟩ / N_jam by each lever arm (the choice changes μ_jam ~4×: docs/validation.md))md"},
    {"mu_direct", "–", R"md(⟨F⟩ / N_direct (only this one is bounded by μc per contact))md"},
    {"N_jam_static_N", "N", R"md(N_jam of the bed before pulling (compare with `N_hydro_N`))md"},
    {"stress_split, stress_walls", "–",
     R"md(the stress convention used (`measure.stress_split`, `measure.stress_walls`))md"},
    {"jam_radius_status", "–",
     R"md(what the radius may be reported as: `measured` (crossings at ≥ 3 depths, none censored), `lower_bound` (some depths censored: R_jam > 0 out to the last window), `few_depths` (crossings at 1–2 depths only), `none` (no excess next to the rod anywhere))md"},
    {"jam_radius_m", "m",
     R"md(the headline: mean over depths of r′ where R_jam first crosses zero, in the grid's origin; `null` unless the status is `measured`)md"},
    {"jam_radius_axis_m", "m", R"md(the same radius measured from the rod axis (`null` unless `measured`))md"},
    {"jam_thickness_m", "m", R"md(the annulus outside the rod surface: `jam_radius_axis_m` − D/2)md"},
    {"n_jam", "–", R"md(**the law's n** (Eqs. 5–6): `jam_thickness_m` / Dg (`null` unless `measured`))md"},
    {"jam_radius_found_mean_m", "m",
     R"md(mean over the depths with a crossing, whatever the status (biased low when depths are censored))md"},
    {"jam_radius_spread_m, jam_radius_stderr_m", "m",
     R"md(standard deviation of the crossings over depth, and spread/√(depths))md"},
    {"jam_radius_lower_bound_m", "m",
     R"md(status `lower_bound`: mean over found and censored depths, each censored depth at its last window's r′ (from the axis): the radius is at least this)md"},
    {"jam_radius_origin", "–", R"md(`axis` or `rod_surface` (`measure.radial_origin`))md"},
    {"jam_depths_found", "–", R"md(depth windows with a crossing)md"},
    {"jam_depths_no_excess", "–", R"md(depth windows where R_jam ≤ 0 already next to the rod)md"},
    {"jam_depths_beyond", "–",
     R"md(depth windows where R_jam > 0 out to the last radial window (censored: the zone is wider than the container lets one see))md"},
    {"jam_static_*", "",
     R"md(the same keys for R_static = P_static(r′, z)/⟨P_hydro(z)⟩ − 1 of the bed before pulling: stress locked in by the pouring)md"},
    {"jam_excess_*", "",
     R"md(the same keys for the pull-induced excess R_jam − R_static = (⟨P⟩ − P_static)/⟨P_hydro⟩ (`jam_excess_n` is its n))md"},
    {"R_jam_next_to_rod, R_jam_static_next_to_rod, R_jam_excess_next_to_rod", "–",
     R"md(each ratio in the innermost radial window with data, averaged over the used depths (the paper: R_jam > 0 there))md"},
    {"fields_frames_averaged", "–", R"md(frames of the pressure map inside the steady window)md"},
    {"vibration_frequency_hz, vibration_gamma, vibration_amplitude_m, vibration_direction", "",
     R"md(the container's vibration (`vibration.*`): f [Hz], Γ = A (2πf)²/g, A [m], its axis; Γ and A are 0 without one)md"},
    {"vibration_start_s, vibration_end_s", "s", R"md(when it was on, in the timeseries' time (`null` without one))md"},
    {"force_mean_whole_periods_N", "N",
     R"md(⟨F⟩ over the whole periods of the vibration inside the steady window (time integral; `null` without a vibration or a whole period there))md"},
    {"vibration_periods_averaged", "–", R"md(the periods in that mean)md"},
    {"vibration_samples_per_period", "–",
     R"md(timeseries rows per period (`output.sample_every`): a few or fewer and the mean is aliased)md"},
    {"gas_superficial_velocity_m_s, gas_U_mf_m_s, gas_U_mf_ergun_m_s", "m/s",
     R"md(the gas's superficial velocity U during the withdrawal (0: none); U_mf of the model (the drag law carries a grain at rest at `gas.porosity`) and Ergun's, for reference)md"},
    {"gas_velocity_over_umf, gas_drag_law, gas_porosity", "–", R"md(U/U_mf, the drag law and ε (`gas.*`))md"},
    {"steady_drift_N_s", "N/s", R"md(least-squares slope b of F(t) over the steady window)md"},
    {"steady_drift_stderr_N_s", "N/s", R"md(its standard error with the effective sample count)md"},
    {"steady_drift_N", "N", R"md(b × window duration)md"},
    {"steady_drift_relative", "–", R"md(\|b × window duration\| / ⟨F⟩)md"},
    {"steady_relative_change", "–", R"md(\|mean F of the window's last third − that of its first third\| / ⟨F⟩)md"},
    {"steady_relative_limit", "–",
     R"md(`measure.drift_relative_limit`: above it (either relative figure) the window is `drifting`)md"},
    {"steady_drift_t", "–", R"md(b / standard error (`null` with fewer than 5 effective samples))md"},
    {"steady_effective_samples", "–", R"md(n (1 − ρ1)/(1 + ρ1), ρ1 the lag-1 autocorrelation of the residuals)md"},
    {"steady_stationary", "–", R"md(the verdict below is `stationary`)md"},
    {"steady_verdict", "–", R"md(`stationary`, `drifting`, or `too short` (fewer than 4 samples))md"},
    {"steady_verdict_basis", "–",
     R"md(`t-test`: \|b\| < `measure.drift_threshold` standard errors decided (≥ 5 effective samples); `magnitude`: F(t) fluctuates too slowly for a t-test, so `steady_drift_relative` < `measure.drift_tolerance` decided; `relative change`: the test passed, but the force changed across the window by more than `steady_relative_limit` (a window in which F goes 6.2 → 4.9 → 7.8 mN is no steady state))md"},
};

/// The keys of one jammed-radius reading (results.cpp, jam_keys), after its prefix; "n" is the
/// law's n (`n_jam` for the pulled reading, PREFIX_n for the others).
constexpr std::array kJamSuffixes{"radius_status",       "depths_found",    "depths_no_excess", "depths_beyond",
                                  "radius_found_mean_m", "radius_spread_m", "radius_stderr_m",  "radius_lower_bound_m",
                                  "radius_axis_m",       "thickness_m",     "radius_m"};

std::vector<std::string> split_names(const char* names) {
  std::vector<std::string> out;
  std::stringstream in(names);
  for (std::string n; std::getline(in, n, ',');) out.push_back(n.substr(n.find_first_not_of(' ')));
  return out;
}

}  // namespace

std::span<const ResultKey> result_keys() { return kKeys; }

std::vector<std::string> result_key_names() {
  std::vector<std::string> out;
  for (const ResultKey& k : kKeys)
    for (const std::string& n : split_names(k.names)) {
      if (n.size() > 2 && n.substr(n.size() - 2) == "_*") {
        const std::string prefix = n.substr(0, n.size() - 1);
        for (const char* s : kJamSuffixes) out.push_back(prefix + s);
        out.push_back(prefix + "n");
      } else {
        out.push_back(n);
      }
    }
  return out;
}

std::string result_keys_markdown() {
  std::string out = "| key | unit | meaning |\n|---|---|---|\n";
  for (const ResultKey& k : kKeys) {
    std::string names;
    for (const std::string& n : split_names(k.names)) {
      names += names.empty() ? "`" : ", `";
      names += n;
      names += '`';
    }
    out += fmt::format("| {} | {} | {} |\n", names, k.unit, k.meaning);
  }
  return out;
}

}  // namespace rodpull::run

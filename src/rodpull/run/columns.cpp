#include "rodpull/run/columns.hpp"

#include <array>
#include <cmath>

#include <fmt/core.h>

namespace rodpull::run {
namespace {

using Kind = TimeseriesColumn::Kind;
using Row = TimeseriesRow;

// To add a column: one line here (and its measurement where the sample is taken); the header,
// the rows and `rodpull columns` follow.
const std::array kColumns{
    TimeseriesColumn{"step", "–", "engine step count (preparation steps included)", Kind::count,
                     [](const Row& r) { return static_cast<double>(r.sample.step); }},
    TimeseriesColumn{"time_s", "s", "time since the start of the withdrawal phase", Kind::real,
                     [](const Row& r) { return r.sample.time; }},
    TimeseriesColumn{"rod_displacement_m", "m", "rod displacement δz (upward positive)", Kind::real,
                     [](const Row& r) { return r.sample.displacement; }},
    TimeseriesColumn{"buried_depth_m", "m", "h = h0 − δz", Kind::real, [](const Row& r) { return r.sample.depth; }},
    TimeseriesColumn{"force_N", "N",
                     "withdrawal force F: minus the vertical force of the grains on the rod (positive when resisting)",
                     Kind::real, [](const Row& r) { return r.sample.force; }},
    TimeseriesColumn{"normal_force_N", "N", "N_direct(t) = Σ \\|F_n\\| over grain–rod contacts", Kind::real,
                     [](const Row& r) { return r.sample.rod.normal_N; }},
    TimeseriesColumn{"kinetic_energy_J", "J", "grains, translational + rotational", Kind::real,
                     [](const Row& r) { return r.sample.kinetic_energy; }},
    TimeseriesColumn{"commanded_force_N", "N", "force control: the command R t; speed control: 0", Kind::real,
                     [](const Row& r) { return r.sample.commanded_force; }},
    TimeseriesColumn{"force_x_N", "N", "lateral force of the grains on the rod, x", Kind::real,
                     [](const Row& r) { return r.sample.force_x; }},
    TimeseriesColumn{"force_y_N", "N", "lateral force of the grains on the rod, y", Kind::real,
                     [](const Row& r) { return r.sample.force_y; }},
    TimeseriesColumn{"rod_contacts", "–", "number of grain–rod contacts", Kind::count,
                     [](const Row& r) { return static_cast<double>(r.sample.rod.contacts); }},
    TimeseriesColumn{"force_rho_g_d3", "–", "F / (ρ g d³) with d = 1 mm (the paper's force unit)", Kind::ratio,
                     [](const Row& r) { return r.sample.force / r.force_unit; }},
    TimeseriesColumn{"N_jam_N", "N", "N_jam(t) = Σ_bins P̄_rod π D Δh (below), with the split of `measure.stress_split`",
                     Kind::real, [](const Row& r) { return r.n_jam; }},
    TimeseriesColumn{"N_jam_contact_point_N", "N",
                     "the same with the paper's Eq. (3) lever arm: contact point at R_i − δ/2", Kind::real,
                     [](const Row& r) { return r.by_split.contact_point; }},
    TimeseriesColumn{"N_jam_lammps_N", "N",
                     "the same with LAMMPS's `compute stress/atom` split: half the centre distance to each partner",
                     Kind::real, [](const Row& r) { return r.by_split.lammps; }},
    TimeseriesColumn{"rod_sliding_contacts", "–",
                     "grain–rod contacts sliding: \\|F_t\\| at the Coulomb limit μ \\|F_n\\| (empty for an imported "
                     "LAMMPS run: its contact dumps give normal forces only)",
                     Kind::count,
                     [](const Row& r) {
                       return r.sample.rod.sliding_known ? static_cast<double>(r.sample.rod.sliding) : std::nan("");
                     }},
    TimeseriesColumn{"container_displacement_m", "m",
                     "the vibrated container's displacement from home along `vibration.direction`, A (1 − cos 2πft); "
                     "0 at rest",
                     Kind::real, [](const Row& r) { return r.sample.container_displacement; }},
    TimeseriesColumn{"container_phase_rad", "rad", "the phase 2πft of the vibration, modulo 2π; 0 at rest", Kind::real,
                     [](const Row& r) { return r.sample.container_phase; }},
};

}  // namespace

std::span<const TimeseriesColumn> timeseries_columns() { return kColumns; }

std::string timeseries_header() {
  std::string out;
  for (const TimeseriesColumn& c : kColumns) {
    if (!out.empty()) out += ',';
    out += c.name;
  }
  return out + "\n";
}

std::string timeseries_row(const TimeseriesRow& row) {
  std::string out;
  for (const TimeseriesColumn& c : kColumns) {
    if (!out.empty()) out += ',';
    const double v = c.value(row);
    // Counts are exact in a double (far below 2^53); one that was not measured is left empty.
    if (c.kind == Kind::count)
      out += std::isnan(v) ? std::string() : fmt::format("{}", static_cast<std::uint64_t>(v));
    else if (c.kind == Kind::real)
      out += fmt::format("{:.9e}", v);
    else
      out += fmt::format("{:.6e}", v);
  }
  return out + "\n";
}

std::string timeseries_columns_markdown() {
  std::string out = "| column | unit | meaning |\n|---|---|---|\n";
  for (const TimeseriesColumn& c : kColumns) out += fmt::format("| `{}` | {} | {} |\n", c.name, c.unit, c.meaning);
  return out;
}

}  // namespace rodpull::run

#include "rodpull/analysis/table.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::analysis {
namespace {

void require(bool ok, const std::string& source, const char* key, double value, const char* range) {
  if (!ok) throw InputError(fmt::format("{}: {} = {} is out of range: {}", source, key, value, range));
}

}  // namespace

void validate_row(const ExperimentRow& r) {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  require(std::isfinite(r.phi) && r.phi > 0 && r.phi < 1, r.source, "phi", r.phi, "a packing fraction in (0, 1)");
  require(pos(r.grain_diameter_m), r.source, "grain_diameter_m", r.grain_diameter_m, "must be > 0");
  require(pos(r.rod_diameter_m), r.source, "rod_diameter_m", r.rod_diameter_m, "must be > 0");
  require(pos(r.depth_m), r.source, "depth_m", r.depth_m, "must be > 0");
  require(pos(r.measured_depth_m) && r.measured_depth_m <= r.depth_m, r.source, "measured depth h", r.measured_depth_m,
          "0 < h <= depth_m (the rod only comes out)");
  require(pos(r.force_N), r.source, "force_N", r.force_N,
          "must be > 0 (Eq. 6 and the log-space fits need a positive steady force)");
  require(pos(r.density_kg_m3), r.source, "density_kg_m3", r.density_kg_m3, "must be > 0");
}

std::vector<ExperimentRow> read_experiment_table(const std::string& path, double default_density) {
  const CsvTable t = read_csv(path);
  const int c_phi = t.column("phi");
  int c_mass = -1, c_volume = -1;
  if (c_phi < 0) {  // φ = M/(ρV) needs both columns; name the one that is missing
    if (t.column("mass_kg") < 0 && t.column("volume_m3") < 0)
      throw InputError(fmt::format("{}: missing column 'phi' (or both 'mass_kg' and 'volume_m3')", path));
    c_mass = static_cast<int>(t.require_column("mass_kg"));
    c_volume = static_cast<int>(t.require_column("volume_m3"));
  }
  const std::size_t c_dg = t.require_column("grain_diameter_m");
  const std::size_t c_d = t.require_column("rod_diameter_m");
  const std::size_t c_h0 = t.require_column("depth_m");
  const std::size_t c_f = t.require_column("force_N");
  const int c_rho = t.column("density_kg_m3");
  const int c_h = t.column("measured_depth_m");
  const int c_dz = t.column("displacement_m");
  const int c_label = t.column("source");
  if (t.rows.empty()) throw InputError(fmt::format("{}: the table has a header but no rows", path));

  std::vector<ExperimentRow> rows;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    ExperimentRow r;
    r.source = fmt::format("{}:{}", path, t.line_numbers[i]);
    if (c_label >= 0) r.label = t.rows[i][static_cast<std::size_t>(c_label)];
    r.density_kg_m3 = c_rho >= 0 ? t.number(i, static_cast<std::size_t>(c_rho)) : default_density;
    if (c_phi >= 0) {
      r.phi = t.number(i, static_cast<std::size_t>(c_phi));
    } else {
      const double mass = t.number(i, static_cast<std::size_t>(c_mass));
      const double volume = t.number(i, static_cast<std::size_t>(c_volume));
      require(std::isfinite(mass) && mass > 0, r.source, "mass_kg", mass, "must be > 0");
      require(std::isfinite(volume) && volume > 0, r.source, "volume_m3", volume, "must be > 0");
      r.phi = mass / (r.density_kg_m3 * volume);
    }
    r.grain_diameter_m = t.number(i, c_dg);
    r.rod_diameter_m = t.number(i, c_d);
    r.depth_m = t.number(i, c_h0);
    r.force_N = t.number(i, c_f);
    if (c_h >= 0)
      r.measured_depth_m = t.number(i, static_cast<std::size_t>(c_h));
    else if (c_dz >= 0)
      r.measured_depth_m = r.depth_m - t.number(i, static_cast<std::size_t>(c_dz));
    else
      r.measured_depth_m = r.depth_m;
    validate_row(r);
    rows.push_back(r);
  }
  return rows;
}

ExperimentRow read_run_directory(const std::string& dir, double default_density) {
  const auto file = (std::filesystem::path(dir) / "result.json").string();
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: not a table file and no result.json in it", dir));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", file, e.what()));
  }
  auto get = [&](const char* key) {
    if (!j.contains(key)) throw InputError(fmt::format("{}: missing key '{}'", file, key));
    if (!j[key].is_number())
      throw InputError(fmt::format("{}: key '{}' holds {}, which is not a number", file, key, j[key].dump()));
    return j[key].get<double>();
  };
  ExperimentRow r;
  r.source = dir;
  r.label = "simulation";
  r.phi = get("phi_global");
  r.grain_diameter_m = get("grain_diameter_m");
  r.rod_diameter_m = get("rod_diameter_m");
  r.depth_m = get("initial_depth_m");
  r.force_N = get("force_mean_N");
  r.measured_depth_m = j.contains("measured_depth_m") ? get("measured_depth_m") : r.depth_m;
  r.density_kg_m3 = default_density;
  validate_row(r);
  return r;
}

std::vector<ExperimentRow> read_experiment_inputs(const std::vector<std::string>& inputs, double default_density) {
  std::vector<ExperimentRow> rows;
  for (const auto& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      rows.push_back(read_run_directory(in, default_density));
    } else {
      auto t = read_experiment_table(in, default_density);
      rows.insert(rows.end(), t.begin(), t.end());
    }
  }
  return rows;
}

std::vector<DerivedRow> derive_rows(const std::vector<ExperimentRow>& rows, double mu_star, const Material& material) {
  std::vector<DerivedRow> out;
  for (const auto& r : rows) {
    Material m = material;
    m.density_kg_m3 = r.density_kg_m3;
    DerivedRow d;
    d.row = r;
    d.size_ratio = r.grain_diameter_m / r.rod_diameter_m;
    d.N_hydro_N = hydrostatic_normal_force(r.phi, r.depth_m, r.rod_diameter_m, m);
    d.mu_hydro = r.force_N / d.N_hydro_N;
    d.A_Pa = shell_pressure_scale(r.phi, r.measured_depth_m, mu_star, m);
    d.n = jam_radius_from_force(r.force_N, r.phi, r.grain_diameter_m, r.rod_diameter_m, r.measured_depth_m, mu_star, m);
    d.n_h0 = jam_radius_from_force(r.force_N, r.phi, r.grain_diameter_m, r.rod_diameter_m, r.depth_m, mu_star, m);
    out.push_back(d);
  }
  return out;
}

}  // namespace rodpull::analysis

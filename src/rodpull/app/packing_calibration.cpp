#include "rodpull/app/packing_calibration.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull/scenario/prepare.hpp"

namespace rodpull::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Within the +-0.003 asked for, with a little room: the bed that is prepared is the calibration
/// bed itself when the scenario is small, and a larger bed differs from it anyway (its walls
/// take a smaller share of the core).
constexpr double kTolerance = 0.0025;

/// The cache, or an empty one; `ok` false when a file exists that cannot be read as a cache.
json load_cache(const std::string& path, bool* ok) {
  *ok = true;
  if (path.empty() || !fs::exists(path)) return json::object({{"format", 1}, {"beds", json::array()}});
  std::ifstream in(path);
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", 0) != 1 || !j.contains("beds") || !j["beds"].is_array()) {
    *ok = false;
    return json::object({{"format", 1}, {"beds", json::array()}});
  }
  return j;
}

/// (knob value, phi_core) pairs of a calibration bed: (mu_prep, phi) or (taps, phi).
using Points = std::vector<std::pair<double, double>>;

Points cached_points(const json& cache, const std::string& identity) {
  Points pts;
  for (const json& bed : cache["beds"])
    if (bed.value("identity", "") == identity)
      for (const json& p : bed["points"]) pts.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
  return pts;
}

/// Merge new points into the file as it is now, then replace it atomically.
void save_points(const std::string& path, const std::string& identity, const char* knob, const scenario::Scenario& s,
                 const Points& fresh) {
  if (path.empty() || fresh.empty()) return;
  bool ok = true;
  json cache = load_cache(path, &ok);
  if (!ok) return;  // never replace a file we cannot read
  json* entry = nullptr;
  for (json& bed : cache["beds"])
    if (bed.value("identity", "") == identity) entry = &bed;
  if (entry == nullptr) {
    cache["beds"].push_back({{"identity", identity},
                             {"knob", knob},
                             {"grain_diameter_m", s.grain_diameter},
                             {"polydispersity", s.polydispersity},
                             {"points", json::array()}});
    entry = &cache["beds"].back();
  }
  for (const auto& [x, phi] : fresh) {
    bool have = false;
    for (const json& q : (*entry)["points"]) have = have || q.at(0).get<double>() == x;
    if (!have) (*entry)["points"].push_back({x, phi});
  }
  try {
    fs::create_directories(fs::path(path).parent_path());
    io::write_file_atomic(path, cache.dump(1) + "\n");
  } catch (const std::exception& e) {
    fmt::print(stderr, "rodpull: warning: calibration cache not saved ({})\n", e.what());
  }
}

double phi_core_of(const scenario::Scenario& c, const Simulation& bed) {
  return measure::packing_fractions(bed.particles(), c.container_radius, c.rod.effective_diameter(), c.grain_diameter)
      .phi_core;
}

/// Tapped calibration beds for increasing tap counts from one deposition: the bed is tapped
/// further and further, and each count is finished (trim, relax) on a copy. prepare_bed runs
/// the same calls, so the bed of a count is the one `prepare` makes with that many taps.
class TapSeries {
 public:
  explicit TapSeries(const scenario::Scenario& s) : c_(scenario::tap_calibration_scenario(s, 0)) {}

  double phi(std::uint64_t taps) {
    if (!bed_ || taps < rep_.taps) {
      rep_ = {};
      bed_.emplace(scenario::deposit_bed(c_, &rep_));
    }
    scenario::tap_deposited_bed(c_, *bed_, taps - rep_.taps, &rep_);
    Simulation finished = *bed_;
    scenario::PreparationReport r = rep_;
    scenario::trim_bed(c_, finished);
    scenario::relax_bed(c_, finished, &r);
    const double phi = phi_core_of(c_, finished);
    fmt::print(stderr, "calibration bed: mu_prep {}, {} taps -> phi_core {:.4f}\n", scenario::kMuPrepMin, taps, phi);
    return phi;
  }

 private:
  scenario::Scenario c_;
  std::optional<Simulation> bed_;
  scenario::PreparationReport rep_;
};

/// What a calibration did, for preparation.json.
json calibration_record(double target, const char* knob, double mu_prep, double bed_phi, std::size_t prepared,
                        std::size_t cached, const std::string& path) {
  return {{"target_phi_core", target},         {"knob", knob},
          {"mu_prep", mu_prep},                {"calibration_bed_phi_core", bed_phi},
          {"calibration_beds_prepared", prepared}, {"calibration_beds_cached", cached},
          {"cache", path}};
}

CalibratedScenario calibrate_friction(const scenario::Scenario& s, double target, const std::string& path,
                                      const json& cache) {
  const std::string identity = scenario::calibration_identity(s, scenario::PackingKnob::friction);
  std::vector<scenario::PhiPoint> known;
  for (const auto& [mu, phi] : cached_points(cache, identity)) known.push_back({mu, phi});

  auto phi_of = [&](double mu) {
    const scenario::Scenario c = scenario::calibration_scenario(s, mu);
    scenario::PreparationReport rep;
    const double phi = phi_core_of(c, scenario::prepare_bed(c, &rep));
    fmt::print(stderr, "calibration bed: mu_prep {:.5f} -> phi_core {:.4f}\n", mu, phi);
    return phi;
  };
  const scenario::MuPrepSearch r = scenario::find_mu_prep(target, kTolerance, known, phi_of, 14);
  Points fresh;
  for (const auto& p : r.evaluated) fresh.emplace_back(p.mu_prep, p.phi_core);
  save_points(path, identity, "preparation.mu_prep", s, fresh);
  if (!r.reached)
    throw InputError(fmt::format(
        "{}: key 'preparation.target_phi_core' = {}: not reached by the preparation protocol for these grains "
        "(calibration beds: phi_core {:.4f} at mu_prep {} to {:.4f} at mu_prep {}; closest {:.4f} at mu_prep {:.4g}); "
        "allowed: [{:.4f}, {:.4f}]",
        s.source, target, r.phi_loosest, scenario::kMuPrepMax, r.phi_densest, scenario::kMuPrepMin, r.phi_core,
        r.mu_prep, r.phi_loosest + kTolerance, r.phi_densest - kTolerance));
  scenario::Values v = s.values;
  v.set("preparation.mu_prep", r.mu_prep, "calibration");
  CalibratedScenario out{scenario::resolve(v, s.source),
                         calibration_record(target, "preparation.mu_prep", r.mu_prep, r.phi_core,
                                            r.evaluated.size(), known.size(), path)};
  fmt::print(stderr, "target phi_core {}: mu_prep {:.5g} (calibration bed phi_core {:.4f}; {} new beds, {} cached)\n",
             target, r.mu_prep, r.phi_core, r.evaluated.size(), known.size());
  return out;
}

CalibratedScenario calibrate_taps(const scenario::Scenario& s, double target, const std::string& path,
                                  const json& cache) {
  const std::string identity = scenario::calibration_identity(s, scenario::PackingKnob::taps);
  std::vector<scenario::TapPoint> known;
  for (const auto& [n, phi] : cached_points(cache, identity))
    known.push_back({static_cast<std::uint64_t>(std::llround(n)), phi});
  TapSeries series(s);
  const scenario::TapSearch r =
      scenario::find_taps(target, kTolerance, known, [&](std::uint64_t n) { return series.phi(n); });
  Points fresh;
  for (const auto& p : r.evaluated) fresh.emplace_back(static_cast<double>(p.taps), p.phi_core);
  save_points(path, identity, "preparation.taps", s, fresh);
  if (!r.reached)
    throw InputError(fmt::format(
        "{}: key 'preparation.target_phi_core' = {}: not reached by the preparation protocol for these grains "
        "(tapped calibration beds, mu_prep {}: phi_core {:.4f} untapped, at most {:.4f} in 0 to {} taps; closest "
        "{:.4f} with {} taps); allowed: [{:.4f}, {:.4f}]",
        s.source, target, scenario::kMuPrepMin, r.phi_untapped, r.phi_densest, scenario::kTapsMax, r.phi_core, r.taps,
        scenario::kTargetPhiMin, r.phi_densest - kTolerance));
  scenario::Values v = s.values;
  v.set("preparation.mu_prep", scenario::kMuPrepMin, "calibration");
  v.set("preparation.taps", static_cast<long long>(r.taps), "calibration");
  CalibratedScenario out{scenario::resolve(v, s.source),
                         calibration_record(target, "preparation.taps", scenario::kMuPrepMin, r.phi_core,
                                            r.evaluated.size(), known.size(), path)};
  out.record["taps"] = r.taps;
  fmt::print(stderr,
             "target phi_core {}: {} taps after mu_prep {} (calibration bed phi_core {:.4f}; {} new beds, {} cached)\n",
             target, r.taps, scenario::kMuPrepMin, r.phi_core, r.evaluated.size(), known.size());
  return out;
}

}  // namespace

std::string calibration_cache_path() {
  if (const char* d = std::getenv("RODPULL_CACHE_DIR"); d != nullptr && *d != '\0')
    return (fs::path(d) / "phi_calibration.json").string();
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0')
    return (fs::path(x) / "rodpull" / "phi_calibration.json").string();
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0')
    return (fs::path(h) / ".cache" / "rodpull" / "phi_calibration.json").string();
  return {};
}

CalibratedScenario calibrate_packing(const scenario::Scenario& s) {
  const double target = s.values.real("preparation.target_phi_core");
  if (target == 0.0) return {s, json()};
  const std::string path = calibration_cache_path();
  bool ok = true;
  const json cache = load_cache(path, &ok);
  if (!ok) fmt::print(stderr, "rodpull: warning: {} is not a calibration cache; calibrating without it\n", path);
  return scenario::knob_for_target(target) == scenario::PackingKnob::taps ? calibrate_taps(s, target, path, cache)
                                                                          : calibrate_friction(s, target, path, cache);
}

}  // namespace rodpull::app

#include "rodpull/run/packing_calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull/scenario/prepare.hpp"

namespace rodpull::run {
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

std::vector<json> as_json(const Points& pts) {
  std::vector<json> out;
  for (const auto& [x, phi] : pts) out.push_back({x, phi});
  return out;
}

Points cached_points(const json& cache, const std::string& identity) {
  Points pts;
  for (const json& bed : cache["beds"])
    if (bed.value("identity", "") == identity)
      for (const json& p : bed["points"]) pts.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
  return pts;
}

/// A point's key: its knob value, and the taps of a bed point [mu_prep, phi_core, taps].
std::pair<double, double> point_key(const json& p) {
  return {p.at(0).get<double>(), p.size() > 2 ? p.at(2).get<double>() : 0.0};
}

/// Merge new points into the file as it is now, then replace it atomically.
void save_points(const std::string& path, const std::string& identity, const char* knob, const scenario::Scenario& s,
                 const std::vector<json>& fresh) {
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
  for (const json& p : fresh) {
    bool have = false;
    for (const json& q : (*entry)["points"]) have = have || point_key(q) == point_key(p);
    if (!have) (*entry)["points"].push_back(p);
  }
  try {
    fs::create_directories(fs::path(path).parent_path());
    io::write_file_atomic(path, cache.dump(1) + "\n");
  } catch (const std::exception& e) {
    log::warning(fmt::format("calibration cache not saved ({})", e.what()));
  }
}

/// Whether the scenario's bed is its own calibration bed (small enough to be calibrated whole).
bool is_own_calibration_bed(const scenario::Scenario& s, scenario::PackingKnob knob) {
  const scenario::Scenario c = knob == scenario::PackingKnob::taps ? scenario::tap_calibration_scenario(s, 0)
                                                                   : scenario::calibration_scenario(s, 0.0);
  return c.container_radius == s.container_radius && c.fill_height == s.fill_height && c.depth == s.depth;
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
    log::info(fmt::format("calibration bed: mu_prep {}, {} taps -> phi_core {:.4f}", scenario::kMuPrepMin, taps, phi));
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
  return {{"target_phi_core", target},
          {"knob", knob},
          {"mu_prep", mu_prep},
          {"calibration_bed_phi_core", bed_phi},
          {"calibration_beds_prepared", prepared},
          {"calibration_beds_cached", cached},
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
    log::info(fmt::format("calibration bed: mu_prep {:.5f} -> phi_core {:.4f}", mu, phi));
    return phi;
  };
  const scenario::MuPrepSearch r = scenario::find_mu_prep(target, kTolerance, known, phi_of, 14);
  Points fresh;
  for (const auto& p : r.evaluated) fresh.emplace_back(p.mu_prep, p.phi_core);
  save_points(path, identity, "preparation.mu_prep", s, as_json(fresh));
  if (!r.reached && is_own_calibration_bed(s, scenario::PackingKnob::friction))
    throw InputError(fmt::format(
        "{}: key 'preparation.target_phi_core' = {}: not reached by the preparation protocol for these grains "
        "(calibration beds: phi_core {:.4f} at mu_prep {} to {:.4f} at mu_prep {}; closest {:.4f} at mu_prep {:.4g}); "
        "allowed: [{:.4f}, {:.4f}]",
        s.source, target, r.phi_loosest, scenario::kMuPrepMax, r.phi_densest, scenario::kMuPrepMin, r.phi_core,
        r.mu_prep, r.phi_loosest + kTolerance, r.phi_densest - kTolerance));
  scenario::Values v = s.values;
  v.set("preparation.mu_prep", r.mu_prep, "calibration");
  CalibratedScenario out{
      scenario::resolve(v, s.source),
      calibration_record(target, "preparation.mu_prep", r.mu_prep, r.phi_core, r.evaluated.size(), known.size(), path),
      {}};
  for (const auto& p : known) out.friction_curve.emplace_back(p.mu_prep, p.phi_core);
  for (const auto& p : r.evaluated) out.friction_curve.emplace_back(p.mu_prep, p.phi_core);
  log::info(fmt::format("target phi_core {}: mu_prep {:.5g} (calibration bed phi_core {:.4f}; {} new beds, {} cached)",
                        target, r.mu_prep, r.phi_core, r.evaluated.size(), known.size()));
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
  save_points(path, identity, "preparation.taps", s, as_json(fresh));
  // Already denser untapped than the target: the target is one for the friction, not the taps.
  if (r.phi_untapped > target + kTolerance) return calibrate_friction(s, target, path, cache);
  if (!r.reached && is_own_calibration_bed(s, scenario::PackingKnob::taps))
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
                                            r.evaluated.size(), known.size(), path),
                         {}};
  out.record["taps"] = r.taps;
  log::info(fmt::format(
      "target phi_core {}: {} taps after mu_prep {} (calibration bed phi_core {:.4f}; {} new beds, {} cached)", target,
      r.taps, scenario::kMuPrepMin, r.phi_core, r.evaluated.size(), known.size()));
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
  if (target == 0.0) return {s, json(), {}};
  const std::string path = calibration_cache_path();
  bool ok = true;
  const json cache = load_cache(path, &ok);
  if (!ok) log::warning(fmt::format("{} is not a calibration cache; calibrating without it", path));
  const auto t0 = std::chrono::steady_clock::now();
  CalibratedScenario out = scenario::knob_for_target(target) == scenario::PackingKnob::taps
                               ? calibrate_taps(s, target, path, cache)
                               : calibrate_friction(s, target, path, cache);
  out.record["calibration_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace rodpull::run

namespace rodpull::run {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

scenario::Scenario with_setting(const scenario::Scenario& s, double mu, std::uint64_t taps) {
  scenario::Values v = s.values;
  v.set("preparation.mu_prep", mu, "calibration");
  v.set("preparation.taps", static_cast<long long>(taps), "calibration");
  return scenario::resolve(v, s.source);
}

/// Beds of at least this many grains take their first setting from their replicas' beds (other
/// seeds) when they have none of their own. At equal mu_prep two seeds of the paper's bed (51 d,
/// ~51,000 grains) differed by at most 0.0008 in phi_core; three seeds of a 16 mm bed (~1,000
/// grains) by up to 0.008, more than the tolerance, where the calibration beds steer better.
constexpr double kSiblingMinGrains = 16000;

/// The search for a bed at the target on the bed itself: friction first (mu_prep steered by
/// the beds made so far and the calibration curve), then taps after a deposition at the densest
/// friction. Every bed made is cached at once and the closest kept.
class TargetSearch {
 public:
  TargetSearch(const CalibratedScenario& cal, const scenario::PreparationProgress& progress)
      : cal_(cal),
        s0_(cal.scenario),
        target_(s0_.values.real("preparation.target_phi_core")),
        progress_(progress),
        path_(calibration_cache_path()),
        identity_(scenario::bed_identity(s0_)),
        s_quasi_(scenario::quasi_static_relaxation(s0_)),
        quasi_identity_(scenario::bed_identity(s_quasi_)),
        can_switch_(!scenario::relaxes_quasi_statically(s0_)) {
    load_known_beds();
  }

  TargetBed run() {
    auto [mu, to_taps] = first_setting();
    int attempts = 0;
    if (!to_taps) to_taps = search_friction(mu, attempts);
    if (to_taps && attempts < kMaxBedAttempts) search_taps();
    return finish();
  }

 private:
  // Beds of this very scenario prepared before (any target): exact, since the preparation is
  // deterministic, so they steer the first attempt better than the calibration beds.
  void load_known_beds() {
    bool ok = true;
    const json cache = load_cache(path_, &ok);
    if (!ok) return;
    // And those of the same scenario with another seed (replicas): they steer the first bed
    // when this one has none (first_setting). Not where the scenario is its own calibration bed,
    // whose setting is then exact for its seed, nor where it is so small that seeds scatter
    // more than the tolerance (kSiblingMinGrains; the grains it holds at phi 0.6).
    const double grains =
        0.6 * s0_.container_radius * s0_.container_radius * s0_.fill_height / (std::pow(s0_.grain_diameter, 3) / 6.0);
    const bool use_siblings =
        grains >= kSiblingMinGrains && !is_own_calibration_bed(s0_, scenario::knob_for_target(target_));
    const std::string siblings = use_siblings ? scenario::seed_sibling_identity(identity_) : std::string("(none)");
    // This bed's beds relaxed quasi-statically by an earlier search count as its own.
    for (const json& bed : cache["beds"]) {
      const std::string id = bed.value("identity", "");
      const bool quasi = can_switch_ && id == quasi_identity_;
      const bool own = id == identity_ || quasi;
      if (!own && scenario::seed_sibling_identity(id) != siblings) continue;
      for (const json& p : bed["points"]) {
        const BedAttempt b{p.at(0).get<double>(), static_cast<std::uint64_t>(p.at(2).get<double>()),
                           p.at(1).get<double>(), 0.0, quasi};
        // Only beds relaxed as this search relaxes at their friction (quasi_at): a bed of the
        // default relaxation at a large friction (cached before the rule) would say that friction
        // no longer loosens the bed.
        if (b.taps == 0 && b.quasi_static == quasi_at(b.mu_prep))
          (own ? known_friction_ : sibling_friction_).push_back(b);
      }
    }
  }

  /// Whether a bed of this search at friction mu is relaxed quasi-statically
  /// (scenario::kQuasiStaticFromMuPrep): only where the scenario relaxes with longer blocks.
  [[nodiscard]] bool quasi_at(double mu) const {
    return can_switch_ && mu >= scenario::kQuasiStaticFromMuPrep * (1 - 1e-9);
  }

  void consider(const scenario::Scenario& s, Simulation&& sim, const scenario::PreparationReport& rep,
                const BedAttempt& a) {
    all_.push_back(a);
    // Cached at once: a search interrupted later (each bed of the paper's size takes minutes)
    // starts again from every bed it had.
    save_points(path_, a.quasi_static ? quasi_identity_ : identity_, "bed", s0_,
                {json{a.mu_prep, a.phi_core, static_cast<double>(a.taps)}});
    log::info(fmt::format("bed: mu_prep {:.5g}, {} taps{} -> phi_core {:.4f} (target {}; {:.0f} s)", a.mu_prep, a.taps,
                          a.quasi_static ? ", quasi-static relaxation" : "", a.phi_core, target_, a.wall_s));
    if (!best_ || std::fabs(a.phi_core - target_) < std::fabs(best_->phi_core - target_))
      best_.emplace(TargetBed{s, std::move(sim), rep, nlohmann::json(), false, a.phi_core});
    best_->reached = std::fabs(best_->phi_core - target_) <= kBedTolerance;
  }

  /// The first mu_prep, or taps straight away.
  std::pair<double, bool> first_setting() {
    const bool tapped = s0_.values.integer("preparation.taps") > 0 ||
                        (cal_.record.is_object() && cal_.record.value("knob", "") == "preparation.taps");
    double mu = s0_.values.real("preparation.mu_prep");
    bool to_taps = tapped;
    // This bed's own cached beds, else its replicas' (other seeds): a replica's bed at the same
    // mu_prep is not this one, so even one within the tolerance only steers the first step.
    const bool own = !known_friction_.empty();
    const std::vector<BedAttempt>& known = own ? known_friction_ : sibling_friction_;
    if (!known.empty()) {
      // The closest known bed when it is within the tolerance (it is prepared again identically),
      // else a step from the known beds.
      const BedAttempt* closest = nullptr;
      for (const BedAttempt& b : known)
        if (!closest || std::fabs(b.phi_core - target_) < std::fabs(closest->phi_core - target_)) closest = &b;
      const bool densest_too_loose = std::any_of(known.begin(), known.end(), [&](const BedAttempt& b) {
        return b.mu_prep <= scenario::kMuPrepMin * (1 + 1e-9) && b.phi_core < target_ - kBedTolerance;
      });
      if (own && std::fabs(closest->phi_core - target_) <= kBedTolerance)
        mu = closest->mu_prep, to_taps = false;
      else if (densest_too_loose)
        to_taps = true;
      else
        mu = scenario::next_mu_prep(known, target_, cal_.friction_curve), to_taps = false;
      first_from_ = own ? "beds of this scenario" : "beds of this scenario with other seeds";
    }
    return {mu, to_taps};
  }

  /// The untapped beds of this search and the cached ones of this bed: what steers the friction.
  std::vector<BedAttempt> untapped_beds() const {
    std::vector<BedAttempt> all = friction_beds_;
    all.insert(all.end(), known_friction_.begin(), known_friction_.end());
    return all;
  }

  /// Beds at one friction after another; true when the densest friction is too loose (taps).
  bool search_friction(double mu, int& attempts) {
    while (attempts < kMaxBedAttempts) {
      const bool quasi = quasi_at(mu);
      const scenario::Scenario s = with_setting(quasi ? s_quasi_ : s0_, mu, 0);
      const auto t0 = Clock::now();
      scenario::PreparationReport rep;
      Simulation sim = scenario::prepare_bed(s, &rep, progress_);
      const BedAttempt a{mu, 0, phi_core_of(s, sim), seconds_since(t0), quasi};
      ++attempts;
      friction_beds_.push_back(a);
      consider(s, std::move(sim), rep, a);
      if (best_->reached) return false;
      // The densest friction too loose: taps from here on.
      if (a.phi_core < target_ && mu <= scenario::kMuPrepMin * (1 + 1e-9)) return true;
      const std::vector<BedAttempt> steer = untapped_beds();
      // A saturated friction still too dense (this search's beds or the cached ones): no bed of
      // this protocol is looser; keep the closest.
      if (scenario::loosest_friction_too_dense(steer, target_, kBedTolerance)) return false;
      const double next = scenario::next_mu_prep(steer, target_, cal_.friction_curve);
      bool seen = false;
      for (const BedAttempt& b : steer) seen = seen || std::fabs(std::log(b.mu_prep / next)) < 1e-4;
      if (seen) return false;  // the bracket closed on a jump of the curve
      mu = next;
    }
    return false;
  }

  /// One deposition at the densest friction, tapped further and further; each count is
  /// finished (trim, relax) on a copy, the same calls as prepare_bed with that many taps.
  void search_taps() {
    const scenario::Scenario sd = with_setting(s0_, scenario::kMuPrepMin, 0);
    const auto t0 = Clock::now();
    scenario::PreparationReport dep_rep;
    Simulation deposited = scenario::deposit_bed(sd, &dep_rep, progress_);
    double deposit_s = seconds_since(t0);
    auto phi_of = [&](std::uint64_t taps) {
      const auto t1 = Clock::now();
      scenario::tap_deposited_bed(sd, deposited, taps - dep_rep.taps, &dep_rep, progress_);
      Simulation finished = deposited;
      scenario::PreparationReport rep = dep_rep;
      const scenario::Scenario s = with_setting(s0_, scenario::kMuPrepMin, taps);
      scenario::trim_bed(s, finished);
      scenario::relax_bed(s, finished, &rep, progress_);
      const BedAttempt a{scenario::kMuPrepMin, taps, phi_core_of(s, finished), seconds_since(t1) + deposit_s};
      deposit_s = 0.0;
      const double phi = a.phi_core;
      consider(s, std::move(finished), rep, a);
      return phi;
    };
    // The untapped bed of that friction, if prepared above, is the scan's first point (and is
    // already among the beds considered). Cached tap counts are not skipped: each count costs
    // only its taps, and the bed of the count chosen must be in memory.
    std::vector<scenario::TapPoint> untapped;
    for (const BedAttempt& b : friction_beds_)
      if (b.mu_prep <= scenario::kMuPrepMin * (1 + 1e-9)) untapped = {{0, b.phi_core}};
    scenario::find_taps(target_, kBedTolerance, untapped, phi_of);
  }

  /// The closest bed, with the record of every attempt.
  TargetBed finish() {
    TargetBed out = std::move(*best_);
    nlohmann::json beds = nlohmann::json::array();
    double total = 0.0;
    for (const BedAttempt& a : all_) {
      beds.push_back({{"mu_prep", a.mu_prep},
                      {"taps", a.taps},
                      {"phi_core", a.phi_core},
                      {"wall_s", a.wall_s},
                      {"quasi_static_relaxation", a.quasi_static}});
      total += a.wall_s;
    }
    out.record = cal_.record.is_null() ? nlohmann::json::object() : cal_.record;
    out.record["bed_attempts"] = beds;
    out.record["bed_attempts_wall_s"] = total;
    out.record["bed_tolerance"] = kBedTolerance;
    out.record["first_bed_setting_from"] = first_from_;
    out.record["seed_sibling_beds"] = sibling_friction_.size();
    out.record["target_reached"] = out.reached;
    out.record["friction_saturated"] =
        !out.reached && scenario::loosest_friction_too_dense(untapped_beds(), target_, kBedTolerance);
    out.record["quasi_static_relaxation"] = can_switch_ && scenario::relaxes_quasi_statically(out.scenario);
    out.record["relax_block_steps"] = out.scenario.values.integer("preparation.relax_block_steps");
    out.record["mu_prep"] = out.scenario.values.real("preparation.mu_prep");
    out.record["taps"] = out.scenario.values.integer("preparation.taps");
    out.record["knob"] =
        out.scenario.values.integer("preparation.taps") > 0 ? "preparation.taps" : "preparation.mu_prep";
    return out;
  }

  const CalibratedScenario& cal_;
  const scenario::Scenario& s0_;
  const double target_;
  const scenario::PreparationProgress& progress_;
  const std::string path_, identity_;
  const scenario::Scenario s_quasi_;             ///< s0_ relaxed quasi-statically
  const std::string quasi_identity_;             ///< its beds' cache key
  const bool can_switch_;                        ///< s0_ does not relax quasi-statically already
  std::vector<BedAttempt> known_friction_;       ///< cached beds of this scenario, taps = 0
  std::vector<BedAttempt> sibling_friction_;     ///< cached beds of its replicas (other seeds), taps = 0
  std::string first_from_ = "calibration beds";  ///< what set the first bed's setting
  std::vector<BedAttempt> friction_beds_;        ///< beds of this search, taps = 0
  std::vector<BedAttempt> all_;
  std::optional<TargetBed> best_;
};

}  // namespace

TargetBed prepare_bed_at_target(const CalibratedScenario& cal, const scenario::PreparationProgress& progress) {
  return TargetSearch(cal, progress).run();
}

}  // namespace rodpull::run

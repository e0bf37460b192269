#include "rodpull/sweep/plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "rodpull/scenario/toml_text.hpp"

#include "rodpull/core/error.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::sweep {
namespace fs = std::filesystem;

bool is_withdrawal_key(const std::string& key) {
  // The perturbations act only during the withdrawal (vibration.*, gas.*): a sweep over them
  // shares one bed.
  return key.rfind("withdrawal.", 0) == 0 || key.rfind("output.", 0) == 0 || key.rfind("vibration.", 0) == 0 ||
         key.rfind("gas.", 0) == 0 || key == "simulation.threads";
}

namespace {

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot read the {}: {}", path, what, std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A TOML scalar as `--set` takes it; anything else is refused with its key.
std::string scalar_text(const toml::node& n, const std::string& origin, const std::string& key) {
  if (auto d = n.value_exact<double>()) return fmt::format("{}", *d);
  if (auto i = n.value_exact<int64_t>()) return fmt::format("{}", *i);
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  if (auto s = n.value_exact<std::string>()) return *s;
  throw InputError(fmt::format("{}: key '{}': expected a number, boolean or string", origin, key));
}

/// Flattens [t.section] key = v and "section.key" = v alike into "section.key".
void flatten(const toml::table& t, const std::string& prefix, const std::string& file,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* inner = v.as_table())
      flatten(*inner, key, file, out);
    else
      out.emplace_back(key, &v);
  }
}

void check_scenario_key(const std::string& key, const std::string& origin) {
  if (scenario::find_key(key) == nullptr)
    throw InputError(
        fmt::format("{}: unknown scenario key '{}' (did you mean '{}'?)", origin, key, scenario::nearest_key(key)));
}

std::string value_text(const scenario::Value& v) {
  if (const double* d = std::get_if<double>(&v)) return fmt::format("{}", *d);
  if (const long long* i = std::get_if<long long>(&v)) return fmt::format("{}", *i);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

/// What two runs must share to share a bed: every key but the withdrawal's.
std::string bed_signature(const scenario::Values& v) {
  std::string sig;
  for (const auto& [k, val] : v.all())
    if (!is_withdrawal_key(k)) sig += k + "=" + value_text(val) + "\n";
  return sig;
}

/// [sweep]: the base scenario and the threads of each run.
void read_sweep_table(const toml::table& tbl, const std::string& sweep_file, Plan& plan) {
  for (const auto& [k, v] : tbl) {
    const std::string s(k.str());
    if (s != "sweep" && s != "set" && s != "axes")
      throw InputError(
          fmt::format("{}: unknown table '{}'; a sweep file has [sweep], [set] and [axes]", sweep_file, s));
    if (!v.is_table()) throw InputError(fmt::format("{}: '{}' must be a table", sweep_file, s));
  }

  if (const toml::table* sw = tbl["sweep"].as_table()) {
    for (const auto& [k, v] : *sw) {
      const std::string key(k.str());
      const std::string origin = fmt::format("{}:{}", sweep_file, v.source().begin.line);
      if (key == "base") {
        auto s = v.value_exact<std::string>();
        if (!s) throw InputError(fmt::format("{}: key 'sweep.base' must be a file name (a string)", origin));
        fs::path p(*s);
        if (p.is_relative()) p = fs::path(sweep_file).parent_path() / p;
        plan.base = p.lexically_normal().string();
      } else if (key == "threads_per_run") {
        auto i = v.value_exact<int64_t>();
        if (!i || *i < 1 || *i > 1024)
          throw InputError(fmt::format("{}: key 'sweep.threads_per_run' = {}: allowed: integer [1, 1024]", origin,
                                       scalar_text(v, origin, "sweep.threads_per_run")));
        plan.threads_per_run = static_cast<int>(*i);
      } else {
        throw InputError(fmt::format("{}: unknown key 'sweep.{}'; allowed: base, threads_per_run", origin, key));
      }
    }
  }
}

/// [set] (keys fixed for every run) and [axes] (lists of values), each key once.
void read_set_and_axes(const toml::table& tbl, const std::string& sweep_file, Plan& plan) {
  std::set<std::string> seen;
  if (const toml::table* set = tbl["set"].as_table()) {
    std::vector<std::pair<std::string, const toml::node*>> items;
    flatten(*set, "", sweep_file, items);
    for (const auto& [key, node] : items) {
      const std::string origin = fmt::format("{}:{}", sweep_file, node->source().begin.line);
      check_scenario_key(key, origin);
      if (!seen.insert(key).second) throw InputError(fmt::format("{}: key '{}' is set twice in [set]", origin, key));
      plan.fixed.push_back(key + "=" + scalar_text(*node, origin, key));
    }
  }
  const toml::table* axes = tbl["axes"].as_table();
  if (axes == nullptr || axes->empty())
    throw InputError(
        fmt::format("{}: [axes] is missing or empty; give at least one key with a list of values", sweep_file));
  std::vector<std::pair<std::string, const toml::node*>> items;
  flatten(*axes, "", sweep_file, items);
  for (const auto& [key, node] : items) {
    const std::string origin = fmt::format("{}:{}", sweep_file, node->source().begin.line);
    check_scenario_key(key, origin);
    if (seen.count(key) != 0)
      throw InputError(
          fmt::format("{}: key '{}' is both fixed in [set] (or given twice) and an axis; "
                      "conflicting values",
                      origin, key));
    seen.insert(key);
    const toml::array* arr = node->as_array();
    if (arr == nullptr)
      throw InputError(fmt::format("{}: axis '{}' must be a list of values, e.g. [0.1, 0.2]", origin, key));
    if (arr->empty()) throw InputError(fmt::format("{}: axis '{}' is empty", origin, key));
    Axis axis{key, {}};
    std::set<std::string> distinct;
    for (const toml::node& e : *arr) {
      const std::string t = scalar_text(e, origin, key);
      if (!distinct.insert(t).second)
        throw InputError(fmt::format("{}: axis '{}' lists the value {} twice", origin, key, t));
      axis.values.push_back(t);
    }
    plan.axes.push_back(std::move(axis));
  }
}

/// The runs, the Cartesian product of the axes (the first varying slowest), each resolved as a
/// scenario; runs with the same bed signature share one bed where two or more do.
void plan_runs(const std::string& sweep_file, Plan& plan) {
  std::size_t total = 1;
  for (const Axis& a : plan.axes) total *= a.values.size();
  if (total > 100000) throw InputError(fmt::format("{}: {} runs; at most 100000", sweep_file, total));
  const std::string base_text = plan.base.empty() ? "" : read_text(plan.base, "base scenario (sweep.base)");
  const std::string base_source = plan.base.empty() ? "embedded default" : plan.base;
  std::map<std::string, std::size_t> bed_of_signature;  // bed signature -> group
  std::vector<std::string> signatures;                  // scenario of each group's first run
  std::vector<std::vector<std::size_t>> groups;         // runs of each group, in run order
  for (std::size_t r = 0; r < total; ++r) {
    PlannedRun run;
    run.name = fmt::format("run-{:03d}", r);
    std::vector<std::string> overrides = plan.fixed;
    std::size_t rest = r;
    for (std::size_t a = plan.axes.size(); a-- > 0;) {
      const Axis& axis = plan.axes[a];
      const std::string& val = axis.values[rest % axis.values.size()];
      rest /= axis.values.size();
      run.axis_values[axis.key] = val;
      overrides.push_back(axis.key + "=" + val);
    }
    std::string where;
    for (const auto& [k, v] : run.axis_values) where += fmt::format("{}{}={}", where.empty() ? "" : ", ", k, v);
    scenario::Scenario s;
    try {
      s = scenario::resolve(scenario::parse(base_text, base_source, overrides), base_source);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {} ({}): {}", sweep_file, run.name, where, e.what()));
    }
    run.scenario_toml = scenario::render(s.values, false);
    const std::string sig = bed_signature(s.values);
    auto [it, fresh] = bed_of_signature.emplace(sig, groups.size());
    if (fresh) {
      signatures.push_back(run.scenario_toml);
      groups.emplace_back();
    }
    groups[it->second].push_back(plan.runs.size());
    plan.runs.push_back(std::move(run));
  }
  // Only beds used by two or more runs are prepared separately; a bed of one run is its run's.
  std::size_t shared = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<std::size_t>& runs = groups[g];
    if (runs.size() < 2) continue;
    SharedBed bed{fmt::format("bed-{:02d}", shared++), signatures[g], {}};
    for (std::size_t r : runs) {
      plan.runs[r].bed = bed.name;
      bed.runs.push_back(plan.runs[r].name);
    }
    plan.beds.push_back(std::move(bed));
  }
}

}  // namespace

Plan read_plan(const std::string& sweep_file) {
  Plan plan;
  plan.sweep_file = sweep_file;
  const std::string text = read_text(sweep_file, "sweep file");
  const toml::table tbl = scenario::parse_toml(text, sweep_file);
  read_sweep_table(tbl, sweep_file, plan);
  read_set_and_axes(tbl, sweep_file, plan);
  plan_runs(sweep_file, plan);
  return plan;
}

nlohmann::json to_json(const Plan& p) {
  nlohmann::json j;
  j["sweep_file"] = p.sweep_file;
  j["base"] = p.base;
  j["fixed"] = p.fixed;
  j["threads_per_run"] = p.threads_per_run;
  for (const Axis& a : p.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  for (const PlannedRun& r : p.runs)
    j["runs"].push_back({{"name", r.name}, {"axes", r.axis_values}, {"bed", r.bed}, {"scenario", r.scenario_toml}});
  j["beds"] = nlohmann::json::array();
  for (const SharedBed& b : p.beds)
    j["beds"].push_back({{"name", b.name}, {"runs", b.runs}, {"scenario", b.scenario_toml}});
  return j;
}

Plan from_json(const nlohmann::json& j) {
  Plan p;
  p.sweep_file = j.at("sweep_file").get<std::string>();
  p.base = j.at("base").get<std::string>();
  p.fixed = j.at("fixed").get<std::vector<std::string>>();
  p.threads_per_run = j.at("threads_per_run").get<int>();
  for (const auto& a : j.at("axes")) p.axes.push_back({a.at("key"), a.at("values").get<std::vector<std::string>>()});
  for (const auto& r : j.at("runs"))
    p.runs.push_back(
        {r.at("name"), r.at("axes").get<std::map<std::string, std::string>>(), r.at("scenario"), r.at("bed")});
  for (const auto& b : j.at("beds"))
    p.beds.push_back({b.at("name"), b.at("scenario"), b.at("runs").get<std::vector<std::string>>()});
  return p;
}

}  // namespace rodpull::sweep

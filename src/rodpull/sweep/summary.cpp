#include "rodpull/sweep/summary.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/sweep/runner.hpp"

namespace rodpull::sweep {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void flatten(const json& j, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const json& v = it.value();
    if (v.is_object())
      flatten(v, key, out);
    else if (v.is_number_float())
      out[key] = fmt::format("{}", v.get<double>());
    else if (v.is_number())
      out[key] = v.dump();
    else if (v.is_boolean())
      out[key] = v.get<bool>() ? "true" : "false";
    else if (v.is_string())
      out[key] = v.get<std::string>();
    // Arrays (time series, profiles) belong in the run's own files, not in a table row.
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

Collected collect(const Plan& plan, const std::string& dir) {
  Collected c;
  std::vector<std::map<std::string, std::string>> results(plan.runs.size());
  std::vector<std::string> status(plan.runs.size());
  std::set<std::string> keys;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const std::string& name = plan.runs[i].name;
    if (run_finished(dir, name)) {
      std::ifstream in(fs::path(run_dir(dir, name)) / "result.json");
      json j;
      try {
        in >> j;
      } catch (const std::exception& e) {
        throw RunError(fmt::format("{}: unreadable result.json: {}", run_dir(dir, name), e.what()));
      }
      flatten(j, "", results[i]);
      for (const auto& [k, v] : results[i]) keys.insert(k);
      status[i] = "finished";
      ++c.finished;
    } else if (fs::exists(run_dir(dir, name))) {
      status[i] = "incomplete";
      ++c.incomplete;
    } else {
      status[i] = "not started";
      ++c.not_started;
    }
  }
  std::string out = "run,status";
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "," + std::string.
  for (const Axis& a : plan.axes) (out += ',') += csv_field(a.key);
  for (const std::string& k : keys) (out += ',') += csv_field(k);
  out += "\n";
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    out += plan.runs[i].name;
    out += ',';
    out += status[i];
    for (const Axis& a : plan.axes) {
      out += ',';
      out += csv_field(plan.runs[i].axis_values.at(a.key));
    }
    for (const std::string& k : keys) {
      auto it = results[i].find(k);
      out += ',';
      if (it != results[i].end()) out += csv_field(it->second);
    }
    out += "\n";
  }
  io::write_file_atomic((fs::path(dir) / "summary.csv").string(), out);
  return c;
}

}  // namespace rodpull::sweep

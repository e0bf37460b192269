#pragma once
/// \file The keys of result.json, declared once: name, unit and meaning. The table of
/// docs/outputs.md (`rodpull columns --result`) comes from this list, and a test holds every
/// run's result.json to it: a key written but not declared, or declared but never written, fails.
#include <span>
#include <string>
#include <vector>

namespace rodpull::run {

struct ResultKey {
  const char* names;  ///< one key, or several that share unit and meaning ("a, b"); `jam_static_*`: a family
  const char* unit;   ///< SI unit, "–" for counts, ratios and words
  const char* meaning;
};

/// Every row of the table, in the docs' order.
std::span<const ResultKey> result_keys();
/// Every key result.json holds, the families (`jam_static_*`, `jam_excess_*`) expanded as the
/// `jam_*` keys they repeat.
std::vector<std::string> result_key_names();
/// The Markdown table (key | unit | meaning) of docs/outputs.md.
std::string result_keys_markdown();

}  // namespace rodpull::run

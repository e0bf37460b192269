#pragma once
/// \file Every scenario key, declared once: name, type, default, allowed range, unit, help and
/// the open choice of docs/physics.md §6 it settles. Parsing, validation, `rodpull scenario`,
/// `rodpull check` and docs/scenario.md are all generated from this table.
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace rodpull::scenario {

enum class KeyType { real, integer, boolean, text };

struct KeySpec {
  std::string path;  ///< "section.key"
  KeyType type;
  double def_number = 0.0;           ///< default for real/integer/boolean (0/1)
  std::string def_text;              ///< default for text
  double min = 0.0, max = 0.0;       ///< allowed range for numbers (inclusive unless open)
  bool min_open = false;             ///< exclude min itself
  std::vector<std::string> choices;  ///< allowed values for text
  std::string unit;
  std::string help;
  std::string settles;  ///< which open choice of docs/physics.md §6 this key settles, if any
};

/// The table of keys, in the order they are documented and printed.
const std::vector<KeySpec>& key_table();
/// The key of that path, or nullptr.
const KeySpec* find_key(const std::string& path);
/// The closest key path by edit distance (for "did you mean").
std::string nearest_key(const std::string& path);

/// Levenshtein distance (key and subcommand suggestions).
std::size_t edit_distance(const std::string& a, const std::string& b);

/// For a length [m] far above its typical size that would be typical in millimetres (1.6 typed
/// for a 1.6 mm grain): " (lengths are in metres: 1.6 mm is 0.0016 m)"; otherwise "".
std::string millimetre_hint(double value_m, double typical_m);

using Value = std::variant<double, long long, bool, std::string>;

/// A resolved scenario: every key of the table with its value (defaults filled in).
class Values {
 public:
  Values();  ///< all defaults
  [[nodiscard]] double real(const std::string& path) const;
  [[nodiscard]] long long integer(const std::string& path) const;
  [[nodiscard]] bool flag(const std::string& path) const;
  [[nodiscard]] const std::string& text(const std::string& path) const;
  [[nodiscard]] bool was_set(const std::string& path) const { return set_.count(path) > 0; }
  /// Set from a string as in `--set key=value`; validated; `origin` names where it came from.
  void set_from_string(const std::string& path, const std::string& value, const std::string& origin);
  /// Set a typed value; validated against the table.
  void set(const std::string& path, const Value& v, const std::string& origin);
  [[nodiscard]] const std::map<std::string, Value>& all() const { return values_; }

 private:
  std::map<std::string, Value> values_;
  std::map<std::string, bool> set_;
};

/// Parse TOML text (source names the file for messages), then apply `overrides` ("key=value").
/// Throws InputError naming file, key, value and the allowed range for every problem.
Values parse(const std::string& toml_text, const std::string& source, const std::vector<std::string>& overrides = {});
/// Read and parse a scenario file.
Values parse_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// TOML text of the values, every key, with comments (unit, range, help) when asked.
std::string render(const Values& v, bool comments);
/// Markdown reference of every key (docs/scenario.md).
std::string markdown_reference();
/// A value as TOML text (numbers in shortest round-trip form).
std::string render_value(const Value& v);
/// Human text of a key's allowed range, e.g. "(0, 1] m" or "one of: speed, force".
std::string allowed_range(const KeySpec& k);

}  // namespace rodpull::scenario

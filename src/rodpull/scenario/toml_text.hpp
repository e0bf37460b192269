#pragma once
/// \file TOML text to a table, with syntax errors reported as InputError naming file, line
/// and column (scenario files and sweep files alike).
#include <string>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "rodpull/core/error.hpp"

namespace rodpull::scenario {

inline toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

}  // namespace rodpull::scenario

#pragma once
/// \file Subcommand registration: each app/cmd_*.cpp adds one subcommand to the CLI.
#include <CLI/CLI.hpp>

namespace rodpull::app {

/// Adds `demo`: a settling bed around the rod (engine demonstration).
void register_demo(CLI::App& app);

}  // namespace rodpull::app

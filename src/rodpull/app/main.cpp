#include <cstdio>
#include <exception>
#include <string>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "rodpull/app/commands.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/scenario/keys.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rodpull: DEM workbench for the friction of a rod withdrawn from a granular layer"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", fmt::format("rodpull {} (commit {}, {})", rodpull::version(), rodpull::git_commit(),
                                                rodpull::compiler()));
  // Global, before or after the subcommand (fallthrough): how much goes to stdout. The run's
  // rodpull.log always gets every line.
  bool quiet = false, verbose = false;
  app.add_flag("--quiet,-q", quiet, "Only warnings, errors and the final summary on the terminal");
  app.add_flag("--verbose,-v", verbose, "Detail lines, and progress every 5 s instead of 30 s");
  app.fallthrough();
  app.parse_complete_callback([&] {
    if (quiet && verbose) throw CLI::ValidationError("--quiet, --verbose", "give one of them, not both");
    rodpull::log::set_verbosity(quiet     ? rodpull::log::Verbosity::quiet
                                : verbose ? rodpull::log::Verbosity::verbose
                                          : rodpull::log::Verbosity::normal);
  });
  rodpull::log::set_command_line(argc, argv);
  rodpull::app::register_experiment(app);
  rodpull::app::register_demo(app);
  rodpull::app::register_steady(app);
  rodpull::app::register_law(app);
  rodpull::app::register_report(app);
  rodpull::app::register_sweep(app);
  rodpull::app::register_lammps(app);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
  } catch (const CLI::ParseError& e) {
    // CLI11 uses exit code 0 for --help/--version; usage errors get rodpull's prefix, exit 1.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string hint;
    if (argc > 1 && argv[1][0] != '-') {
      const std::string given = argv[1];
      std::string best;
      std::size_t best_d = 4;  // at most 3 edits: a typo, not another word
      bool known = false;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        known = known || sub->get_name() == given;
        if (const std::size_t d = rodpull::scenario::edit_distance(given, sub->get_name()); d < best_d)
          best_d = d, best = sub->get_name();
      }
      if (!known)
        hint = best.empty() ? fmt::format(" ('{}' is not a subcommand)", given)
                            : fmt::format(" ('{}' is not a subcommand; did you mean '{}'?)", given, best);
    }
    fmt::print(stderr, "rodpull: error: {}{}\nRun with --help for more information.\n", e.what(), hint);
    return 1;
  } catch (const rodpull::InputError& e) {
    fmt::print(stderr, "rodpull: error: {}\n", e.what());
    return 1;
  } catch (const rodpull::RunError& e) {
    fmt::print(stderr, "rodpull: run failed: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "rodpull: run failed: {}\n", e.what());
    return 2;
  }
  return 0;
}

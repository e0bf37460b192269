#pragma once
/// \file The run log: every line a command reports, timestamped, on stdout and in the run
/// directory's rodpull.log (docs/outputs.md). Lines reported before the directory exists (a
/// packing calibration runs first) are kept and written when the file is attached, so the log
/// holds the whole command. Warnings go to stderr. Verbosity: --quiet keeps stdout to warnings
/// and the final summary, --verbose adds detail lines and progress every 5 s (30 s otherwise);
/// the file always gets detail and progress lines.
#include <string>

namespace rodpull::log {

enum class Verbosity { quiet, normal, verbose };

void set_verbosity(Verbosity v);
[[nodiscard]] Verbosity verbosity();

/// The command line, as typed (for the banner).
void set_command_line(int argc, char** argv);
[[nodiscard]] const std::string& command_line();

/// Append the log to `path` from now on, first the banner (version, commit, command line,
/// threads, host, start time) and the lines reported so far. Replaces an earlier file.
void attach(const std::string& path, int threads);
void detach();

/// A line to stdout (except --quiet) and the file.
void info(const std::string& line);
/// A line that --quiet keeps too: the summary of a command.
void summary(const std::string& line);
/// A line to stdout with --verbose only; the file always.
void detail(const std::string& line);
/// "rodpull: warning: ..." to stderr and the file.
void warning(const std::string& line);

/// Progress of a long phase: on a terminal one live line on stderr, rewritten in place at most
/// twice a second; otherwise (and always in the file) a timestamped line every 30 s (5 s with
/// --verbose). `last` ends the phase: its line is always written.
void progress(const std::string& line, bool last);

/// ISO-8601 UTC time of now, to the second ("2026-12-24T01:50:12Z").
[[nodiscard]] std::string utc_time();

/// Seconds since the process started logging (the first call into this module).
[[nodiscard]] double elapsed_s();

}  // namespace rodpull::log

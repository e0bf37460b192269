#pragma once
/// \file Safe file output: every file is written to a temporary beside it and renamed, so a
/// reader (or a crash) never sees half a file; output directories are never silently replaced.
#include <string>

namespace rodpull::io {

/// Write `content` to `path` atomically (temporary + rename).
void write_file_atomic(const std::string& path, const std::string& content);

/// Create the output directory `dir`. If it exists: without `force`, InputError (exit 1); with
/// `force`, the old directory is renamed to `dir.replaced-<UTC time>` — never deleted — and the
/// new name is returned in `*moved_to`.
void create_output_dir(const std::string& dir, bool force, std::string* moved_to = nullptr);

/// One writer per run directory: an exclusive lock (flock) on DIR/.rodpull.lock, held until the
/// process ends (or `release_run_lock`). A second writer — a `resume` of a run still going, two
/// resumes at once — is refused at once with InputError naming the holder's pid (before, the
/// two interleaved rows in timeseries.csv and could leave the run unrecoverable). The lock
/// dies with its process, so a killed run never leaves a stale one.
void lock_run_dir(const std::string& dir);
/// Let go of the lock this process holds on `dir` (tests; a command's lock lasts its process).
void release_run_lock(const std::string& dir);

/// ISO-8601 UTC time of now.
std::string utc_now();

/// Peak resident set size of this process [bytes] (VmHWM), 0 if unknown.
long long peak_rss_bytes();

}  // namespace rodpull::io

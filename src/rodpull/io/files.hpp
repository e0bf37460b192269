#pragma once
/// \file Safe file output: every file is written to a temporary beside it and renamed, so a
/// reader (or a crash) never sees half a file; output directories are never silently replaced.
#include <string>

namespace rodpull::io {

/// Write `content` to `path` atomically and durably: a temporary beside it, fsync, rename, fsync
/// of the directory. On any error the temporary is removed, the previous file (if any) stays
/// as it was, and RunError gives the system's reason ("No space left on device").
void write_file_atomic(const std::string& path, const std::string& content);

/// Create the output directory `dir`. If it exists: without `force`, InputError (exit 1); with
/// `force`, the old directory is renamed to `dir.replaced-<UTC time>` — never deleted — and the
/// new name is returned in `*moved_to`.
void create_output_dir(const std::string& dir, bool force, std::string* moved_to = nullptr);
/// InputError (exit 1, the reason named) for an output path that can never become a directory:
/// empty, a dangling link, a name over 255 bytes. create_output_dir calls it first.
void validate_output_path(const std::string& dir);

/// One writer per run directory: an exclusive lock (flock) on DIR/.rodpull.lock, held until the
/// process ends (or `release_run_lock`). A second writer — a `resume` of a run still going, two
/// resumes at once — is refused at once with InputError naming the holder's pid (before, the
/// two interleaved rows in timeseries.csv and could leave the run unrecoverable). The lock
/// dies with its process, so a killed run never leaves a stale one.
void lock_run_dir(const std::string& dir);
/// Let go of the lock this process holds on `dir` (tests; a command's lock lasts its process).
void release_run_lock(const std::string& dir);

/// A file written by appending (timeseries.csv, the dumps): buffered writes whose errors are
/// RunError with the system's reason ("No space left on device"), and a destructor that never
/// throws (an error while unwinding from another one ended the process with std::terminate).
class AppendFile {
 public:
  /// Open for writing; `truncate` empties it first, else writes go at its end.
  AppendFile(const std::string& path, bool truncate);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void write(const std::string& text);  ///< buffered; written out past 1 MiB or on flush
  void flush();                         ///< every buffered byte to the file (not fsync)
  void close();                         ///< flush, then close; errors reported
 private:
  std::string path_, buffer_;
  int fd_ = -1;
};

/// ISO-8601 UTC time of now.
std::string utc_now();

/// Peak resident set size of this process [bytes] (VmHWM), 0 if unknown.
long long peak_rss_bytes();

}  // namespace rodpull::io

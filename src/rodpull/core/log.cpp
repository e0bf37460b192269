#include "rodpull/core/log.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

#include "rodpull/core/version.hpp"

namespace rodpull::log {
namespace {

using Clock = std::chrono::steady_clock;

struct State {
  std::mutex mutex;
  Verbosity verbosity = Verbosity::normal;
  std::string command;
  std::string pending;  ///< file lines reported before a file was attached
  std::FILE* file = nullptr;
  Clock::time_point t0 = Clock::now(), last_line = Clock::time_point{}, last_live = Clock::time_point{};
  bool live_open = false;  ///< a live line on the terminal waits for its newline
  bool tty = ::isatty(STDERR_FILENO) != 0;
};

State& state() {
  static State s;
  return s;
}

std::string utc_stamp() { return utc_time(); }

/// "[time] " + text + newline, built by appending (GCC 12 warns falsely, -Wrestrict, on a
/// literal + std::string).
std::string stamped(const std::string& text) {
  std::string s = "[";
  s += utc_stamp();
  s += "] ";
  s += text;
  s += '\n';
  return s;
}

/// A live progress line ends before any other line is printed.
void end_live(State& s) {
  if (s.live_open) {
    std::fputc('\n', stderr);
    s.live_open = false;
  }
}

void to_file(State& s, const std::string& stamped) {
  if (s.file != nullptr) {
    std::fputs(stamped.c_str(), s.file);
    std::fflush(s.file);
  } else {
    s.pending += stamped;
  }
}

void emit(const std::string& line, bool to_stdout) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  const std::string text = stamped(line);
  to_file(s, text);
  if (to_stdout) {
    end_live(s);
    std::fputs(text.c_str(), stdout);
    std::fflush(stdout);
  }
}

}  // namespace

void set_verbosity(Verbosity v) { state().verbosity = v; }
Verbosity verbosity() { return state().verbosity; }

void set_command_line(int argc, char** argv) {
  std::string c;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.find_first_of(" \t'\"$") != std::string::npos) a = "'" + a + "'";
    c += (i ? " " : "") + a;
  }
  state().command = c;
}
const std::string& command_line() { return state().command; }

void attach(const std::string& path, int threads) {
  State& s = state();
  {
    const std::lock_guard<std::mutex> lock(s.mutex);
    if (s.file != nullptr) std::fclose(s.file);
    s.file = std::fopen(path.c_str(), "a");
    if (s.file == nullptr) return;  // a log that cannot be written never stops a run
  }
  char host[256] = "unknown";
  ::gethostname(host, sizeof host - 1);
  const std::string banner = std::string("rodpull ") + version() + " (commit " + git_commit() + ", " + compiler() +
                             ") | " + s.command + " | threads " + std::to_string(threads) + " | host " + host +
                             " | started " + utc_stamp();
  const std::lock_guard<std::mutex> lock(s.mutex);
  std::fputs(stamped(banner).c_str(), s.file);
  std::fputs(s.pending.c_str(), s.file);
  s.pending.clear();
  std::fflush(s.file);
}

void detach() {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (s.file != nullptr) std::fclose(s.file);
  s.file = nullptr;
}

void info(const std::string& line) { emit(line, state().verbosity != Verbosity::quiet); }
void summary(const std::string& line) { emit(line, true); }
void detail(const std::string& line) { emit(line, state().verbosity == Verbosity::verbose); }

void warning(const std::string& line) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  to_file(s, stamped("warning: " + line));
  end_live(s);
  std::fprintf(stderr, "rodpull: warning: %s\n", line.c_str());
}

void progress(const std::string& line, bool last) {
  State& s = state();
  const auto now = Clock::now();
  const double every = s.verbosity == Verbosity::verbose ? 5.0 : 30.0;
  const bool due = last || std::chrono::duration<double>(now - s.last_line).count() >= every;
  if (s.tty && s.verbosity != Verbosity::quiet) {
    const std::lock_guard<std::mutex> lock(s.mutex);
    if (last || std::chrono::duration<double>(now - s.last_live).count() >= 0.5) {
      std::fprintf(stderr, "\r%-110s", line.c_str());
      s.live_open = true;
      s.last_live = now;
      if (last) end_live(s);
    }
  }
  if (!due) return;
  s.last_line = now;
  emit(line, !s.tty && s.verbosity != Verbosity::quiet);
}

std::string utc_time() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double elapsed_s() { return std::chrono::duration<double>(Clock::now() - state().t0).count(); }

}  // namespace rodpull::log

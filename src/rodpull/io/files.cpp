#include "rodpull/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"

namespace rodpull::io {

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = fmt::format("{}.tmp-{}", path, ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError(fmt::format("cannot write {}", tmp));
    out << content;
    out.flush();
    if (!out) throw RunError(fmt::format("write failed: {}", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RunError(fmt::format("cannot rename {} to {}: {}", tmp, path, ec.message()));
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

/// The locks this process holds, by directory: their descriptors stay open to keep them.
std::map<std::string, int>& held_locks() {
  static std::map<std::string, int> locks;
  return locks;
}

}  // namespace

void lock_run_dir(const std::string& dir) {
  const std::string key = std::filesystem::weakly_canonical(dir).string();
  if (held_locks().count(key) != 0) return;
  const std::string path = (std::filesystem::path(dir) / ".rodpull.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    const std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "unknown";
    if (err == EWOULDBLOCK)
      throw InputError(fmt::format("{}: another rodpull (pid {}) is writing this run directory; wait for it to end "
                                   "(or stop it: it checkpoints on SIGTERM), then run the command again",
                                   dir, pid.substr(0, pid.find('\n'))));
    throw RunError(fmt::format("cannot lock {}: {}", path, std::strerror(err)));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The pid is only for the message of a refused writer; the lock holds without it.
  }
  held_locks()[key] = fd;
}

void release_run_lock(const std::string& dir) {
  const std::string key = std::filesystem::weakly_canonical(dir).string();
  const auto it = held_locks().find(key);
  if (it == held_locks().end()) return;
  ::close(it->second);
  held_locks().erase(it);
}

void create_output_dir(const std::string& dir, bool force, std::string* moved_to) {
  namespace fs = std::filesystem;
  if (fs::exists(dir)) {
    if (!force)
      throw InputError(fmt::format("--out: '{}' exists; nothing was written (pass --force to keep it as "
                                   "'{}.replaced-<time>' and write a new one)",
                                   dir, dir));
    std::string stamp = utc_now();
    for (char& c : stamp)
      if (c == ':') c = '-';
    std::string target = dir + ".replaced-" + stamp;
    for (int k = 1; fs::exists(target); ++k) target = fmt::format("{}.replaced-{}-{}", dir, stamp, k);
    fs::rename(dir, target);
    if (moved_to) *moved_to = target;
  }
  fs::create_directories(dir);
}

long long peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream ss(line.substr(6));
      long long kb = 0;
      ss >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

}  // namespace rodpull::io

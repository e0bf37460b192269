#include "rodpull/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"

namespace rodpull::io {

namespace {

/// Remove a failed temporary and throw RunError "cannot write PATH: REASON".
[[noreturn]] void fail_write(const std::string& tmp, const std::string& path, const std::string& reason) {
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  throw RunError(fmt::format("cannot write {}: {}", path, reason));
}

/// fsync of a file or directory by path; the errno text on failure, empty on success.
std::string sync_path(const std::string& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return std::strerror(errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  return rc == 0 ? std::string() : std::strerror(err);
}

/// The last steps of an atomic write: fsync `tmp`, rename it to `path`, fsync the directory; on
/// error remove `tmp` and throw RunError.
void commit_file(const std::string& tmp, const std::string& path) {
  if (const std::string e = sync_path(tmp, false); !e.empty()) fail_write(tmp, path, e);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail_write(tmp, path, std::strerror(errno));
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  // The rename itself is durable once the directory is: a power cut then keeps either file.
  if (const std::string e = sync_path(dir.empty() ? "." : dir.string(), true); !e.empty())
    throw RunError(fmt::format("cannot write {}: {} (syncing its directory)", path, e));
}

/// Write all of [data, data + size) to fd; the bytes written go in *done; the reason on failure,
/// empty on success.
std::string write_all(int fd, const char* data, std::size_t size, std::size_t* done) {
  *done = 0;
  while (*done < size) {
    const ssize_t n = ::write(fd, data + *done, size - *done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? std::strerror(errno) : "short write";
    *done += static_cast<std::size_t>(n);
  }
  return {};
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = fmt::format("{}.tmp-{}", path, ::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  std::size_t done = 0;
  if (const std::string e = write_all(fd, content.data(), content.size(), &done); !e.empty()) {
    ::close(fd);
    fail_write(tmp, path, e);
  }
  if (::close(fd) != 0) fail_write(tmp, path, std::strerror(errno));
  commit_file(tmp, path);
}

AppendFile::AppendFile(const std::string& path, bool truncate) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (truncate ? O_TRUNC : O_APPEND), 0644);
  if (fd_ < 0) throw RunError(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
}

AppendFile::~AppendFile() {
  try {
    close();
  } catch (...) {
    // Already unwinding or at the end of a failed run: the error that matters was reported.
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
}

void AppendFile::write(const std::string& text) {
  buffer_ += text;
  if (buffer_.size() > (1u << 20)) flush();
}

void AppendFile::flush() {
  std::size_t done = 0;
  if (const std::string e = write_all(fd_, buffer_.data(), buffer_.size(), &done); !e.empty()) {
    buffer_.erase(0, done);
    throw RunError(fmt::format("cannot write {}: {}", path_, e));
  }
  buffer_.clear();
}

void AppendFile::close() {
  if (fd_ < 0) return;
  flush();
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) throw RunError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
}

std::string utc_now() { return log::utc_time(); }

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
      throw InputError(
          fmt::format("{}: another rodpull (pid {}) is writing this run directory; wait for it to end "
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

void validate_output_path(const std::string& dir) {
  namespace fs = std::filesystem;
  // A path that cannot become a directory is bad input (exit 1), named with the system's reason.
  if (dir.empty()) throw InputError("--out: an empty path; allowed: a directory path that does not exist yet");
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(dir, ec)) && !fs::exists(dir, ec))
    throw InputError(
        fmt::format("--out: '{}' is a dangling symbolic link; allowed: a directory path that does not "
                    "exist yet",
                    dir));
  for (const auto& part : fs::path(dir))
    if (part.string().size() > 255)
      throw InputError(fmt::format("--out: '{}': a name of {} bytes; allowed: names of at most 255 bytes", dir,
                                   part.string().size()));
}

void create_output_dir(const std::string& dir, bool force, std::string* moved_to) {
  namespace fs = std::filesystem;
  validate_output_path(dir);
  std::error_code ec;
  if (fs::exists(dir)) {
    if (!force)
      throw InputError(
          fmt::format("--out: '{}' exists; nothing was written (pass --force to keep it as "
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
  fs::create_directories(dir, ec);
  if (ec)
    throw InputError(
        fmt::format("--out: cannot create '{}': {}; allowed: a directory path that can be created", dir, ec.message()));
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

#include "rodpull/io/files.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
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

#pragma once
// Scratch paths unique to this test process: suites of several build trees (or repeated
// ctest runs) on one machine must not delete each other's files.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace rodpull::test {

inline std::filesystem::path scratch_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
}

/// Writes `text` to a file of this process's scratch space and returns its path.
inline std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const std::filesystem::path p = scratch_path(name);
  std::ofstream(p) << text;
  return p;
}

/// Removes a scratch folder when it goes out of scope (held as a static: at program exit).
struct ScratchCleanup {
  std::filesystem::path dir;
  ~ScratchCleanup() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

}  // namespace rodpull::test

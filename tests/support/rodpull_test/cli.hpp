#pragma once
// Runs the built rodpull binary (RODPULL_BINARY) and captures its exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace rodpull::test {

struct CliOutcome {
  int rc;
  std::string output;
};

inline CliOutcome run_cli(const std::string& args) {
  FILE* pipe = popen((std::string(RODPULL_BINARY) + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  return {WEXITSTATUS(pclose(pipe)), out};
}

}  // namespace rodpull::test

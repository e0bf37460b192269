#include "rodpull/io/lammps/log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "rodpull/core/error.hpp"

namespace rodpull::io {

LammpsLog read_lammps_log(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot open LAMMPS log " + file.string() + ": " + std::strerror(errno));
  LammpsLog log;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      first = false;
      if (line.rfind("LAMMPS (", 0) != 0)
        throw InputError(file.string() + " is not a LAMMPS log (its first line does not start with 'LAMMPS (')");
      const auto close = line.rfind(')');
      log.version = line.substr(8, close == std::string::npos ? std::string::npos : close - 8);
      continue;
    }
    if (line.rfind("RODPULL: ", 0) == 0) {
      log.markers.push_back(line.substr(9));
    } else if (line.rfind("Loop time of ", 0) == 0) {
      // "Loop time of T on P procs for N steps with M atoms"
      LammpsRun r;
      double t = 0.0;
      int p = 0;
      unsigned long long n = 0, m = 0;
      if (std::sscanf(line.c_str(), "Loop time of %lf on %d procs for %llu steps with %llu atoms", &t, &p, &n, &m) ==
          4) {
        r.loop_time_s = t, r.procs = p, r.steps = n, r.atoms = m;
        r.after_marker = log.markers.size();
        log.runs.push_back(r);
      }
    } else if (line.rfind("Neighbor list builds = ", 0) == 0) {
      if (!log.runs.empty()) log.runs.back().neighbor_builds = std::stoll(line.substr(23));
    } else if (line.rfind("Total wall time: ", 0) == 0) {
      int h = 0, mi = 0, s = 0;
      if (std::sscanf(line.c_str() + 17, "%d:%d:%d", &h, &mi, &s) == 3) log.total_wall_s = 3600.0 * h + 60.0 * mi + s;
    } else if (line.rfind("ERROR", 0) == 0) {
      log.errors.push_back(line);
    }
  }
  if (first) throw InputError(file.string() + " is empty, not a LAMMPS log");
  return log;
}

std::vector<std::string> marker_values(const LammpsLog& log, const std::string& key) {
  for (auto it = log.markers.rbegin(); it != log.markers.rend(); ++it) {
    std::istringstream s(*it);
    std::string k;
    if (!(s >> k) || k != key) continue;
    std::vector<std::string> out;
    for (std::string w; s >> w;) out.push_back(w);
    return out;
  }
  return {};
}

}  // namespace rodpull::io

#pragma once
/// \file What rodpull reads from a LAMMPS log (`log.lammps`): the version, each `run`'s loop time,
/// processor count, steps, atoms and neighbour-list builds, the total wall time, and the
/// `RODPULL: key value ...` lines that rodpull's decks print.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rodpull::io {

struct LammpsRun {
  double loop_time_s = 0.0;
  int procs = 0;
  std::uint64_t steps = 0;
  std::uint64_t atoms = 0;
  long long neighbor_builds = -1;  ///< -1: not printed
  std::size_t after_marker = 0;    ///< number of RODPULL lines printed before this run
};

struct LammpsLog {
  std::string version;  ///< e.g. "29 Sep 2021 - Update 2"
  std::vector<LammpsRun> runs;
  std::vector<std::string> markers;  ///< text after "RODPULL: ", in order
  double total_wall_s = -1.0;        ///< "Total wall time" (-1: the run did not finish)
  std::vector<std::string> errors;   ///< lines starting with "ERROR"
};

/// Parse a log. Throws InputError when the file cannot be read or is not a LAMMPS log.
LammpsLog read_lammps_log(const std::filesystem::path& file);

/// The words after "RODPULL: KEY " of the last marker with that key, or empty.
std::vector<std::string> marker_values(const LammpsLog& log, const std::string& key);

}  // namespace rodpull::io

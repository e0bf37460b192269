#pragma once
// Helpers of the peer tier: run the installed LAMMPS in a directory and read back what the
// decks of rodpull/io/lammps/deck write (per-atom dumps, the rod-force record).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "rodpull/core/particles.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull::peer {

/// True when `lmp` is on PATH.
inline bool lammps_available() { return std::system("command -v lmp >/dev/null 2>&1") == 0; }

inline const char* kMissingLammps =
    "LAMMPS (lmp) is not installed: the peer tier needs it. Run scripts/install-deps.sh "
    "(installs Debian's lammps package) and rerun.";

/// Runs `lmp -in deck` in `dir`; returns the exit status (0 on success).
inline int run_lammps(const std::filesystem::path& dir, const std::string& deck, const std::string& extra_args = "") {
  const std::string cmd = "cd '" + dir.string() + "' && lmp -in " + deck + " -log log.lammps -screen none " +
                          extra_args + " > lmp.out 2>&1";
  return std::system(cmd.c_str());
}

/// Runs `mpirun -np NP lmp -in deck` in `dir` (as root too, and on machines with fewer cores).
inline int run_lammps_mpi(const std::filesystem::path& dir, const std::string& deck, int np) {
  const std::string cmd = "cd '" + dir.string() + "' && mpirun --allow-run-as-root --oversubscribe -np " +
                          std::to_string(np) + " lmp -in " + deck + " -log log.lammps -screen none > lmp.out 2>&1";
  return std::system(cmd.c_str());
}

/// One atom of a dump written with the column order of LammpsDeckOptions.
struct DumpAtom {
  int type = 0;
  Vec3 x, v, f, omega, torque;
};

/// Atoms of a `dump custom` file, keyed by LAMMPS id.
inline std::map<std::uint64_t, DumpAtom> read_dump(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("missing LAMMPS dump " + file.string());
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("ITEM: ATOMS", 0) == 0) break;
  std::map<std::uint64_t, DumpAtom> out;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::uint64_t id;
    DumpAtom a;
    if (!(s >> id >> a.type >> a.x.x >> a.x.y >> a.x.z >> a.v.x >> a.v.y >> a.v.z >> a.f.x >> a.f.y >> a.f.z >>
          a.omega.x >> a.omega.y >> a.omega.z >> a.torque.x >> a.torque.y >> a.torque.z))
      throw std::runtime_error("bad dump line in " + file.string() + ": " + line);
    out[id] = a;
  }
  return out;
}

/// The rod-force record `step fx fy fz` [N], keyed by step.
inline std::map<std::uint64_t, Vec3> read_rod_force(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("missing LAMMPS rod-force record " + file.string());
  std::map<std::uint64_t, Vec3> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::uint64_t step;
    Vec3 f;
    if (s >> step >> f.x >> f.y >> f.z) out[step] = f;
  }
  return out;
}

}  // namespace rodpull::peer

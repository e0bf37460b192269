#pragma once
/// \file What the LAMMPS export and import share (internal to run/): the id shift between the two
/// codes, and the reading of the export's JSON manifest.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "rodpull/core/error.hpp"
#include "rodpull/core/particles.hpp"

namespace rodpull::run::lammps {

/// LAMMPS ids start at 1, rodpull's at 0: rodpull id = LAMMPS id - 1 everywhere (a uniform shift
/// keeps the order of every pair's ids, hence the orientation of its history), so rodpull's dumps
/// (which print id + 1) and LAMMPS's name each particle alike.
constexpr ParticleId kLammpsIdShift = 1;

inline void to_rodpull_ids(ParticleStore& p) {
  for (ParticleId& id : p.id) id -= kLammpsIdShift;
}

/// A JSON file of an export directory; InputError naming it when it cannot be read or parsed.
inline nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + path.string() + ": " + std::strerror(errno));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

}  // namespace rodpull::run::lammps

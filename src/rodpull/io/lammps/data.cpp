#include "rodpull/io/lammps/data.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "rodpull/core/error.hpp"

namespace rodpull {

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// Reads one data file and reports errors as "FILE:LINE: what".
class DataParser {
 public:
  explicit DataParser(const std::filesystem::path& file) : file_(file), in_(file) {
    if (!in_) throw InputError("cannot open LAMMPS data file " + file.string() + ": " + std::strerror(errno));
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_.string() + ":" + std::to_string(line_no_) + ": " + what);
  }

  /// Next line with its comment removed; false at the end. `comment` gets the text after '#'.
  bool next(std::string& text, std::string* comment = nullptr) {
    std::string raw;
    if (!std::getline(in_, raw)) return false;
    ++line_no_;
    const auto hash = raw.find('#');
    if (comment) *comment = hash == std::string::npos ? "" : raw.substr(hash + 1);
    text = hash == std::string::npos ? raw : raw.substr(0, hash);
    return true;
  }

  double number(const std::string& w) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || (errno == ERANGE && std::fabs(v) > 1.0)) fail("not a number: '" + w + "'");
    return v;  // LAMMPS writes subnormal numbers (e.g. 1.96826e-319): an underflow is read as is
  }

  long long integer(const std::string& w) const {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE) fail("not an integer: '" + w + "'");
    return v;
  }

  int line_no() const { return line_no_; }

 private:
  std::filesystem::path file_;
  std::ifstream in_;
  int line_no_ = 0;
};

bool is_section_header(const std::vector<std::string>& w) {
  return !w.empty() && std::isalpha(static_cast<unsigned char>(w[0][0]));
}

}  // namespace

LammpsData read_lammps_data(const std::filesystem::path& file) {
  DataParser in(file);
  LammpsData out;
  std::string text, comment;
  in.next(text);  // the first line is a title, always skipped (as LAMMPS does)

  long long natoms = -1;
  bool have_box[3] = {false, false, false};
  std::vector<std::string> w;
  // Header: until the first section keyword.
  while (in.next(text, &comment)) {
    w = split(text);
    if (w.empty()) continue;
    if (is_section_header(w)) break;
    if (w.size() == 2 && w[1] == "atoms") {
      natoms = in.integer(w[0]);
    } else if (w.size() == 3 && w[1] == "atom" && w[2] == "types") {
      const long long nt = in.integer(w[0]);
      if (nt < 1 || nt > 2) in.fail("expected 1 or 2 atom types (1 = grain, 2 = rod), got " + w[0]);
    } else if (w.size() == 4 && w[2].size() == 3 && w[3].size() == 3 && w[2][1] == 'l' && w[3][1] == 'h' &&
               w[2][0] == w[3][0] && w[2][0] >= 'x' && w[2][0] <= 'z') {
      const int axis = w[2][0] - 'x';
      const double lo = in.number(w[0]), hi = in.number(w[1]);
      if (!(hi > lo)) in.fail("empty box along " + w[2].substr(0, 1));
      (axis == 0 ? out.box.lo.x : axis == 1 ? out.box.lo.y : out.box.lo.z) = lo;
      (axis == 0 ? out.box.hi.x : axis == 1 ? out.box.hi.y : out.box.hi.z) = hi;
      have_box[axis] = true;
    } else if (w.size() == 6 && w[3] == "xy") {
      in.fail("triclinic boxes are not supported");
    } else if (w.size() >= 2 && in.integer(w[0]) == 0) {
      // "0 bonds" and the like: nothing to read.
    } else {
      in.fail("unsupported header line '" + text + "'");
    }
  }
  if (natoms < 0) in.fail("header has no 'N atoms' line");
  if (!have_box[0] || !have_box[1] || !have_box[2]) in.fail("header lacks a box (xlo xhi, ylo yhi, zlo zhi)");

  ParticleStore& p = out.particles;
  p.reserve(static_cast<std::size_t>(natoms));
  std::unordered_map<long long, std::size_t> index_of;
  bool have_atoms = false;
  // `w` holds the current section header; loop over sections.
  while (is_section_header(w)) {
    const std::string section = w[0];
    const int header_line = in.line_no();
    if (section == "Atoms") {
      // The style comment is optional; when present it must be sphere.
      const std::string style = split(comment).empty() ? "sphere" : split(comment)[0];
      if (style != "sphere") in.fail("atom style '" + style + "' is not supported (need sphere)");
      if (have_atoms) in.fail("second Atoms section");
      have_atoms = true;
    } else if (section == "Velocities") {
      if (!have_atoms) in.fail("Velocities before Atoms is not supported");
      out.has_velocities = true;
    } else {
      in.fail("unsupported section '" + section + "'");
    }
    long long count = 0;
    w.clear();
    while (in.next(text, &comment)) {
      w = split(text);
      if (w.empty()) continue;
      if (is_section_header(w)) break;
      ++count;
      if (section == "Atoms") {
        if (w.size() != 7 && w.size() != 10)
          in.fail("Atoms line needs 'id type diameter density x y z [ix iy iz]', got " + std::to_string(w.size()) +
                  " fields");
        const long long id = in.integer(w[0]);
        const long long type = in.integer(w[1]);
        const double diameter = in.number(w[2]), density = in.number(w[3]);
        if (id < 1 || id > std::numeric_limits<ParticleId>::max()) in.fail("atom id out of range");
        if (type != 1 && type != 2) in.fail("atom type must be 1 (grain) or 2 (rod), got " + w[1]);
        if (!(diameter > 0.0) || !(density > 0.0)) in.fail("diameter and density must be > 0");
        if (index_of.count(id)) in.fail("duplicate atom id " + w[0]);
        const double radius = 0.5 * diameter;
        const Vec3 x{in.number(w[4]), in.number(w[5]), in.number(w[6])};
        const bool rod = type == 2;
        index_of[id] = p.add_with_mass(static_cast<ParticleId>(id), rod ? Species::rod : Species::grain, radius,
                                       lammps_sphere_mass(radius, density), x, rod);
      } else {
        if (w.size() != 7) in.fail("Velocities line needs 'id vx vy vz wx wy wz'");
        const auto it = index_of.find(in.integer(w[0]));
        if (it == index_of.end()) in.fail("velocity for unknown atom id " + w[0]);
        p.v[it->second] = {in.number(w[1]), in.number(w[2]), in.number(w[3])};
        p.omega[it->second] = {in.number(w[4]), in.number(w[5]), in.number(w[6])};
      }
    }
    if (count != natoms) {
      throw InputError(file.string() + ":" + std::to_string(header_line) + ": section " + section + " has " +
                       std::to_string(count) + " lines, header says " + std::to_string(natoms) + " atoms");
    }
  }
  if (!have_atoms) in.fail("no Atoms section");
  return out;
}

LammpsBox enclosing_box(const ParticleStore& p, double margin, double extra_top) {
  LammpsBox b{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  if (p.size() == 0) return b;
  b.lo = b.hi = p.x[0];
  for (const Vec3& x : p.x) {
    b.lo = {std::min(b.lo.x, x.x), std::min(b.lo.y, x.y), std::min(b.lo.z, x.z)};
    b.hi = {std::max(b.hi.x, x.x), std::max(b.hi.y, x.y), std::max(b.hi.z, x.z)};
  }
  b.lo -= Vec3{margin, margin, margin};
  b.hi += Vec3{margin, margin, margin + extra_top};
  return b;
}

void write_lammps_data(const std::filesystem::path& file, const ParticleStore& p, const LammpsBox& box,
                       const std::string& title, ParticleId id_shift) {
  constexpr double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.x[i];
    if (x.x < box.lo.x || x.x > box.hi.x || x.y < box.lo.y || x.y > box.hi.y || x.z < box.lo.z || x.z > box.hi.z)
      throw InputError("particle id " + std::to_string(p.id[i]) + " lies outside the box of " + file.string());
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    if (static_cast<std::uint64_t>(p.id[i]) + id_shift == 0 ||
        static_cast<std::uint64_t>(p.id[i]) + id_shift > std::numeric_limits<ParticleId>::max())
      throw InputError("particle id " + std::to_string(p.id[i]) + " + shift " + std::to_string(id_shift) +
                       " is not a valid LAMMPS atom id (1 ... 2^32-1)");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(file.c_str(), "w"), &std::fclose);
  if (!f) throw RunError("cannot write LAMMPS data file " + file.string());
  std::FILE* o = f.get();
  std::fprintf(o, "LAMMPS data file: %s\n\n%zu atoms\n2 atom types\n\n", title.c_str(), p.size());
  std::fprintf(o, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\n", box.lo.x, box.hi.x, box.lo.y,
               box.hi.y, box.lo.z, box.hi.z);
  std::fprintf(o, "Atoms # sphere\n\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double density = p.mass[i] / (4.0 * pi / 3.0 * r * r * r);
    const int type = p.species[i] == Species::rod ? 2 : 1;
    std::fprintf(o, "%u %d %.17g %.17g %.17g %.17g %.17g 0 0 0\n", p.id[i] + id_shift, type, 2.0 * r, density, p.x[i].x,
                 p.x[i].y, p.x[i].z);
  }
  std::fprintf(o, "\nVelocities\n\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(o, "%u %.17g %.17g %.17g %.17g %.17g %.17g\n", p.id[i] + id_shift, p.v[i].x, p.v[i].y, p.v[i].z,
                 p.omega[i].x, p.omega[i].y, p.omega[i].z);
  if (std::ferror(o)) throw RunError("error writing LAMMPS data file " + file.string());
}

}  // namespace rodpull

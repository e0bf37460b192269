#include "rodpull/io/lammps/dump.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "rodpull/core/error.hpp"

namespace rodpull::io {

namespace {

/// Column indices of one frame's `ITEM: ATOMS` header.
struct Layout {
  int id = -1, type = -1, radius = -1, diameter = -1;
  std::array<int, 3> x{-1, -1, -1}, v{-1, -1, -1}, f{-1, -1, -1};
  std::array<int, 6> stress{-1, -1, -1, -1, -1, -1};
  std::vector<int> extra;
  std::size_t width = 0;
};

Layout layout_of(const std::vector<std::string>& names, const DumpColumns& c) {
  Layout l;
  l.width = names.size();
  l.extra.assign(c.extra.size(), -1);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    const int i = static_cast<int>(k);
    if (n == "id")
      l.id = i;
    else if (n == "type")
      l.type = i;
    else if (n == "radius")
      l.radius = i;
    else if (n == "diameter")
      l.diameter = i;
    for (int a = 0; a < 3; ++a) {
      if (n == std::string(1, static_cast<char>('x' + a))) l.x[a] = i;
      if (n == std::string("v") + static_cast<char>('x' + a)) l.v[a] = i;
      if (c.force_prefix == "fx" ? n == std::string("f") + static_cast<char>('x' + a)
                                 : n == c.force_prefix + "[" + std::to_string(a + 1) + "]")
        l.f[a] = i;
    }
    for (std::size_t e = 0; e < c.extra.size(); ++e)
      if (n == c.extra[e]) l.extra[e] = i;
    if (!c.stress_prefix.empty())
      for (int a = 0; a < 6; ++a)
        if (n == c.stress_prefix + "[" + std::to_string(a + 1) + "]") l.stress[a] = i;
  }
  return l;
}

}  // namespace

void for_each_dump_frame(const std::filesystem::path& file, const DumpColumns& columns,
                         const std::function<void(const ParticleFrame&)>& on_frame) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot open LAMMPS dump " + file.string() + ": " + std::strerror(errno));
  std::string line;
  long long line_no = 0;
  auto fail = [&](const std::string& what) {
    throw InputError(file.string() + ":" + std::to_string(line_no) + ": " + what);
  };
  auto next = [&](std::string& s) {
    if (!std::getline(in, s)) return false;
    ++line_no;
    return true;
  };
  auto number = [&](const std::string& w) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || (errno == ERANGE && std::fabs(v) > 1.0)) fail("not a number: '" + w + "'");
    return v;  // LAMMPS writes subnormal numbers (e.g. 1.96826e-319): an underflow is read as is
  };
  while (next(line)) {
    if (line.empty()) continue;
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) fail("expected 'ITEM: TIMESTEP', got '" + line + "'");
    ParticleFrame frame;
    if (!next(line)) fail("truncated frame");
    frame.step = static_cast<std::uint64_t>(std::strtoull(line.c_str(), nullptr, 10));
    if (!next(line) || line.rfind("ITEM: NUMBER OF ATOMS", 0) != 0) fail("expected 'ITEM: NUMBER OF ATOMS'");
    if (!next(line)) fail("truncated frame");
    const long long n = std::strtoll(line.c_str(), nullptr, 10);
    if (n < 0) fail("negative atom count");
    if (!next(line) || line.rfind("ITEM: BOX BOUNDS", 0) != 0) fail("expected 'ITEM: BOX BOUNDS'");
    for (int k = 0; k < 3; ++k)
      if (!next(line)) fail("truncated box");
    if (!next(line) || line.rfind("ITEM: ATOMS", 0) != 0) fail("expected 'ITEM: ATOMS'");
    std::vector<std::string> names;
    {
      std::istringstream s(line.substr(11));
      for (std::string w; s >> w;) names.push_back(w);
    }
    const Layout l = layout_of(names, columns);
    if (l.id < 0 || l.type < 0 || (l.radius < 0 && l.diameter < 0) || l.x[0] < 0 || l.x[1] < 0 || l.x[2] < 0)
      fail("the frame needs the columns id, type, radius (or diameter), x, y, z");
    const bool have_v = l.v[0] >= 0 && l.v[1] >= 0 && l.v[2] >= 0;
    const bool have_f = l.f[0] >= 0 && l.f[1] >= 0 && l.f[2] >= 0;
    if (!have_f)
      fail("no force columns (" +
           (columns.force_prefix == "fx" ? std::string("fx fy fz") : columns.force_prefix + "[1..3]") + ")");
    bool have_s = !columns.stress_prefix.empty();
    for (int a = 0; a < 6 && have_s; ++a) have_s = l.stress[a] >= 0;
    if (!columns.stress_prefix.empty() && !have_s) fail("no stress columns " + columns.stress_prefix + "[1..6]");
    for (std::size_t e = 0; e < columns.extra.size(); ++e)
      if (l.extra[e] < 0) fail("no column " + columns.extra[e]);
    ParticleStore& p = frame.particles;
    p.reserve(static_cast<std::size_t>(n));
    if (have_s) frame.stress_volume.reserve(static_cast<std::size_t>(n));
    std::vector<std::string> w;
    for (long long a = 0; a < n; ++a) {
      if (!next(line))
        fail("frame at step " + std::to_string(frame.step) + " ends after " + std::to_string(a) + " atoms");
      w.clear();
      std::istringstream s(line);
      for (std::string x; s >> x;) w.push_back(x);
      if (w.size() != l.width)
        fail("atom line has " + std::to_string(w.size()) + " fields, header " + std::to_string(l.width));
      const double id = number(w[l.id]);
      const double type = number(w[l.type]);
      if (type != 1.0 && type != 2.0) fail("atom type must be 1 (grain) or 2 (rod), got " + w[l.type]);
      if (!(id >= 1.0 && id <= 4294967295.0)) fail("atom id out of range: " + w[l.id]);
      const double r = l.radius >= 0 ? number(w[l.radius]) : 0.5 * number(w[l.diameter]);
      const bool rod = type == 2.0;
      const std::size_t i = p.add_with_mass(static_cast<ParticleId>(id), rod ? Species::rod : Species::grain, r, 0.0,
                                            {number(w[l.x[0]]), number(w[l.x[1]]), number(w[l.x[2]])}, rod);
      if (have_v) p.v[i] = {number(w[l.v[0]]), number(w[l.v[1]]), number(w[l.v[2]])};
      p.force[i] = {number(w[l.f[0]]), number(w[l.f[1]]), number(w[l.f[2]])};
      if (have_s) {
        std::array<double, 6> t{};
        for (int c = 0; c < 6; ++c) t[c] = number(w[l.stress[c]]);
        frame.stress_volume.push_back(t);
      }
      for (int e : l.extra) frame.extra.push_back(number(w[e]));
    }
    on_frame(frame);
  }
}

LocalDumpReader::LocalDumpReader(const std::filesystem::path& file) : file_(file), in_(file) {
  if (!in_) throw InputError("cannot open LAMMPS local dump " + file.string() + ": " + std::strerror(errno));
}

bool LocalDumpReader::next(LocalFrame& frame) {
  std::string line;
  auto fail = [&](const std::string& what) {
    throw InputError(file_.string() + ":" + std::to_string(line_no_) + ": " + what);
  };
  auto read = [&](std::string& s) {
    if (!std::getline(in_, s)) return false;
    ++line_no_;
    return true;
  };
  do {
    if (!read(line)) return false;
  } while (line.empty());
  if (line.rfind("ITEM: TIMESTEP", 0) != 0) fail("expected 'ITEM: TIMESTEP', got '" + line + "'");
  if (!read(line)) fail("truncated frame");
  frame.step = static_cast<std::uint64_t>(std::strtoull(line.c_str(), nullptr, 10));
  if (!read(line) || line.rfind("ITEM: NUMBER OF ENTRIES", 0) != 0) fail("expected 'ITEM: NUMBER OF ENTRIES'");
  if (!read(line)) fail("truncated frame");
  const long long n = std::strtoll(line.c_str(), nullptr, 10);
  if (n < 0) fail("negative entry count");
  if (!read(line) || line.rfind("ITEM: BOX BOUNDS", 0) != 0) fail("expected 'ITEM: BOX BOUNDS'");
  for (int k = 0; k < 3; ++k)
    if (!read(line)) fail("truncated box");
  if (!read(line) || line.rfind("ITEM: ENTRIES", 0) != 0) fail("expected 'ITEM: ENTRIES'");
  frame.columns.clear();
  {
    std::istringstream s(line.substr(13));
    for (std::string w; s >> w;) frame.columns.push_back(w);
  }
  if (frame.columns.empty()) fail("no columns in 'ITEM: ENTRIES'");
  frame.values.clear();
  frame.values.reserve(static_cast<std::size_t>(n) * frame.columns.size());
  for (long long a = 0; a < n; ++a) {
    if (!read(line))
      fail("frame at step " + std::to_string(frame.step) + " ends after " + std::to_string(a) + " entries");
    const char* c = line.c_str();
    for (std::size_t k = 0; k < frame.columns.size(); ++k) {
      char* end = nullptr;
      const double v = std::strtod(c, &end);
      if (end == c) fail("entry line has fewer than " + std::to_string(frame.columns.size()) + " numbers");
      frame.values.push_back(v);
      c = end;
    }
    while (*c == ' ' || *c == '\t' || *c == '\r') ++c;
    if (*c != '\0') fail("entry line has more than " + std::to_string(frame.columns.size()) + " numbers");
  }
  return true;
}

std::vector<double> frame_pressure(const ParticleFrame& frame) {
  const ParticleStore& p = frame.particles;
  std::vector<double> out(p.size(), 0.0);
  if (frame.stress_volume.size() != p.size()) return out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& s = frame.stress_volume[i];
    const double r = p.radius[i];
    out[i] = -(s[0] + s[1] + s[2]) / (3.0 * (4.0 / 3.0 * std::numbers::pi * r * r * r));
  }
  return out;
}

}  // namespace rodpull::io

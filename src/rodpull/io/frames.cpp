#include "rodpull/io/frames.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/h5_attributes.hpp"
#include "rodpull/io/text_rows.hpp"

namespace fs = std::filesystem;

namespace rodpull::io {
namespace {

constexpr const char* kFrames = "frames";
constexpr const char* kContacts = "contacts";
constexpr const char* kCollection = "withdrawal.xdmf";

/// step-000000095000: zero-padded, so that a file listing sorts by step (Ovito's and ParaView's
/// file-sequence patterns too).
std::string stem(std::uint64_t step) { return fmt::format("step-{:012d}", step); }

/// The step of a file named by stem(), or -1.
long long step_of(const fs::path& p) {
  const std::string s = p.stem().string();
  if (s.size() != 17 || s.rfind("step-", 0) != 0) return -1;
  return std::stoll(s.substr(5));
}

/// The XDMF <Grid> of one frame, its data in `h5` (a path relative to the XDMF file).
std::string grid_xml(const std::string& h5, std::size_t n, const std::string& time_xml, const std::string& indent) {
  const auto item = [&](const char* ds, const std::string& dims, const char* type, int precision) {
    return fmt::format(
        "{0}    <DataItem Dimensions=\"{1}\" NumberType=\"{2}\" Precision=\"{3}\" Format=\"HDF\">{4}:/{5}"
        "</DataItem>\n",
        indent, dims, type, precision, h5, ds);
  };
  const std::string n1 = std::to_string(n), n3 = n1 + " 3", n9 = n1 + " 9";
  std::string x = fmt::format("{}<Grid Name=\"particles\" GridType=\"Uniform\">\n", indent) + time_xml;
  x += fmt::format("{}  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n", indent,
                   n);
  x += item("vertex", n1 + " 1", "UInt", 4) + indent + "  </Topology>\n";
  x += indent + "  <Geometry GeometryType=\"XYZ\">\n" + item("position", n3, "Float", 8) + indent + "  </Geometry>\n";
  struct Attr {
    const char *name, *kind, *type;
    int precision;
    const std::string* dims;
  };
  const Attr attrs[] = {{"id", "Scalar", "UInt", 4, &n1},        {"type", "Scalar", "UInt", 1, &n1},
                        {"radius", "Scalar", "Float", 8, &n1},   {"mass", "Scalar", "Float", 8, &n1},
                        {"velocity", "Vector", "Float", 8, &n3}, {"angular_velocity", "Vector", "Float", 8, &n3},
                        {"force", "Vector", "Float", 8, &n3},    {"torque", "Vector", "Float", 8, &n3},
                        {"stress", "Tensor", "Float", 8, &n9},   {"pressure", "Scalar", "Float", 8, &n1}};
  for (const Attr& a : attrs)
    x += fmt::format("{}  <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n", indent, a.name, a.kind) +
         item(a.name, *a.dims, a.type, a.precision) + indent + "  </Attribute>\n";
  return x + indent + "</Grid>\n";
}

constexpr const char* kXdmfHead = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
constexpr const char* kXdmfTail = "  </Domain>\n</Xdmf>\n";

/// One LAMMPS `dump local` frame of the touching pairs: the force on id1 from id2 [N], its
/// normal part along the line of centres and its tangential rest, and the overlap [m].
std::string contact_frame(const Simulation& sim, double container_radius) {
  const ParticleStore& p = sim.particles();
  const PairList& pl = sim.neighbors().pairs();
  double zmax = 0.0;
  for (const Vec3& x : p.x) zmax = std::max(zmax, x.z);
  const auto rows = [&](std::size_t begin, std::size_t end, std::string& out) {
    std::size_t written = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = pl.first[k], j = pl.second[k];
      if (p.kinematic[i] && p.kinematic[j]) continue;  // the rigid rod's own spheres
      const Vec3 d = p.x[i] - p.x[j];
      const double r = norm(d), overlap = p.radius[i] + p.radius[j] - r;
      if (overlap <= 0.0 || r == 0.0) continue;  // listed within the skin, not touching
      const Vec3 nrm = (1.0 / r) * d, f = pl.force[k];
      const Vec3 fn = dot(f, nrm) * nrm, ft = f - fn;
      // "{} {} {:.9e} x10": the columns of the ITEM line below.
      append_integer(out, p.id[i] + 1);
      out += ' ';
      append_integer(out, p.id[j] + 1);
      for (const double c : {f.x, f.y, f.z, fn.x, fn.y, fn.z, ft.x, ft.y, ft.z, overlap}) {
        out += ' ';
        append_scientific(out, c, 9);
      }
      out += '\n';
      ++written;
    }
    return written;
  };
  const Rows all = rows_in_parallel(pl.size(), rows);
  const std::size_t n = all.count;
  std::string head =
      fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: BOX BOUNDS ff ff ff\n", sim.step_count(), n);
  head += fmt::format("{:.9e} {:.9e}\n{:.9e} {:.9e}\n{:.9e} {:.9e}\n", -container_radius, container_radius,
                      -container_radius, container_radius, 0.0, zmax + 1e-3);
  return head + "ITEM: ENTRIES id1 id2 fx fy fz fnx fny fnz ftx fty ftz overlap\n" + all.text;
}

}  // namespace

FrameOutput::FrameOutput(fs::path dumps_dir, double container_radius, measure::StressOptions stress,
                         std::uint64_t origin_step)
    : dir_(std::move(dumps_dir)), container_radius_(container_radius), origin_step_(origin_step), stress_(stress) {}

void FrameOutput::remove_all() {
  fs::remove_all(dir_ / kFrames);
  fs::remove_all(dir_ / kContacts);
  fs::remove(dir_ / kCollection);
}

void FrameOutput::keep_until(std::uint64_t step) {
  for (const char* sub : {kFrames, kContacts}) {
    if (!fs::is_directory(dir_ / sub)) continue;
    std::vector<fs::path> later;
    for (const auto& e : fs::directory_iterator(dir_ / sub))
      if (const long long s = step_of(e.path()); s < 0 || static_cast<std::uint64_t>(s) > step)
        later.push_back(e.path());
    for (const fs::path& p : later) fs::remove(p);
  }
}

void FrameOutput::write(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const std::size_t n = p.size();
  const std::vector<measure::Tensor3> sigma = measure::particle_stress(sim, stress_);
  std::vector<double> pressure(n), stress(9 * n);
  for (std::size_t i = 0; i < n; ++i) {
    pressure[i] = sigma[i].pressure();
    std::copy(sigma[i].c.begin(), sigma[i].c.end(), stress.begin() + static_cast<std::ptrdiff_t>(9 * i));
  }
  {
    AppendFile text((dir_ / "withdrawal.dump").string(), false);
    write_dump_frame(text, sim.step_count(), p, pressure, container_radius_, DumpRotation::with);
    text.close();
  }
  fs::create_directories(dir_ / kContacts);
  fs::create_directories(dir_ / kFrames);
  const std::string name = stem(sim.step_count());
  write_file_atomic((dir_ / kContacts / (name + ".dump")).string(), contact_frame(sim, container_radius_));

  std::vector<std::uint32_t> id(n), vertex(n);
  std::vector<std::uint8_t> type(n);
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = p.id[i] + 1;  // as in the text dump (LAMMPS ids start at 1)
    vertex[i] = static_cast<std::uint32_t>(i);
    type[i] = p.species[i] == Species::rod ? 2 : 1;
  }
  const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  h5::MemoryFile file((dir_ / kFrames / (name + ".h5")).string(), fcpl);
  H5Pclose(fcpl);
  const hid_t f = file.id();
  h5::write_attr<std::uint64_t>(f, "step", sim.step_count());
  h5::write_attr<double>(f, "time_s", static_cast<double>(sim.step_count() - origin_step_) * sim.config().dt);
  h5::write_string_attr(f, "stress_split", measure::split_name(stress_.split));
  h5::write_dataset(f, "vertex", vertex.data(), n, 1, "1", "index of each particle (the XDMF Polyvertex topology)");
  h5::write_dataset(f, "id", id.data(), n, 1, "1", "particle id, as in the text dump (from 1)");
  h5::write_dataset(f, "type", type.data(), n, 1, "1", "1 grain, 2 rod sphere");
  h5::write_particle_state(f, p);
  h5::write_dataset(f, "stress", stress.data(), n, 9, "Pa",
                    "sigma_i of Eq. (3), (1/V_i) sum_j f_ij (x) r_ij, row-major xx xy xz yx ...; tension positive");
  h5::write_dataset(f, "pressure", pressure.data(), n, 1, "Pa", "P_i = -tr(sigma_i)/3, positive in compression");
  write_file_atomic((dir_ / kFrames / (name + ".h5")).string(), file.image());
  write_file_atomic((dir_ / kFrames / (name + ".xdmf")).string(),
                    std::string(kXdmfHead) + grid_xml(name + ".h5", n, "", "    ") + kXdmfTail);
  write_collection(sim.config().dt, n);
}

void FrameOutput::write_collection(double dt, std::size_t particles) const {
  std::vector<std::pair<std::uint64_t, fs::path>> frames;
  for (const auto& e : fs::directory_iterator(dir_ / kFrames))
    if (e.path().extension() == ".h5")
      if (const long long s = step_of(e.path()); s >= 0) frames.emplace_back(static_cast<std::uint64_t>(s), e.path());
  std::sort(frames.begin(), frames.end());
  std::string x =
      std::string(kXdmfHead) + "    <Grid Name=\"withdrawal\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& [step, path] : frames) {
    const std::string time =
        fmt::format("        <Time Value=\"{:.17g}\"/>\n", static_cast<double>(step - origin_step_) * dt);
    x += grid_xml(std::string(kFrames) + "/" + path.filename().string(), particles, time, "      ");
  }
  x += "    </Grid>\n" + std::string(kXdmfTail);
  write_file_atomic((dir_ / kCollection).string(), x);
}

}  // namespace rodpull::io

#pragma once
/// \file HDF5 pieces shared by the state files (bed.h5, checkpoints), the frames and fields.h5:
/// the in-memory file, scalar attributes, and datasets with their unit and description.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/core/particles.hpp"

namespace rodpull::io::h5 {

/// An HDF5 file built in memory (the core driver, no backing store), then written to disk in
/// one piece by io::write_file_atomic: temporary, fsync, rename, fsync of the directory. HDF5
/// itself never writes to the disk, so a full disk cannot fail a write deep inside the library
/// and leave a file open that it would close again at exit (a crash in H5F__close_cb); the
/// error is the system's, and the previous file stays.
class MemoryFile {
 public:
  explicit MemoryFile(const std::string& name, hid_t fcpl = H5P_DEFAULT) : name_(name) {
    fapl_ = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl_, 1 << 20, 0);
    id_ = H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl, fapl_);
    if (id_ < 0) {
      H5Pclose(fapl_);
      throw RunError(fmt::format("cannot create {} in memory", name));
    }
  }
  ~MemoryFile() { close(); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  [[nodiscard]] hid_t id() const { return id_; }
  /// The file's bytes, then the file closed.
  std::string image() {
    H5Fflush(id_, H5F_SCOPE_LOCAL);
    const ssize_t n = H5Fget_file_image(id_, nullptr, 0);
    std::string bytes(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
    if (n <= 0 || H5Fget_file_image(id_, bytes.data(), bytes.size()) != n)
      throw RunError(fmt::format("cannot form the image of {}", name_));
    close();
    return bytes;
  }

 private:
  void close() {
    if (id_ >= 0) H5Fclose(id_);
    if (fapl_ >= 0) H5Pclose(fapl_);
    id_ = fapl_ = -1;
  }
  std::string name_;
  hid_t fapl_ = -1, id_ = -1;
};

template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
inline hid_t native_type<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
inline hid_t native_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

template <class T>
void write_attr(hid_t obj, const char* name, T v) {
  const hid_t as = H5Screate(H5S_SCALAR);
  const hid_t at = H5Acreate2(obj, name, native_type<T>(), as, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(at, native_type<T>(), &v);
  H5Aclose(at);
  H5Sclose(as);
}

/// `what` names the kind of file in the message ("rodpull state", "rodpull field state").
template <class T>
T read_attr(hid_t obj, const char* name, const std::string& path, const char* what) {
  const hid_t at = H5Aopen(obj, name, H5P_DEFAULT);
  if (at < 0) throw InputError(fmt::format("{}: not a {} (attribute '{}' missing)", path, what, name));
  T v{};
  H5Aread(at, native_type<T>(), &v);
  H5Aclose(at);
  return v;
}

inline void write_string_attr(hid_t obj, const char* name, const std::string& s) {
  const hid_t str = H5Tcopy(H5T_C_S1);
  H5Tset_size(str, s.size() + 1);
  const hid_t as = H5Screate(H5S_SCALAR);
  const hid_t at = H5Acreate2(obj, name, str, as, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(at, str, s.c_str());
  H5Aclose(at);
  H5Sclose(as);
  H5Tclose(str);
}

/// A dataset of `rows` x `cols` values (one-dimensional when cols is 1) with `unit` and
/// `description` attributes and no modification time, so that the same data always gives the
/// same bytes (a resumed run rewrites files an uninterrupted one wrote).
template <class T>
void write_dataset(hid_t loc, const char* name, const T* data, hsize_t rows, hsize_t cols, const char* unit,
                   const char* description) {
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(dcpl, 0);
  const hid_t ds = H5Dcreate2(loc, name, native_type<T>(), space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  H5Pclose(dcpl);
  if (rows > 0) H5Dwrite(ds, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  write_string_attr(ds, "unit", unit != nullptr ? unit : "1");
  write_string_attr(ds, "description", description);
  H5Dclose(ds);
  H5Sclose(space);
}

/// n x 3 doubles of 3-vectors (Vec3 is three packed doubles), as write_dataset.
template <class V>
void write_vectors(hid_t loc, const char* name, const std::vector<V>& v, const char* unit, const char* description) {
  static_assert(sizeof(V) == 3 * sizeof(double));
  write_dataset(loc, name, reinterpret_cast<const double*>(v.data()), v.size(), 3, unit, description);
}

/// The particles' own state, as the state files (/particles) and the viewers' frames both hold it:
/// radius, mass, position, velocity, angular velocity, force and torque.
inline void write_particle_state(hid_t loc, const ParticleStore& p) {
  const hsize_t n = p.size();
  write_dataset(loc, "radius", p.radius.data(), n, 1, "m", "sphere radius");
  write_dataset(loc, "mass", p.mass.data(), n, 1, "kg", "mass (the rod's spheres: as rod.mass_rule)");
  write_vectors(loc, "position", p.x, "m", "centre");
  write_vectors(loc, "velocity", p.v, "m/s", "velocity");
  write_vectors(loc, "angular_velocity", p.omega, "rad/s", "angular velocity");
  write_vectors(loc, "force", p.force, "N", "total force at the last evaluation (contacts, walls, gravity)");
  write_vectors(loc, "torque", p.torque, "N m", "total torque at the last evaluation");
}

}  // namespace rodpull::io::h5

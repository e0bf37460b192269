#pragma once
/// \file Scalar HDF5 attributes, shared by the state files (bed.h5, checkpoints) and fields.h5.
#include <hdf5.h>

#include <cstdint>
#include <string>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"

namespace rodpull::io::h5 {

template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
inline hid_t native_type<std::uint64_t>() { return H5T_NATIVE_UINT64; }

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

}  // namespace rodpull::io::h5

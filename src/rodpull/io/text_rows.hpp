#pragma once
/// \file Text frames formed fast. The particle and contact dumps are the one output of a pull
/// whose cost grows with the bed, not the run: a frame of the small bed (4,348 particles, ~160,000
/// numbers) took 18 ms with fmt's fixed-precision path, ~6 % of a 20,000-step pull's steps per
/// frame. Here numbers are written as printf's "%.Ne" (correctly rounded, the same text as fmt's
/// "{:.Ne}") through std::to_chars, and a frame's rows are formed by the run's threads in
/// chunks, joined in order: the same text whatever the threads.
#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <system_error>
#include <vector>

namespace rodpull::io {

/// x as printf's "%.{precision}e".
inline void append_scientific(std::string& out, double x, int precision) {
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific, precision);
  out.append(buf, r.ptr);
}

inline void append_integer(std::string& out, std::uint64_t v) {
  char buf[24];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// The rows of items [0, n) in order: rows(begin, end, out) appends those of [begin, end) to
/// out and returns how many it wrote (a frame may skip items). Chunks go to the threads of the
/// enclosing OpenMP setting; the text does not depend on their number.
struct Rows {
  std::string text;
  std::size_t count = 0;
};
template <class RowsOf>
Rows rows_in_parallel(std::size_t n, const RowsOf& rows) {
  constexpr std::size_t kChunk = 512;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<Rows> part(chunks);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t begin = c * kChunk, end = std::min(n, begin + kChunk);
    part[c].count = rows(begin, end, part[c].text);
  }
  Rows all;
  std::size_t size = 0;
  for (const Rows& r : part) size += r.text.size();
  all.text.reserve(size);
  for (const Rows& r : part) {
    all.text += r.text;
    all.count += r.count;
  }
  return all;
}

}  // namespace rodpull::io

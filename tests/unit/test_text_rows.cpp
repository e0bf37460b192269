// The text frames' number formatting and parallel rows, against printf (an independent
// formatter): the particle dump's bytes are what Ovito and LAMMPS's tools read.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rodpull/io/dump.hpp"
#include "rodpull/io/text_rows.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull {
namespace {

std::string printf_e(double x, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", precision, x);
  return buf;
}

TEST(TextRows, ScientificIsPrintfs) {
  std::vector<double> values{0.0,
                             -0.0,
                             1.0,
                             -1.0,
                             0.5,
                             9.9999999995e-5,
                             1.5e-323,
                             2.2250738585072014e-308,
                             std::numeric_limits<double>::max(),
                             1e300,
                             -7.25e-17,
                             123456789.0};
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  for (int k = 0; k < 20000; ++k) values.push_back(std::ldexp(mantissa(gen), exponent(gen)));
  for (const int precision : {6, 9, 12})
    for (const double x : values) {
      std::string s;
      io::append_scientific(s, x, precision);
      ASSERT_EQ(s, printf_e(x, precision)) << "precision " << precision;
    }
  std::string s;
  io::append_integer(s, 18446744073709551615ULL);
  EXPECT_EQ(s, "18446744073709551615");
}

TEST(TextRows, RowsInOrderWhateverTheThreads) {
  const std::size_t n = 5000;  // ten chunks, the last one partial
  const auto rows = [](std::size_t begin, std::size_t end, std::string& out) {
    std::size_t written = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (i % 7 == 3) continue;  // a frame may skip items
      io::append_integer(out, i);
      out += '\n';
      ++written;
    }
    return written;
  };
  std::string serial;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (i % 7 != 3) {
      serial += std::to_string(i);
      serial += '\n';
      ++count;
    }
  const int before = omp_get_max_threads();
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    const io::Rows r = io::rows_in_parallel(n, rows);
    EXPECT_EQ(r.text, serial) << threads << " threads";
    EXPECT_EQ(r.count, count) << threads << " threads";
  }
  omp_set_num_threads(before);
  EXPECT_EQ(io::rows_in_parallel(0, rows).count, 0u);
}

TEST(TextRows, DumpFrameLinesArePrintfs) {
  ParticleStore p;
  std::mt19937_64 gen(11);
  std::normal_distribution<double> g(0.0, 1e-3);
  for (int i = 0; i < 1300; ++i) {
    const std::size_t k = p.add(static_cast<ParticleId>(i * 3), i % 50 == 0 ? Species::rod : Species::grain,
                                7e-4 + 1e-5 * (i % 17), 2500.0, {g(gen), g(gen), 0.02 + g(gen)});
    p.v[k] = {g(gen), g(gen), g(gen)};
    p.force[k] = {g(gen), -g(gen), g(gen)};
    p.omega[k] = {g(gen) * 1e3, g(gen), -g(gen)};
    p.torque[k] = {g(gen) * 1e-9, g(gen), g(gen)};
  }
  std::vector<double> pressure(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) pressure[i] = 1e3 * static_cast<double>(i) - 7.0;
  const auto path = test::scratch_path("rodpull_test_text_rows") / "frame.dump";
  std::filesystem::create_directories(path.parent_path());
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  {
    io::AppendFile out(path.string(), true);
    io::write_dump_frame(out, 42, p, pressure, 0.01, io::DumpRotation::with);
    out.close();
  }
  omp_set_num_threads(before);
  std::ifstream in(path);
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(in, line);  // the header, through the ITEM: ATOMS line
  ASSERT_EQ(line.rfind("ITEM: ATOMS id type radius x y z", 0), 0u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(std::getline(in, line));
    std::ostringstream want;
    want << p.id[i] + 1 << (p.species[i] == Species::rod ? " 2 " : " 1 ") << printf_e(p.radius[i], 9);
    for (const double c : {p.x[i].x, p.x[i].y, p.x[i].z}) want << ' ' << printf_e(c, 12);
    for (const double c : {p.v[i].x, p.v[i].y, p.v[i].z, p.force[i].x, p.force[i].y, p.force[i].z, pressure[i],
                           p.omega[i].x, p.omega[i].y, p.omega[i].z, p.torque[i].x, p.torque[i].y, p.torque[i].z})
      want << ' ' << printf_e(c, 6);
    ASSERT_EQ(line, want.str()) << "particle " << i;
  }
  EXPECT_FALSE(std::getline(in, line));
}

}  // namespace
}  // namespace rodpull

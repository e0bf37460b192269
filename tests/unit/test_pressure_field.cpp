// The R_jam machinery (paper Eq. 4, physics.md §2.3) on synthetic pressure fields with a known
// crossing, the rod's N_jam integral on a synthetic rod, and the bounded block averages.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rodpull/measure/pressure_field.hpp"

namespace rodpull::measure {
namespace {

constexpr double mm = 1e-3;

/// Grains on rings: the same number of particles at every radius, so a radial window that lies
/// wholly inside the rings and is centred on a ring has mean radius exactly its centre.
struct SyntheticBed {
  ParticleStore p;
  std::vector<double> hydro, pulled;  ///< P_i of the static bed and during pulling [Pa]
};

/// Rings at r = 0.6 ... 15 mm every 0.1 mm, layers at depth 0.125 ... 19.875 mm every 0.25 mm
/// (never on a window edge). Static: P = P0 at every depth, so each layer weighs the same in a
/// window. Pulled: P = P0 (1 + A (r_c(z) - r)), so R_jam = A (<r_c> - <r>) over the window.
SyntheticBed synthetic_bed(double surface_z, double A, double (*r_c)(double)) {
  SyntheticBed b;
  ParticleId id = 0;
  for (int iz = 0; iz < 80; ++iz) {
    const double z = (0.125 + 0.25 * iz) * mm;
    for (int ir = 6; ir <= 150; ++ir) {
      const double r = ir * 0.1 * mm;
      for (int k = 0; k < 6; ++k) {
        const double phi = 2.0 * std::numbers::pi * (k + 0.5 * (ir % 2)) / 6.0;
        b.p.add(id++, Species::grain, 0.8 * mm, 2500, {r * std::cos(phi), r * std::sin(phi), surface_z - z});
        const double p0 = 1000.0;
        b.hydro.push_back(p0);
        b.pulled.push_back(p0 * (1.0 + A * (r_c(z) - r)));
      }
    }
  }
  return b;
}

FieldGrid paper_grid(double surface_z) {
  FieldGrid g;
  g.surface_z = surface_z;
  g.depth = windows_up_to(20 * mm, 1 * mm, 2 * mm);
  g.radial = windows_up_to(15 * mm, 1 * mm, 2.55 * mm);
  return g;
}

TEST(PressureField, WindowsOverlapAsThePapersAverages) {
  const Windows w = windows_up_to(10 * mm, 1 * mm, 2.55 * mm);
  EXPECT_EQ(w.count, 10u);
  EXPECT_DOUBLE_EQ(w.centre(0), 1 * mm);
  std::vector<std::size_t> hit;
  w.for_each_containing(4.2 * mm, [&](std::size_t k) { hit.push_back(k); });
  // |4.2 - c| <= 2.55 for c = 2 ... 6 mm
  ASSERT_EQ(hit.size(), 5u);
  EXPECT_EQ(hit.front(), 1u);
  EXPECT_EQ(hit.back(), 5u);
}

TEST(PressureField, JamRadiusIsTheKnownCrossingOfASyntheticField) {
  const double surface = 30 * mm, A = 200.0;  // R_jam = 0.2 at 1 mm inside the crossing
  // r_c grows with depth: 5.3 mm at z = 0 to 7.3 mm at z = 20 mm.
  auto r_c = [](double z) { return 5.3 * mm + 0.1 * z; };
  const SyntheticBed b = synthetic_bed(surface, A, r_c);
  const FieldGrid g = paper_grid(surface);
  const auto hydro = depth_profile(b.p, b.hydro, g).mean();
  const auto map = pressure_map(b.p, b.pulled, g).mean();
  const auto r_jam = jam_ratio(map, hydro, g.radial.count);
  const double buried = 14.0001 * mm;
  const JamRadius j = jam_radius(r_jam, g, buried);
  // Depth windows wholly inside [0, 14 mm]: centres 2 ... 12 mm.
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t kz = 0; kz < g.depth.count; ++kz) {
    const double zc = g.depth.centre(kz);
    if (zc < 2 * mm - 1e-12 || zc > 12 * mm + 1e-12) {
      EXPECT_EQ(j.status[kz], Crossing::excluded) << zc;
      continue;
    }
    ASSERT_EQ(j.status[kz], Crossing::found) << zc;
    // Layers are symmetric about zc, so the window mean of r_c(z) is r_c(zc); between window
    // centres R_jam is linear in r, so the interpolated crossing is exact.
    EXPECT_NEAR(j.crossing[kz], r_c(zc), 1e-9) << zc;
    sum += r_c(zc);
    sum2 += r_c(zc) * r_c(zc);
    ++n;
  }
  EXPECT_EQ(j.found, n);
  const double mean = sum / n;
  EXPECT_NEAR(j.mean, mean, 1e-9);
  EXPECT_NEAR(j.spread, std::sqrt((sum2 - n * mean * mean) / (n - 1)), 1e-9);
}

TEST(PressureField, ScanReportsMissingAndUnboundedZones) {
  FieldGrid g;
  g.depth = windows_up_to(3 * mm, 1 * mm, 0.5 * mm);
  g.radial = windows_up_to(4 * mm, 1 * mm, 0.5 * mm);
  const double nan = std::nan("");
  // depth 1: excess beyond the last window; depth 2: no excess; depth 3: crossing at 2.25 mm
  // (empty innermost window skipped).
  const std::vector<double> r = {0.5,  0.4, 0.3,  0.2,  //
                                 -0.1, 0.2, -0.3, 0.1,  //
                                 nan,  0.3, -0.1, -0.2};
  const JamRadius j = jam_radius(r, g, 10 * mm);
  EXPECT_EQ(j.status[0], Crossing::beyond);
  EXPECT_EQ(j.status[1], Crossing::no_excess);
  ASSERT_EQ(j.status[2], Crossing::found);
  EXPECT_NEAR(j.crossing[2], 2 * mm + 1 * mm * 0.3 / 0.4, 1e-12);
  EXPECT_EQ(j.found, 1u);
  EXPECT_EQ(j.beyond, 1u);
  EXPECT_EQ(j.no_excess, 1u);
  EXPECT_NEAR(j.mean, 2.75 * mm, 1e-12);
  EXPECT_EQ(j.spread, 0.0);
  // Censored: the zone of depth 1 reaches past the last window (centre 4 mm), so the depth-mean
  // radius is at least (2.75 + 4)/2 mm; the mean over the found depth alone is no headline.
  EXPECT_NEAR(j.censored_at[0], 4 * mm, 1e-12);
  EXPECT_TRUE(std::isnan(j.censored_at[2]));
  EXPECT_EQ(j.status_text, "lower_bound");
  EXPECT_NEAR(j.lower_bound, 0.5 * (2.75 + 4.0) * mm, 1e-12);
  const JamRadius none = jam_radius(std::vector<double>(12, 1.0), g, 10 * mm);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_EQ(none.status_text, "lower_bound");
  EXPECT_NEAR(none.lower_bound, 4 * mm, 1e-12);
  const JamRadius never = jam_radius(std::vector<double>(12, -1.0), g, 10 * mm);
  EXPECT_EQ(never.status_text, "none");
  EXPECT_TRUE(std::isnan(never.lower_bound));
}

TEST(PressureField, ARadiusAtTwoDepthsIsNoHeadline) {
  FieldGrid g;
  g.depth = windows_up_to(4 * mm, 1 * mm, 0.5 * mm);
  g.radial = windows_up_to(4 * mm, 1 * mm, 0.5 * mm);
  // Crossings at 1.5 mm and 2.5 mm at the first two depths, no excess at the others.
  std::vector<double> r = {0.1,  -0.1, -0.2, -0.3,  //
                           0.2,  0.1,  -0.1, -0.2,  //
                           -0.1, -0.1, -0.1, -0.1,  //
                           -0.1, -0.1, -0.1, -0.1};
  const JamRadius two = jam_radius(r, g, 10 * mm);
  EXPECT_EQ(two.found, 2u);
  EXPECT_EQ(two.status_text, "few_depths");
  EXPECT_NEAR(two.mean, 2.0 * mm, 1e-12);
  EXPECT_NEAR(two.standard_error, std::sqrt(0.5) * mm / std::sqrt(2.0), 1e-12);
  // A third depth with a crossing (at 3.5 mm) makes it a headline value.
  for (int k = 0; k < 3; ++k) r[8 + k] = 0.3 - 0.1 * k;
  r[11] = -0.1;
  const JamRadius three = jam_radius(r, g, 10 * mm);
  EXPECT_EQ(three.found, 3u);
  EXPECT_EQ(three.status_text, "measured");
  EXPECT_NEAR(three.mean, 2.5 * mm, 1e-12);
  EXPECT_NEAR(three.spread, 1.0 * mm, 1e-12);
  EXPECT_NEAR(three.standard_error, 1.0 * mm / std::sqrt(3.0), 1e-12);
}

TEST(PressureField, StaticBaselineIsSubtractedFromThePulledRatio) {
  // A static bed with stress locked in next to the rod, R_static = 0.3 (1 - r/3 mm), and a pull
  // that adds R_excess = 0.2 (1 - r/2 mm): R_jam crosses where the sum does (2.5 mm, found by
  // hand), the excess exactly at 2 mm.
  FieldGrid g;
  g.depth = windows_up_to(3 * mm, 1 * mm, 0.5 * mm);
  g.radial = windows_up_to(5 * mm, 0.5 * mm, 0.25 * mm);
  const std::size_t nz = g.depth.count, nr = g.radial.count;
  std::vector<double> hydro(nz), stat(nz * nr), pulled(nz * nr);
  for (std::size_t kz = 0; kz < nz; ++kz) {
    hydro[kz] = 100.0 * (kz + 1);
    for (std::size_t kr = 0; kr < nr; ++kr) {
      const double r = g.radial.centre(kr) / mm;
      stat[kz * nr + kr] = hydro[kz] * (1 + 0.3 * (1 - r / 3));
      pulled[kz * nr + kr] = hydro[kz] * (1 + 0.3 * (1 - r / 3) + 0.2 * (1 - r / 2));
    }
  }
  const auto r_jam = jam_ratio(pulled, hydro, nr);
  const auto r_static = jam_ratio(stat, hydro, nr);
  const auto excess = jam_excess(r_jam, r_static);
  for (std::size_t k = 0; k < nz * nr; ++k) EXPECT_NEAR(excess[k], 0.2 * (1 - g.radial.centre(k % nr) / mm / 2), 1e-12);
  const JamRadius pulled_j = jam_radius(r_jam, g, 10 * mm);
  const JamRadius static_j = jam_radius(r_static, g, 10 * mm);
  const JamRadius excess_j = jam_radius(excess, g, 10 * mm);
  ASSERT_EQ(excess_j.found, nz);
  EXPECT_EQ(excess_j.status_text, "measured");
  EXPECT_NEAR(excess_j.mean, 2.0 * mm, 1e-12);
  // R_jam alone: 0.3 + 0.2 - (0.1 + 0.1) r = 0 at r = 2.5 mm; R_static at 3 mm.
  EXPECT_NEAR(pulled_j.mean, 2.5 * mm, 1e-12);
  EXPECT_NEAR(static_j.mean, 3.0 * mm, 1e-12);
  // An empty window in either map leaves the excess undefined there.
  std::vector<double> holed = r_static;
  holed[1] = std::nan("");
  EXPECT_TRUE(std::isnan(jam_excess(r_jam, holed)[1]));
}

TEST(PressureField, NJamIntegratesTheRodPressureOverTheBuriedLength) {
  // A synthetic rod: rings every 0.25 mm from z = 2.1 mm (tip) to 12 mm, surface at 10 mm, so the
  // buried depth is 10 - (2.1 - 0.125) = 8.025 mm. P_rod(h') = c h' for the ring centres:
  // N_jam = sum over 1 mm bins of (mean P) pi D (width), the last bin 0.025 mm wide.
  ParticleStore p;
  ParticleId id = 0;
  const double surface = 10 * mm, c = 1e6, D = 1.125 * mm;
  std::vector<double> pressure;
  for (double z = 2.1 * mm; z < 12 * mm; z += 0.25 * mm)
    for (int k = 0; k < 11; ++k) {
      p.add(id++, Species::rod, 0.125 * mm, 2500,
            {0.4375 * mm * std::cos(k * 0.57), 0.4375 * mm * std::sin(k * 0.57), z}, true);
      pressure.push_back(std::max(0.0, c * (surface - z)));
    }
  RodBins bins{surface, 1 * mm, 9};
  const RodProfile rp = rod_profile(p, pressure, bins, D);
  EXPECT_NEAR(rp.buried_depth, 8.025 * mm, 1e-12);
  double want = 0;
  for (std::size_t k = 0; k < 9; ++k) {
    // ring depths inside bin k: the ring at z has depth 10 - z mm
    double sum = 0;
    int count = 0;
    for (double z = 2.1 * mm; z < 12 * mm; z += 0.25 * mm) {
      const double h = surface - z;
      if (h >= k * mm && h < (k + 1) * mm) {
        sum += c * h;
        ++count;
      }
    }
    if (count == 0) continue;
    const double width = std::min(1 * mm, 8.025 * mm - k * mm);
    want += sum / count * std::numbers::pi * D * width;
  }
  EXPECT_NEAR(rp.n_jam, want, 1e-12 * want);
  // The continuum limit: int_0^h c h' pi D dh' = c pi D h^2 / 2, to the bin discretisation.
  EXPECT_NEAR(rp.n_jam, c * std::numbers::pi * D * 8.025 * mm * 8.025 * mm / 2, 0.03 * rp.n_jam);
}

TEST(PressureField, BlockAveragesStayBoundedAndAverageWholeBlocks) {
  BlockAverage avg(2, 4);  // at most 8 blocks
  for (int t = 0; t < 100; ++t) avg.add(t, WindowSums{{double(t), 2.0 * t}, {1.0, 2.0}});
  EXPECT_LE(avg.blocks().size(), 8u);
  EXPECT_EQ(avg.frames_per_block(), 16u);
  std::size_t frames = 0;
  double first = 0, last = 0;
  const WindowSums w = avg.average(40, 99, &first, &last, &frames);
  // Blocks of 16 frames start at 0, 16, 32, 48, ...: the window takes frames 48 ... 99.
  EXPECT_EQ(first, 48);
  EXPECT_EQ(last, 99);
  EXPECT_EQ(frames, 52u);
  double mean_t = 0;
  for (int t = 48; t < 100; ++t) mean_t += t;
  mean_t /= 52;
  EXPECT_NEAR(w.mean()[0], mean_t, 1e-12);
  EXPECT_NEAR(w.mean()[1], mean_t, 1e-12);  // 2t over 2 counts
}

}  // namespace
}  // namespace rodpull::measure

// The Highway trial of issue 26: the kick-drift pass (engine/particle_passes.cpp) written once
// with Highway (libhwy-dev) and dispatched at run time to the widest target the CPU has, against
// the engine's hand-written AVX-512 body on the same inputs. Checks that both give the same bits
// (x, v, omega, the packed rows and the largest displacement), then times them interleaved.
//
//   rodpull_hwy_drift_bench [PARTICLES] [REPEATS]    (default 51546 particles, 41 repeats)
//
// Prints the Highway target chosen, each body's median time per particle and their ratio.
// Results: bench/ENGINE.md, "Highway".
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "hwy_drift_bench.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
//
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "rodpull/engine/particle_passes.hpp"

HWY_BEFORE_NAMESPACE();
namespace rodpull::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// drift_one on Lanes(d) particles at a time, the scalar pass's operations in its order (no
/// multiply-add: the file is compiled with -ffp-contract=off and every product is added apart).
Moved DriftHwy(const DriftPass& p, std::size_t begin, std::size_t end) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<std::uint64_t, decltype(d)> du;
  const hn::Rebind<std::uint32_t, decltype(d)> d32;
  const hn::Rebind<std::uint8_t, decltype(d)> d8;
  using V = hn::Vec<decltype(d)>;
  const std::size_t lanes = hn::Lanes(d);
  const V dt = hn::Set(d, p.dt);
  const V off_x = hn::Set(d, p.rod_offset.x), off_y = hn::Set(d, p.rod_offset.y), off_z = hn::Set(d, p.rod_offset.z);
  const V rod_vx = hn::Set(d, p.rod_velocity.x), rod_vy = hn::Set(d, p.rod_velocity.y),
          rod_vz = hn::Set(d, p.rod_velocity.z);
  V max_d2 = hn::Zero(d);
  std::size_t i = begin;
  for (; i + lanes <= end; i += lanes) {
    if (p.prefetch) {
      const std::size_t j = i + 8 * lanes;
      for (const Vec3* a : {p.x, p.v, p.omega, p.force, p.torque}) hwy::Prefetch(&a[j]);
      if (p.x_build != nullptr) hwy::Prefetch(&p.x_build[j]);
      for (const double* a : {p.kick_v, p.kick_omega, p.radius, p.mass}) hwy::Prefetch(&a[j]);
    }
    // The flags widened in two steps (Highway 1.0 promotes u8 to u32, u32 to u64).
    const auto flags = hn::PromoteTo(du, hn::PromoteTo(d32, hn::LoadU(d8, p.kinematic + i)));
    const auto rod = hn::RebindMask(d, hn::Ne(flags, hn::Zero(du)));
    const V kv = hn::LoadU(d, p.kick_v + i), kw = hn::LoadU(d, p.kick_omega + i);
    V x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz;
    hn::LoadInterleaved3(d, &p.x[i].x, x, y, z);
    hn::LoadInterleaved3(d, &p.v[i].x, vx, vy, vz);
    hn::LoadInterleaved3(d, &p.omega[i].x, wx, wy, wz);
    hn::LoadInterleaved3(d, &p.force[i].x, fx, fy, fz);
    hn::LoadInterleaved3(d, &p.torque[i].x, tx, ty, tz);
    // vi = v + (dt/2m) F; xi = x + dt vi; wi = omega + (dt/2I) T.
    V vix = hn::Add(vx, hn::Mul(fx, kv)), viy = hn::Add(vy, hn::Mul(fy, kv)), viz = hn::Add(vz, hn::Mul(fz, kv));
    V xix = hn::Add(x, hn::Mul(dt, vix)), xiy = hn::Add(y, hn::Mul(dt, viy)), xiz = hn::Add(z, hn::Mul(dt, viz));
    V wix = hn::Add(wx, hn::Mul(tx, kw)), wiy = hn::Add(wy, hn::Mul(ty, kw)), wiz = hn::Add(wz, hn::Mul(tz, kw));
    if (!hn::AllFalse(d, rod)) {
      V rx, ry, rz;
      hn::LoadInterleaved3(d, &p.x_ref[i].x, rx, ry, rz);
      xix = hn::IfThenElse(rod, hn::Add(rx, off_x), xix);
      xiy = hn::IfThenElse(rod, hn::Add(ry, off_y), xiy);
      xiz = hn::IfThenElse(rod, hn::Add(rz, off_z), xiz);
      vix = hn::IfThenElse(rod, rod_vx, vix);
      viy = hn::IfThenElse(rod, rod_vy, viy);
      viz = hn::IfThenElse(rod, rod_vz, viz);
      wix = hn::IfThenElse(rod, wx, wix);
      wiy = hn::IfThenElse(rod, wy, wiy);
      wiz = hn::IfThenElse(rod, wz, wiz);
    }
    hn::StoreInterleaved3(xix, xiy, xiz, d, &p.x[i].x);
    hn::StoreInterleaved3(vix, viy, viz, d, &p.v[i].x);
    hn::StoreInterleaved3(wix, wiy, wiz, d, &p.omega[i].x);
    if (p.x_build != nullptr) {
      V bx, by, bz;
      hn::LoadInterleaved3(d, &p.x_build[i].x, bx, by, bz);
      const V dx = hn::Sub(xix, bx), dy = hn::Sub(xiy, by), dz = hn::Sub(xiz, bz);
      max_d2 = hn::Max(hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz)), max_d2);
    }
    hn::StoreInterleaved4(xix, xiy, xiz, hn::LoadU(d, p.radius + i), d, &p.position_radius[i].a);
    hn::StoreInterleaved4(vix, viy, viz, hn::LoadU(d, p.mass + i), d, &p.velocity[i].a);
    hn::StoreInterleaved4(wix, wiy, wiz, hn::Zero(d), d, &p.spin[i].a);
  }
  Moved out;
  out.grains = hn::GetLane(hn::MaxOfLanes(d, max_d2));
  out.grains = std::max(out.grains, drift_particles_scalar(p, i, end));
  return out;
}

/// The target this copy was compiled for (the one the dispatch picked, when called through it).
std::int64_t TargetHere() { return HWY_TARGET; }

}  // namespace rodpull::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

namespace rodpull {
HWY_EXPORT(DriftHwy);
HWY_EXPORT(TargetHere);
}  // namespace rodpull

namespace {

using rodpull::DriftPass;
using rodpull::PackedRow;
using rodpull::Vec3;

/// One set of the pass's arrays: inputs drawn at random (a rod sphere every 12th particle),
/// outputs of their own, so two bodies can run on the same inputs.
struct Bed {
  std::vector<std::uint8_t> kinematic;
  std::vector<double> kick_v, kick_omega, radius, mass;
  std::vector<Vec3> force, torque, x, v, omega, x_ref, x_build;
  std::vector<PackedRow> rows_x, rows_v, rows_w;

  explicit Bed(std::size_t n) {
    std::mt19937_64 rng(20190213);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto vec = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
    // Eight bytes of slack: the vector bodies read the kinematic flags eight at a time.
    kinematic.assign(n + 8, 0);
    for (std::size_t i = 0; i < n; ++i) {
      kinematic[i] = i % 12 == 0 ? 1 : 0;
      kick_v.push_back(1e-3 * (1.5 + u(rng)));
      kick_omega.push_back(1e-2 * (1.5 + u(rng)));
      radius.push_back(8e-4 * (1.0 + 0.1 * u(rng)));
      mass.push_back(5e-6 * (1.0 + 0.3 * u(rng)));
      force.push_back(vec());
      torque.push_back(vec());
      x.push_back(vec());
      v.push_back(vec());
      omega.push_back(vec());
      x_ref.push_back(vec());
    }
    x_build = x;
    rows_x.resize(n);
    rows_v.resize(n);
    rows_w.resize(n);
  }

  DriftPass pass() {
    DriftPass p;
    p.kinematic = kinematic.data();
    p.kick_v = kick_v.data();
    p.kick_omega = kick_omega.data();
    p.radius = radius.data();
    p.mass = mass.data();
    p.force = force.data();
    p.torque = torque.data();
    p.x = x.data();
    p.v = v.data();
    p.omega = omega.data();
    p.x_ref = x_ref.data();
    p.x_build = x_build.data();
    p.position_radius = rows_x.data();
    p.velocity = rows_v.data();
    p.spin = rows_w.data();
    p.rod_offset = {1e-5, -2e-5, 3e-4};
    p.rod_velocity = {0.0, 0.0, 1e-4};
    p.dt = 1e-6;
    p.prefetch = x.size() >= 16384;
    return p;
  }
};

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 51546;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 41;
  const auto hwy_drift = HWY_DYNAMIC_DISPATCH(rodpull::DriftHwy);
  Bed a(n), b(n);
  // One pass each on equal inputs: the same bits, or the trial fails.
  const double ma = rodpull::drift_particles(a.pass(), 0, n);
  const double mb = hwy_drift(b.pass(), 0, n).grains;
  const bool same = std::memcmp(&ma, &mb, sizeof ma) == 0 && same_bytes(a.x, b.x) && same_bytes(a.v, b.v) &&
                    same_bytes(a.omega, b.omega) && same_bytes(a.rows_x, b.rows_x) && same_bytes(a.rows_v, b.rows_v) &&
                    same_bytes(a.rows_w, b.rows_w);
  std::printf("Highway target: %s; %zu particles; same bits as the engine's pass: %s\n",
              hwy::TargetName(HWY_DYNAMIC_DISPATCH(rodpull::TargetHere)()), n, same ? "yes" : "NO");
  if (!same) return 1;
  // Interleaved repeats; each pass continues from the state the last one left (the inputs stay
  // finite over a few hundred passes: dt is small).
  std::vector<double> t_engine, t_hwy;
  for (int r = 0; r < repeats; ++r) {
    for (int which = 0; which < 2; ++which) {
      const auto t0 = std::chrono::steady_clock::now();
      double m = which == 0 ? rodpull::drift_particles(a.pass(), 0, n) : hwy_drift(b.pass(), 0, n).grains;
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      asm volatile("" : : "r,m"(m) : "memory");
      (which == 0 ? t_engine : t_hwy).push_back(s);
    }
  }
  const auto median = [](std::vector<double> t) {
    std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
    return t[t.size() / 2];
  };
  const double te = median(t_engine), th = median(t_hwy);
  std::printf("engine AVX-512 body: %.3f ns/particle; Highway: %.3f ns/particle; Highway/engine time %.3f\n",
              1e9 * te / static_cast<double>(n), 1e9 * th / static_cast<double>(n), th / te);
  return 0;
}
#endif  // HWY_ONCE

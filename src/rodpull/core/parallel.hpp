#pragma once
/// \file Thread helpers whose results do not depend on the number of threads.
/// OpenMP `reduction(+)` sums in an order that depends on the team size, so a quantity that
/// steers the run (kinetic energy in a settling criterion, the rod force in force control)
/// would change the trajectory with the thread count. These sums use fixed blocks instead.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <sched.h>

#include <omp.h>

namespace rodpull {

/// Below this many items a loop runs on the calling thread: a parallel region costs microseconds,
/// and on an oversubscribed machine (tests run side by side) a spinning team can cost
/// milliseconds, which for a one-grain test of a million steps is the whole run.
inline constexpr std::size_t kParallelMin = 1024;

/// Block size of the deterministic sums; fixed so the summation tree is the same for any team.
inline constexpr std::size_t kSumBlock = 1024;

/// Sum of f(i) for i in [0, n), bitwise independent of the thread count.
template <class T, class F>
T deterministic_sum(std::size_t n, F&& f) {
  const std::size_t nblocks = (n + kSumBlock - 1) / kSumBlock;
  std::vector<T> partial(nblocks, T{});
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t b = 0; b < nblocks; ++b) {
    T s{};
    const std::size_t end = (b + 1) * kSumBlock < n ? (b + 1) * kSumBlock : n;
    for (std::size_t i = b * kSumBlock; i < end; ++i) s += f(i);
    partial[b] = s;
  }
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

/// A barrier inside one parallel region. On the 2-vCPU VM of the benchmarks `#pragma omp
/// barrier` takes ~1.6 us and this one ~0.25 us: each thread publishes the barrier's number on
/// its own cache line and reads the others', one line transfer where libgomp's shared counter
/// and generation take two. The small bed's step (~100 us on 2 threads) has two.
/// A waiting thread yields its core after a while, so that an oversubscribed machine (tests run
/// side by side) does not spin away the time slice of the thread it waits for.
class SpinBarrier {
 public:
  /// Before a region of up to nt threads; returns the number its first barrier takes.
  std::uint64_t open(std::size_t nt) {
    if (flags_.size() < nt) flags_.resize(nt);
    return passed_ + 1;
  }
  /// Thread me of a team of nt reaches barrier number `round` (open()'s, then one more each
  /// time) and waits until the others have. Everything a thread wrote before it is visible to
  /// the others after it (release and acquire).
  void wait(std::size_t me, std::size_t nt, std::uint64_t round) {
    flags_[me].round.store(round, std::memory_order_release);
    for (std::size_t u = 0; u < nt; ++u) {
      if (u == me) continue;
      for (unsigned spins = 1; flags_[u].round.load(std::memory_order_acquire) < round; ++spins) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
        if (spins % 4096 == 0) sched_yield();
      }
    }
  }
  /// After the region: the number of the last barrier its threads passed.
  void close(std::uint64_t last_round) { passed_ = last_round; }

 private:
  // Copyable (an atomic is not), so that the vector can grow and a Simulation be copied; only
  // ever copied outside a region.
  struct alignas(64) Flag {
    std::atomic<std::uint64_t> round{0};
    Flag() = default;
    Flag(const Flag& o) : round(o.round.load()) {}
    Flag& operator=(const Flag& o) {
      round = o.round.load();
      return *this;
    }
  };
  std::vector<Flag> flags_;
  std::uint64_t passed_ = 0;
};

/// Number of threads OpenMP will use for the next parallel region.
inline int thread_count() { return omp_get_max_threads(); }

}  // namespace rodpull

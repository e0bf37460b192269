#pragma once
/// \file Thread helpers whose results do not depend on the number of threads.
/// OpenMP `reduction(+)` sums in an order that depends on the team size, so a quantity that
/// steers the run (kinetic energy in a settling criterion, the rod force in force control)
/// would change the trajectory with the thread count. These sums use fixed blocks instead.
#include <cstddef>
#include <vector>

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

/// Number of threads OpenMP will use for the next parallel region.
inline int thread_count() { return omp_get_max_threads(); }

}  // namespace rodpull

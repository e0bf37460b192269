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

/// The block sums of deterministic_sum into `partial` (sized (n + kSumBlock - 1) / kSumBlock),
/// shared among the threads of the enclosing parallel region (on the calling thread outside one),
/// so that a pass already inside a region needs no region of its own.
template <class T, class F>
void deterministic_block_sums(std::size_t n, F&& f, std::vector<T>& partial) {
#pragma omp for schedule(static)
  for (std::size_t b = 0; b < partial.size(); ++b) {
    T s{};
    const std::size_t end = (b + 1) * kSumBlock < n ? (b + 1) * kSumBlock : n;
    for (std::size_t i = b * kSumBlock; i < end; ++i) s += f(i);
    partial[b] = s;
  }
}

/// The total of the block sums, in block order.
template <class T>
T sum_of_blocks(const std::vector<T>& partial) {
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

/// Sum of f(i) for i in [0, n), bitwise independent of the thread count.
template <class T, class F>
T deterministic_sum(std::size_t n, F&& f) {
  std::vector<T> partial((n + kSumBlock - 1) / kSumBlock, T{});
#pragma omp parallel if (n >= kParallelMin)
  deterministic_block_sums(n, f, partial);
  return sum_of_blocks(partial);
}

/// First item of the calling thread's share of [0, n) when the enclosing team splits it into
/// contiguous ranges, one per thread (`next` = 1: the first item past it). Unlike an `omp for`,
/// passes that use it need not share one worksharing construct to give each thread the same
/// items. Outside a parallel region the one thread owns all of [0, n).
inline std::size_t thread_range_begin(std::size_t n, std::size_t next = 0) {
  const auto nt = static_cast<std::size_t>(omp_get_num_threads());
  const auto t = static_cast<std::size_t>(omp_get_thread_num()) + next;
  return n * t / nt;
}

/// Number of threads OpenMP will use for the next parallel region.
inline int thread_count() { return omp_get_max_threads(); }

}  // namespace rodpull

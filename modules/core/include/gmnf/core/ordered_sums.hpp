#pragma once
/// Sums over a parallel loop that come out the same on any number of
/// threads (an OpenMP reduction adds the threads' partial sums, so its last
/// bits depend on the thread count, which the filters adapt to the load).
#include <array>
#include <cstddef>
#include <vector>

namespace gmnf {

/// N running sums over the items [0, n) of a loop run as
///   #pragma omp for schedule(static, sums.group)
/// so that each group of `group` consecutive items runs on one thread, in
/// order: add(i, ...) adds to the sums of item i's group, and total() adds
/// the groups' sums in group order.
template <std::size_t N>
class OrderedSums {
 public:
  explicit OrderedSums(long long items, long long group_items = 4096)
      : group(group_items > 0 ? group_items : 1),
        partial_(static_cast<std::size_t>((items + group - 1) / group)) {}

  /// The loop's chunk: one group per chunk.
  const long long group;

  /// Adds values[k] to sum k, for item i (from the thread that runs i's group).
  void add(long long i, const std::array<double, N>& values) {
    std::array<double, N>& sums = partial_[static_cast<std::size_t>(i / group)].sums;
    for (std::size_t k = 0; k < N; ++k) sums[k] += values[k];
  }

  /// The sums of every item, group by group in order.
  std::array<double, N> total() const {
    std::array<double, N> all{};
    for (const Group& g : partial_)
      for (std::size_t k = 0; k < N; ++k) all[k] += g.sums[k];
    return all;
  }

 private:
  struct alignas(64) Group {  // a cache line each: neighbouring groups run on different threads
    std::array<double, N> sums{};
  };
  std::vector<Group> partial_;
};

}  // namespace gmnf

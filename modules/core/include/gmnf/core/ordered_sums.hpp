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
/// order. Each thread adds through its own Accumulator (in registers; it
/// hands a group's sums over when the next group starts and when it dies),
/// and total() adds the groups' sums in group order. `group` is
/// `group_items` rounded down to a power of two (a shift per item, not a
/// division).
template <std::size_t N>
class OrderedSums {
 public:
  explicit OrderedSums(long long items, long long group_items = 4096)
      : group(1LL << floor_log2(group_items)),
        shift_(floor_log2(group_items)),
        partial_(static_cast<std::size_t>((items + group - 1) >> shift_)) {}

  /// The loop's chunk: one group per chunk.
  const long long group;

  /// One thread's running sums of the group it is in.
  class Accumulator {
   public:
    explicit Accumulator(OrderedSums& sums) : sums_(sums) {}
    ~Accumulator() { hand_over(); }
    Accumulator(const Accumulator&) = delete;
    Accumulator& operator=(const Accumulator&) = delete;
    /// Adds values[k] to sum k, for item i (items in ascending order).
    void add(long long i, const std::array<double, N>& values) {
      const long long g = i >> sums_.shift_;
      if (g != current_) {
        hand_over();
        current_ = g;
      }
      for (std::size_t k = 0; k < N; ++k) running_[k] += values[k];
    }

   private:
    void hand_over() {
      if (current_ < 0) return;
      std::array<double, N>& sums = sums_.partial_[static_cast<std::size_t>(current_)].sums;
      for (std::size_t k = 0; k < N; ++k) sums[k] += running_[k];
      running_ = {};
    }
    OrderedSums& sums_;
    long long current_ = -1;
    std::array<double, N> running_{};
  };

  /// The sums of every item, group by group in order.
  std::array<double, N> total() const {
    std::array<double, N> all{};
    for (const Group& g : partial_)
      for (std::size_t k = 0; k < N; ++k) all[k] += g.sums[k];
    return all;
  }

 private:
  static int floor_log2(long long value) {
    int bits = 0;
    for (; value > 1; value >>= 1) ++bits;
    return bits;
  }
  struct alignas(64) Group {  // a cache line each: neighbouring groups run on different threads
    std::array<double, N> sums{};
  };
  const int shift_;
  std::vector<Group> partial_;
};

}  // namespace gmnf

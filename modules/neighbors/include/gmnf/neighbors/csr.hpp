#pragma once
/// Compressed sparse rows: variable-length lists of indices in two flat arrays.
#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>
#include <limits>
#include <vector>

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/huge_pages.hpp"

namespace gmnf {

/// List i is indices[offsets[i] .. offsets[i + 1]). Built once, read in hot loops.
struct CsrLists {
  std::vector<int> offsets{0};
  std::vector<int> indices;

  std::size_t lists() const { return offsets.size() - 1; }
  std::size_t count(std::size_t i) const { return static_cast<std::size_t>(offsets[i + 1] - offsets[i]); }
  const int* begin(std::size_t i) const { return indices.data() + offsets[i]; }
  const int* end(std::size_t i) const { return indices.data() + offsets[i + 1]; }
  /// Mean list length (0 for no lists).
  double mean_count() const { return lists() ? static_cast<double>(indices.size()) / static_cast<double>(lists()) : 0.0; }
  /// Longest list length (0 for no lists).
  std::size_t max_count() const {
    std::size_t longest = 0;
    for (std::size_t i = 0; i < lists(); ++i) longest = std::max(longest, count(i));
    return longest;
  }
};

/// Sorts out[start..] ascending and drops repeats: the list a `fill` of
/// build_csr_parallel has just appended becomes a set.
inline void sort_unique_from(std::vector<int>& out, std::size_t start) {
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
  out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(start), out.end()), out.end());
}

/// Merges three ascending lists of indices in [0, INT_MAX), [at[c], end[c]):
/// calls visit(value, held) once per distinct value, in ascending order,
/// with held[c] the number of times list c holds it (repeats counted).
template <typename Visit>
void merge_three(std::array<const int*, 3> at, const std::array<const int*, 3>& end, Visit visit) {
  // The lists' heads, kDone past the end. Which lists hold the smallest head
  // is unpredictable, so they advance by the comparison's outcome rather
  // than by a branch on it (the three-way merge of a face's corners was most
  // of the face rings' time).
  constexpr int kDone = std::numeric_limits<int>::max();
  auto head = [&](int c) { return at[c] != end[c] ? *at[c] : kDone; };
  int h0 = head(0), h1 = head(1), h2 = head(2);
  for (;;) {
    const int smallest = std::min(h0, std::min(h1, h2));
    if (smallest == kDone) return;
    std::array<int, 3> held{static_cast<int>(h0 == smallest), static_cast<int>(h1 == smallest),
                            static_cast<int>(h2 == smallest)};
    at[0] += held[0];
    at[1] += held[1];
    at[2] += held[2];
    h0 = head(0);
    h1 = head(1);
    h2 = head(2);
    // A list holds a value twice only where a face repeats a corner (rare).
    if (h0 == smallest || h1 == smallest || h2 == smallest) {
      for (int c = 0; c < 3; ++c)
        for (; at[c] != end[c] && *at[c] == smallest; ++at[c]) ++held[c];
      h0 = head(0);
      h1 = head(1);
      h2 = head(2);
    }
    visit(smallest, held);
  }
}

/// Builds CSR lists for items 0..n-1 in parallel: `fill(i, out)` appends the
/// entries of list i to `out`. Each thread takes one contiguous block of
/// items, so the result is the same for any thread count. `expected_per_item`
/// (a guess, 0 for none) sizes the buffers up front so they do not regrow.
template <typename Fill>
CsrLists build_csr_parallel(std::size_t n, Fill fill, std::size_t expected_per_item = 0) {
  const int threads = omp_get_max_threads();
  std::vector<std::vector<int>> block_data(static_cast<std::size_t>(threads));
  std::vector<std::size_t> block_start(static_cast<std::size_t>(threads), 0);  // in `indices`
  CsrLists lists;
  assign_huge(lists.offsets, n + 1, 0);
  bool too_many = false;
  bool in_place = false;  // the first block's buffer became `indices`
  // An exception must not leave the parallel region (it would terminate): the
  // first one is kept and rethrown after it; `fill` may throw too.
  std::exception_ptr failure;
  bool failed = false;
#pragma omp parallel num_threads(threads)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t first = n * t / team;
    const std::size_t last = n * (t + 1) / team;
    std::vector<int>& data = block_data[t];
    try {
      // The first block's buffer becomes `indices` when the others fit after
      // it, so it is reserved for all items (address space only until written).
      {
        // A guess, mostly left unwritten: fresh pages, which cost memory only once written.
        const FreshPagesScope fresh;
        reserve_huge(data, expected_per_item * (t == 0 ? n : last - first));
      }
      // offsets[i + 1] holds the end of list i within this block's data for now.
      for (std::size_t i = first; i < last; ++i) {
        fill(i, data);
        lists.offsets[i + 1] = static_cast<int>(data.size());
      }
    } catch (...) {
#pragma omp critical(gmnf_csr_failure)
      if (!failure) failure = std::current_exception();
    }
#pragma omp barrier
#pragma omp single
    {
      std::size_t total = 0;
      for (std::size_t b = 0; b < team; ++b) {
        block_start[b] = total;
        total += block_data[b].size();
      }
      too_many = total > static_cast<std::size_t>(std::numeric_limits<int>::max());
      failed = failure || too_many;
      if (!failed) {
        try {
          // Without a copy of the first block (and without a fresh array,
          // whose pages would cost a fault each) when the others fit after it.
          in_place = block_data[0].capacity() >= total;
          if (in_place) {
            lists.indices.swap(block_data[0]);
            lists.indices.resize(total);
          } else {
            resize_huge(lists.indices, total);
          }
        } catch (...) {
          failure = std::current_exception();
          failed = true;
        }
      }
    }
    if (!failed) {
      const int base = static_cast<int>(block_start[t]);
      for (std::size_t i = first; i < last; ++i) lists.offsets[i + 1] += base;
      if (!(in_place && t == 0)) std::copy(data.begin(), data.end(), lists.indices.begin() + base);
    }
    std::vector<int>().swap(data);
  }
  if (failure) std::rethrow_exception(failure);
  if (too_many) throw Error("more than 2^31 neighbour entries: the mesh is too large for 32-bit index lists");
  return lists;
}

}  // namespace gmnf

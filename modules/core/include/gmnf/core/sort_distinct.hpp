#pragma once
// Ascending order of a short run of distinct integers, without branches on
// the data: the face lists of the guided filter's neighbourhoods N_i (10 to
// 20 faces each), where std::sort's insertion sort mispredicted about half of
// its comparisons.
#include <cstddef>

namespace gmnf {

/// Sorts the distinct values [a, a + n) in ascending order. Up to 32 values
/// on a CPU with AVX-512, each goes to its rank (how many values are
/// smaller), counted with vector compares; otherwise std::sort. Chosen at run
/// time; every kernel gives the same order (the values being distinct).
void sort_distinct(int* a, std::size_t n);

namespace detail {
/// sort_distinct with a given kernel, for tests: `lanes` 1 (std::sort) or 16
/// (the AVX-512 ranks, n <= 32). Returns false, leaving the values alone,
/// when this CPU or build lacks it or n is beyond it.
bool sort_distinct_lanes(int* a, std::size_t n, int lanes);
}  // namespace detail

}  // namespace gmnf

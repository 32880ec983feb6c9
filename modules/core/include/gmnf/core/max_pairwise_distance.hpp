#pragma once
// The largest squared distance over all pairs of a small set of vectors, in
// single precision: the patch diameter of the guided filter (Zhang et al.
// 2015, Eq. 8), Phi(P) = max_{f_j, f_k in P} |n_j - n_k|, is its square root.
// A flat patch gives 0 exactly, and a diameter carries the error of the
// inputs' rounding to single precision, about 1e-7 absolute, not more (a
// dot product near 1 would lose it: 2 - 2 n_j . n_k cancels).
#include <cstddef>

namespace gmnf {

/// How many floats past m each coordinate array must hold: the kernels read
/// whole vectors of 16 (the values read past m are ignored).
constexpr std::size_t kPairwisePadding = 16;

/// max over a < b < m of (x[a] - x[b])^2 + (y[a] - y[b])^2 + (z[a] - z[b])^2,
/// each rounded as written (left to right, no fused multiply-add), so that
/// every kernel gives the same value for finite inputs; 0 when m < 2. The
/// coordinates come in three arrays of at least m + kPairwisePadding floats.
/// On x86-64 an AVX-512 or AVX2 kernel is chosen at run time, otherwise plain C++.
float max_pairwise_squared_distance(const float* x, const float* y, const float* z, std::size_t m);

/// max over a < m1, b < m2 with id1[a] != id2[b] of the same squared
/// distance between (x1[a], y1[a], z1[a]) and (x2[b], y2[b], z2[b]), rounded
/// alike (so the maximum over a union of lists, taken list by list and pair
/// of lists by pair of lists, is the one max_pairwise_squared_distance gives
/// on the union); 0 when there is no such pair. Plain C++: for the rare
/// patches too large for the pairwise kernels (a vertex with thousands of faces).
float max_cross_squared_distance(const float* x1, const float* y1, const float* z1, const int* id1, std::size_t m1,
                                 const float* x2, const float* y2, const float* z2, const int* id2, std::size_t m2);

namespace detail {
/// max_pairwise_squared_distance with a given kernel, for tests: `lanes` 1
/// (plain C++), 8 (AVX2) or 16 (AVX-512) floats. Returns false, leaving
/// `result` alone, when this CPU or build lacks it.
bool max_pairwise_squared_distance_lanes(const float* x, const float* y, const float* z, std::size_t m, int lanes,
                                         float& result);
}  // namespace detail

}  // namespace gmnf

#pragma once
// The smallest dot product over all pairs of a small set of vectors: the
// patch diameter Phi(P) of the guided filter (Zhang et al. 2015, Eq. 8), whose
// members are unit normals, is sqrt(2 - 2 min_{a<b} n_a . n_b).
#include <cstddef>

namespace gmnf {

/// How many doubles past m each coordinate array must hold: the kernels read
/// whole vectors of 8 (the values read past m are ignored).
constexpr std::size_t kPairwisePadding = 8;

/// min over a < b < m of x[a] x[b] + y[a] y[b] + z[a] z[b], each product sum
/// rounded as written (left to right, no fused multiply-add), so that for
/// inputs whose dot products are finite (unit vectors, say) every kernel gives
/// the same value (a zero minimum may come back as -0 or +0); 1 when m < 2.
/// With a NaN among the products (NaN inputs, or overflow) the kernels may
/// disagree. The coordinates come in three arrays of
/// at least m + kPairwisePadding doubles. On x86-64 an AVX-512 or AVX2 kernel
/// is chosen at run time, otherwise plain C++.
double min_pairwise_dot(const double* x, const double* y, const double* z, std::size_t m);

/// min over a < m1, b < m2 with id1[a] != id2[b] of x1[a] x2[b] + y1[a] y2[b]
/// + z1[a] z2[b], rounded as min_pairwise_dot rounds (so the minimum over a
/// union of lists, taken list by list and pair of lists by pair of lists, is
/// the one min_pairwise_dot gives on the union); 1 when there is no such pair.
/// Plain C++: for the rare patches too large for the pairwise kernels (a
/// vertex with thousands of faces).
double min_cross_dot(const double* x1, const double* y1, const double* z1, const int* id1, std::size_t m1,
                     const double* x2, const double* y2, const double* z2, const int* id2, std::size_t m2);

namespace detail {
/// min_pairwise_dot with a given kernel, for tests: `lanes` 1 (plain C++),
/// 4 (AVX2) or 8 (AVX-512). Returns false, leaving `result` alone, when this
/// CPU or build lacks it.
bool min_pairwise_dot_lanes(const double* x, const double* y, const double* z, std::size_t m, int lanes,
                            double& result);
}  // namespace detail

}  // namespace gmnf

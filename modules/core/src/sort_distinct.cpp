#include "gmnf/core/sort_distinct.hpp"

#include <algorithm>

#include "vector_lanes.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GMNF_HAVE_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace gmnf {
namespace {

constexpr std::size_t kMostRanked = 32;  // two vectors of 16 ints

#ifdef GMNF_HAVE_X86_KERNELS
// Each value's rank is the number of smaller values: the padding (INT_MAX)
// is smaller than none, so it changes no rank, whatever the values.
__attribute__((target("avx512f"))) void rank_sort(int* a, std::size_t n) {
  alignas(64) int padded[kMostRanked], sorted[kMostRanked];
  for (std::size_t k = 0; k < kMostRanked; ++k) padded[k] = k < n ? a[k] : 0x7fffffff;
  const __m512i low = _mm512_load_si512(padded), high = _mm512_load_si512(padded + 16);
  for (std::size_t k = 0; k < n; ++k) {
    const __m512i value = _mm512_set1_epi32(padded[k]);
    const int rank = __builtin_popcount(_mm512_cmplt_epi32_mask(low, value)) +
                     __builtin_popcount(_mm512_cmplt_epi32_mask(high, value));
    sorted[rank] = padded[k];
  }
  for (std::size_t k = 0; k < n; ++k) a[k] = sorted[k];
}
#endif

bool ranks_available() {
#ifdef GMNF_HAVE_X86_KERNELS
  return detail::cpu_runs_lanes(8);  // AVX-512F
#else
  return false;
#endif
}

}  // namespace

void sort_distinct(int* a, std::size_t n) {
  static const bool by_ranks = ranks_available();
#ifdef GMNF_HAVE_X86_KERNELS
  if (by_ranks && n <= kMostRanked) {
    rank_sort(a, n);
    return;
  }
#endif
  std::sort(a, a + n);
}

namespace detail {
bool sort_distinct_lanes(int* a, std::size_t n, int lanes) {
  if (lanes == 1) {
    std::sort(a, a + n);
    return true;
  }
#ifdef GMNF_HAVE_X86_KERNELS
  if (lanes == 16 && ranks_available() && n <= kMostRanked) {
    rank_sort(a, n);
    return true;
  }
#endif
  return false;
}
}  // namespace detail

}  // namespace gmnf

#include "gmnf/core/min_pairwise_dot.hpp"

#include <initializer_list>

#include "vector_lanes.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GMNF_HAVE_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace gmnf {
namespace {

// Two running minima per row halve the length of the dependency chain.
double min_dot_plain(const double* x, const double* y, const double* z, std::size_t m) {
  double smallest = 1.0;
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const double xa = x[a], ya = y[a], za = z[a];
    double even = 1.0, odd = 1.0;
    std::size_t b = a + 1;
    for (; b + 1 < m; b += 2) {
      const double d0 = xa * x[b] + ya * y[b] + za * z[b];
      const double d1 = xa * x[b + 1] + ya * y[b + 1] + za * z[b + 1];
      even = d0 < even ? d0 : even;
      odd = d1 < odd ? d1 : odd;
    }
    if (b < m) {
      const double d = xa * x[b] + ya * y[b] + za * z[b];
      even = d < even ? d : even;
    }
    const double row = even < odd ? even : odd;
    smallest = row < smallest ? row : smallest;
  }
  return smallest;
}

#ifdef GMNF_HAVE_X86_KERNELS
// Patches of 9 to 16 members (most: a face and its vertex ring hold 10 to
// 20): both vectors of each coordinate stay in registers, loaded once. Rows
// 0-7 meet all columns, rows 8 and on only the high vector: their pairs with
// columns 0-7 were met in rows 0-7. Columns b < a repeat pairs met before,
// with the same products in the same order (x_a x_b = x_b x_a exactly), so
// only b = a and b >= m are masked out.
__attribute__((target("avx512f"))) double min_dot_avx512_two(const double* x, const double* y, const double* z,
                                                            std::size_t m) {
  const __m512d x0 = _mm512_loadu_pd(x), x1 = _mm512_loadu_pd(x + 8);
  const __m512d y0 = _mm512_loadu_pd(y), y1 = _mm512_loadu_pd(y + 8);
  const __m512d z0 = _mm512_loadu_pd(z), z1 = _mm512_loadu_pd(z + 8);
  const unsigned high = static_cast<unsigned>((1u << (m - 8)) - 1u);
  __m512d low_min = _mm512_set1_pd(1.0), high_min = _mm512_set1_pd(1.0);
  for (std::size_t a = 0; a < 8; ++a) {
    const __m512d xa = _mm512_set1_pd(x[a]), ya = _mm512_set1_pd(y[a]), za = _mm512_set1_pd(z[a]);
    const __mmask8 low_wanted = static_cast<__mmask8>(0xFFu & ~(1u << a));
    const __m512d d0 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(xa, x0), _mm512_mul_pd(ya, y0)), _mm512_mul_pd(za, z0));
    const __m512d d1 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(xa, x1), _mm512_mul_pd(ya, y1)), _mm512_mul_pd(za, z1));
    low_min = _mm512_mask_min_pd(low_min, low_wanted, low_min, d0);
    high_min = _mm512_mask_min_pd(high_min, static_cast<__mmask8>(high), high_min, d1);
  }
  for (std::size_t a = 8; a < m; ++a) {
    const __m512d xa = _mm512_set1_pd(x[a]), ya = _mm512_set1_pd(y[a]), za = _mm512_set1_pd(z[a]);
    const __mmask8 high_wanted = static_cast<__mmask8>(high & ~(1u << (a - 8)));
    const __m512d d1 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(xa, x1), _mm512_mul_pd(ya, y1)), _mm512_mul_pd(za, z1));
    high_min = _mm512_mask_min_pd(high_min, high_wanted, high_min, d1);
  }
  return _mm512_reduce_min_pd(_mm512_mask_min_pd(low_min, 0xFF, low_min, high_min));
}

// Row a against columns b in whole vectors from the one holding a + 1; lanes
// with b <= a or b >= m are masked out. Separate multiplies and adds keep the
// rounding of the plain kernel.
__attribute__((target("avx512f"))) double min_dot_avx512(const double* x, const double* y, const double* z,
                                                        std::size_t m) {
  if (m < 2) return 1.0;
  if (m > 8 && m <= 16) return min_dot_avx512_two(x, y, z, m);
  __m512d smallest = _mm512_set1_pd(1.0);
  const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const __m512d xa = _mm512_set1_pd(x[a]), ya = _mm512_set1_pd(y[a]), za = _mm512_set1_pd(z[a]);
    for (std::size_t b = (a + 1) & ~std::size_t{7}; b < m; b += 8) {
      const __m512i column = _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(b)), lane);
      const __mmask8 wanted = _mm512_cmpgt_epi64_mask(column, _mm512_set1_epi64(static_cast<long long>(a))) &
                              _mm512_cmplt_epi64_mask(column, _mm512_set1_epi64(static_cast<long long>(m)));
      const __m512d dot = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(xa, _mm512_loadu_pd(x + b)), _mm512_mul_pd(ya, _mm512_loadu_pd(y + b))),
          _mm512_mul_pd(za, _mm512_loadu_pd(z + b)));
      smallest = _mm512_mask_min_pd(smallest, wanted, smallest, dot);
    }
  }
  return _mm512_reduce_min_pd(smallest);
}

__attribute__((target("avx2"))) double min_dot_avx2(const double* x, const double* y, const double* z, std::size_t m) {
  if (m < 2) return 1.0;
  __m256d smallest = _mm256_set1_pd(1.0);
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const __m256d xa = _mm256_set1_pd(x[a]), ya = _mm256_set1_pd(y[a]), za = _mm256_set1_pd(z[a]);
    for (std::size_t b = (a + 1) & ~std::size_t{3}; b < m; b += 4) {
      const __m256i column = _mm256_add_epi64(_mm256_set1_epi64x(static_cast<long long>(b)), lane);
      const __m256i wanted = _mm256_and_si256(
          _mm256_cmpgt_epi64(column, _mm256_set1_epi64x(static_cast<long long>(a))),
          _mm256_cmpgt_epi64(_mm256_set1_epi64x(static_cast<long long>(m)), column));
      const __m256d dot = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(xa, _mm256_loadu_pd(x + b)), _mm256_mul_pd(ya, _mm256_loadu_pd(y + b))),
          _mm256_mul_pd(za, _mm256_loadu_pd(z + b)));
      // Unwanted lanes keep the running minimum.
      smallest = _mm256_blendv_pd(smallest, _mm256_min_pd(smallest, dot), _mm256_castsi256_pd(wanted));
    }
  }
  const __m128d pair = _mm_min_pd(_mm256_castpd256_pd128(smallest), _mm256_extractf128_pd(smallest, 1));
  return _mm_cvtsd_f64(_mm_min_sd(pair, _mm_unpackhi_pd(pair, pair)));
}
#endif

using Kernel = double (*)(const double*, const double*, const double*, std::size_t);

// The kernel of `lanes` doubles, or nullptr when this CPU or build lacks it.
Kernel kernel_for(int lanes) {
  if (!detail::cpu_runs_lanes(lanes)) return nullptr;
  if (lanes == 1) return min_dot_plain;
#ifdef GMNF_HAVE_X86_KERNELS
  if (lanes == 4) return min_dot_avx2;
  if (lanes == 8) return min_dot_avx512;
#endif
  return nullptr;
}

// The widest kernel this CPU runs.
Kernel choose_kernel() {
  for (int lanes : {8, 4})
    if (Kernel kernel = kernel_for(lanes)) return kernel;
  return min_dot_plain;
}

}  // namespace

double min_pairwise_dot(const double* x, const double* y, const double* z, std::size_t m) {
  static const Kernel kernel = choose_kernel();
  return kernel(x, y, z, m);
}

namespace detail {
bool min_pairwise_dot_lanes(const double* x, const double* y, const double* z, std::size_t m, int lanes,
                            double& result) {
  const Kernel kernel = kernel_for(lanes);
  if (!kernel) return false;
  result = kernel(x, y, z, m);
  return true;
}
}  // namespace detail

double min_cross_dot(const double* x1, const double* y1, const double* z1, const int* id1, std::size_t m1,
                     const double* x2, const double* y2, const double* z2, const int* id2, std::size_t m2) {
  double smallest = 1.0;
  for (std::size_t a = 0; a < m1; ++a) {
    const double xa = x1[a], ya = y1[a], za = z1[a];
    const int ida = id1[a];
    double row = 1.0;
    for (std::size_t b = 0; b < m2; ++b) {
      const double d = xa * x2[b] + ya * y2[b] + za * z2[b];
      row = id2[b] != ida && d < row ? d : row;
    }
    smallest = row < smallest ? row : smallest;
  }
  return smallest;
}

}  // namespace gmnf

#include "gmnf/core/max_pairwise_distance.hpp"

#include <initializer_list>

#include "vector_lanes.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GMNF_HAVE_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace gmnf {
namespace {

inline float squared_distance(float xa, float ya, float za, float xb, float yb, float zb) {
  const float dx = xa - xb, dy = ya - yb, dz = za - zb;
  return dx * dx + dy * dy + dz * dz;
}

// Two running maxima per row halve the length of the dependency chain.
float max_plain(const float* x, const float* y, const float* z, std::size_t m) {
  float largest = 0.0f;
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const float xa = x[a], ya = y[a], za = z[a];
    float even = 0.0f, odd = 0.0f;
    std::size_t b = a + 1;
    for (; b + 1 < m; b += 2) {
      const float d0 = squared_distance(xa, ya, za, x[b], y[b], z[b]);
      const float d1 = squared_distance(xa, ya, za, x[b + 1], y[b + 1], z[b + 1]);
      even = d0 > even ? d0 : even;
      odd = d1 > odd ? d1 : odd;
    }
    if (b < m) {
      const float d = squared_distance(xa, ya, za, x[b], y[b], z[b]);
      even = d > even ? d : even;
    }
    const float row = even > odd ? even : odd;
    largest = row > largest ? row : largest;
  }
  return largest;
}

#ifdef GMNF_HAVE_X86_KERNELS
__attribute__((target("avx512f"))) inline __m512 squared_distance_512(__m512 xa, __m512 ya, __m512 za, __m512 x,
                                                                     __m512 y, __m512 z) {
  const __m512 dx = _mm512_sub_ps(xa, x), dy = _mm512_sub_ps(ya, y), dz = _mm512_sub_ps(za, z);
  return _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz));
}

// The squared distances between lane i and lane i + s (modulo 16).
template <int s>
__attribute__((target("avx512f"))) inline __m512 rotated(__m512 v) {
  const __m512i bits = _mm512_castps_si512(v);
  return _mm512_castsi512_ps(_mm512_alignr_epi32(bits, bits, s));
}

template <int s>
__attribute__((target("avx512f"))) inline __m512 rotated_distance(__m512 x, __m512 y, __m512 z) {
  return squared_distance_512(x, y, z, rotated<s>(x), rotated<s>(y), rotated<s>(z));
}

// Patches of up to 16 members (most: a face and its vertex ring hold 10 to
// 20): each coordinate is one vector, its lanes from m on filled with member
// 0 (pairs with a copy add nothing: a distance already met, or 0). The
// vector against itself rotated by s lanes, s = 1 .. 8, meets every pair
// (i, j): at s = j - i or s = i - j modulo 16, one of which is at most 8.
// Each pair's value is the same as in the other kernels (the squared
// difference is symmetric, exactly).
__attribute__((target("avx512f"))) float max_avx512_one(const float* x, const float* y, const float* z,
                                                        std::size_t m) {
  const __mmask16 present = static_cast<__mmask16>((1u << m) - 1u);
  const __m512 x0 = _mm512_mask_loadu_ps(_mm512_set1_ps(x[0]), present, x);
  const __m512 y0 = _mm512_mask_loadu_ps(_mm512_set1_ps(y[0]), present, y);
  const __m512 z0 = _mm512_mask_loadu_ps(_mm512_set1_ps(z[0]), present, z);
  __m512 largest = _mm512_setzero_ps();
  largest = _mm512_max_ps(largest, rotated_distance<1>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<2>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<3>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<4>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<5>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<6>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<7>(x0, y0, z0));
  largest = _mm512_max_ps(largest, rotated_distance<8>(x0, y0, z0));
  return _mm512_reduce_max_ps(largest);
}

// Row a against columns b in whole vectors from the one holding a + 1; lanes
// with b <= a or b >= m are masked out.
__attribute__((target("avx512f"))) float max_avx512(const float* x, const float* y, const float* z, std::size_t m) {
  if (m < 2) return 0.0f;
  if (m <= 16) return max_avx512_one(x, y, z, m);
  __m512 largest = _mm512_setzero_ps();
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const __m512 xa = _mm512_set1_ps(x[a]), ya = _mm512_set1_ps(y[a]), za = _mm512_set1_ps(z[a]);
    for (std::size_t b = (a + 1) & ~std::size_t{15}; b < m; b += 16) {
      const __m512i column = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(b)), lane);
      const __mmask16 wanted = _mm512_cmpgt_epi32_mask(column, _mm512_set1_epi32(static_cast<int>(a))) &
                               _mm512_cmplt_epi32_mask(column, _mm512_set1_epi32(static_cast<int>(m)));
      const __m512 d = squared_distance_512(xa, ya, za, _mm512_loadu_ps(x + b), _mm512_loadu_ps(y + b),
                                            _mm512_loadu_ps(z + b));
      largest = _mm512_mask_max_ps(largest, wanted, largest, d);
    }
  }
  return _mm512_reduce_max_ps(largest);
}

__attribute__((target("avx2"))) float max_avx2(const float* x, const float* y, const float* z, std::size_t m) {
  if (m < 2) return 0.0f;
  __m256 largest = _mm256_setzero_ps();
  const __m256i lane = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  for (std::size_t a = 0; a + 1 < m; ++a) {
    const __m256 xa = _mm256_set1_ps(x[a]), ya = _mm256_set1_ps(y[a]), za = _mm256_set1_ps(z[a]);
    for (std::size_t b = (a + 1) & ~std::size_t{7}; b < m; b += 8) {
      const __m256i column = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(b)), lane);
      const __m256i wanted =
          _mm256_and_si256(_mm256_cmpgt_epi32(column, _mm256_set1_epi32(static_cast<int>(a))),
                           _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(m)), column));
      const __m256 dx = _mm256_sub_ps(xa, _mm256_loadu_ps(x + b));
      const __m256 dy = _mm256_sub_ps(ya, _mm256_loadu_ps(y + b));
      const __m256 dz = _mm256_sub_ps(za, _mm256_loadu_ps(z + b));
      const __m256 d = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
      // Unwanted lanes keep the running maximum.
      largest = _mm256_blendv_ps(largest, _mm256_max_ps(largest, d), _mm256_castsi256_ps(wanted));
    }
  }
  __m128 four = _mm_max_ps(_mm256_castps256_ps128(largest), _mm256_extractf128_ps(largest, 1));
  four = _mm_max_ps(four, _mm_movehl_ps(four, four));
  return _mm_cvtss_f32(_mm_max_ss(four, _mm_shuffle_ps(four, four, 1)));
}
#endif

using Kernel = float (*)(const float*, const float*, const float*, std::size_t);

// The kernel of `lanes` floats, or nullptr when this CPU or build lacks it.
Kernel kernel_for(int lanes) {
  if (lanes == 1) return max_plain;
#ifdef GMNF_HAVE_X86_KERNELS
  if (lanes == 8 && detail::cpu_runs_lanes(4)) return max_avx2;     // AVX2
  if (lanes == 16 && detail::cpu_runs_lanes(8)) return max_avx512;  // AVX-512F
#endif
  return nullptr;
}

// The widest kernel this CPU runs.
Kernel choose_kernel() {
  for (int lanes : {16, 8})
    if (Kernel kernel = kernel_for(lanes)) return kernel;
  return max_plain;
}

}  // namespace

float max_pairwise_squared_distance(const float* x, const float* y, const float* z, std::size_t m) {
  static const Kernel kernel = choose_kernel();
  return kernel(x, y, z, m);
}

namespace detail {
bool max_pairwise_squared_distance_lanes(const float* x, const float* y, const float* z, std::size_t m, int lanes,
                                         float& result) {
  const Kernel kernel = kernel_for(lanes);
  if (!kernel) return false;
  result = kernel(x, y, z, m);
  return true;
}
}  // namespace detail

float max_cross_squared_distance(const float* x1, const float* y1, const float* z1, const int* id1, std::size_t m1,
                                 const float* x2, const float* y2, const float* z2, const int* id2, std::size_t m2) {
  float largest = 0.0f;
  for (std::size_t a = 0; a < m1; ++a) {
    const float xa = x1[a], ya = y1[a], za = z1[a];
    const int ida = id1[a];
    float row = 0.0f;
    for (std::size_t b = 0; b < m2; ++b) {
      const float d = squared_distance(xa, ya, za, x2[b], y2[b], z2[b]);
      row = id2[b] != ida && d > row ? d : row;
    }
    largest = row > largest ? row : largest;
  }
  return largest;
}

}  // namespace gmnf

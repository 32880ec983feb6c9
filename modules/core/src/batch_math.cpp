#include "gmnf/core/batch_math.hpp"

#include <cmath>
#include <initializer_list>

#include "vector_lanes.hpp"

#if defined(__x86_64__) && defined(__GLIBC__)
#define GMNF_HAVE_LIBMVEC 1
#include <immintrin.h>
// glibc's vector exp and atan2, named by the x86-64 vector function ABI (b:
// SSE, 2 lanes; d: AVX2, 4 lanes; e: AVX-512, 8 lanes); libm.so pulls in libmvec.so.
extern "C" {
__m128d _ZGVbN2v_exp(__m128d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_exp(__m256d);
__attribute__((target("avx512f"))) __m512d _ZGVeN8v_exp(__m512d);
__m128 _ZGVbN4v_expf(__m128);
__attribute__((target("avx2"))) __m256 _ZGVdN8v_expf(__m256);
__attribute__((target("avx512f"))) __m512 _ZGVeN16v_expf(__m512);
}
// The vector atan2 came with glibc 2.35; before it, the atan2 "kernels" below
// are scalar loops.
#if defined(__GLIBC_PREREQ)
#if __GLIBC_PREREQ(2, 35)
#define GMNF_HAVE_VECTOR_ATAN2 1
extern "C" {
__m128d _ZGVbN2vv_atan2(__m128d, __m128d);
__attribute__((target("avx2"))) __m256d _ZGVdN4vv_atan2(__m256d, __m256d);
__attribute__((target("avx512f"))) __m512d _ZGVeN8vv_atan2(__m512d, __m512d);
}
#endif
#endif
#endif

namespace gmnf {
namespace {

#ifdef GMNF_HAVE_LIBMVEC
// Each kernel rounds n up to its lane count; the padding absorbs the overhang.
void exp_sse(double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 2) _mm_storeu_pd(x + k, _ZGVbN2v_exp(_mm_loadu_pd(x + k)));
}

__attribute__((target("avx2"))) void exp_avx2(double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 4) _mm256_storeu_pd(x + k, _ZGVdN4v_exp(_mm256_loadu_pd(x + k)));
}

__attribute__((target("avx512f"))) void exp_avx512(double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 8) _mm512_storeu_pd(x + k, _ZGVeN8v_exp(_mm512_loadu_pd(x + k)));
}

void expf_sse(float* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 4) _mm_storeu_ps(x + k, _ZGVbN4v_expf(_mm_loadu_ps(x + k)));
}

__attribute__((target("avx2"))) void expf_avx2(float* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 8) _mm256_storeu_ps(x + k, _ZGVdN8v_expf(_mm256_loadu_ps(x + k)));
}

__attribute__((target("avx512f"))) void expf_avx512(float* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 16) _mm512_storeu_ps(x + k, _ZGVeN16v_expf(_mm512_loadu_ps(x + k)));
}

#ifdef GMNF_HAVE_VECTOR_ATAN2
void atan2_sse(double* y, double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 2) _mm_storeu_pd(y + k, _ZGVbN2vv_atan2(_mm_loadu_pd(y + k), _mm_loadu_pd(x + k)));
}

__attribute__((target("avx2"))) void atan2_avx2(double* y, double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 4)
    _mm256_storeu_pd(y + k, _ZGVdN4vv_atan2(_mm256_loadu_pd(y + k), _mm256_loadu_pd(x + k)));
}

__attribute__((target("avx512f"))) void atan2_avx512(double* y, double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 8)
    _mm512_storeu_pd(y + k, _ZGVeN8vv_atan2(_mm512_loadu_pd(y + k), _mm512_loadu_pd(x + k)));
}
#else
void atan2_scalar(double* y, double* x, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) y[k] = std::atan2(y[k], x[k]);
}
constexpr auto atan2_sse = atan2_scalar;
constexpr auto atan2_avx2 = atan2_scalar;
constexpr auto atan2_avx512 = atan2_scalar;
#endif

struct Kernels {
  void (*exp)(double*, std::size_t);
  void (*atan2)(double*, double*, std::size_t);
  void (*expf)(float*, std::size_t);  // twice the lanes, in the same registers
};

// The kernels of `lanes` doubles, or nullptr ones when this CPU lacks them.
Kernels kernels_for(int lanes) {
  if (!detail::cpu_runs_lanes(lanes)) return {nullptr, nullptr, nullptr};
  if (lanes == 8) return {exp_avx512, atan2_avx512, expf_avx512};
  if (lanes == 4) return {exp_avx2, atan2_avx2, expf_avx2};
  if (lanes == 2) return {exp_sse, atan2_sse, expf_sse};
  return {nullptr, nullptr, nullptr};
}

// The widest kernels this CPU runs (SSE2 at least).
const Kernels& chosen() {
  static const Kernels best = [] {
    for (int lanes : {8, 4})
      if (const Kernels k = kernels_for(lanes); k.exp) return k;
    return Kernels{exp_sse, atan2_sse, expf_sse};
  }();
  return best;
}

// The lanes past n hold whatever the caller left there; give them harmless values.
void run_exp(const Kernels& k, double* x, std::size_t n) {
  for (std::size_t i = n; i < n + kExpPadding; ++i) x[i] = 0.0;
  k.exp(x, n);
}

void run_expf(const Kernels& k, float* x, std::size_t n) {
  for (std::size_t i = n; i < n + kExpFloatPadding; ++i) x[i] = 0.0f;
  k.expf(x, n);
}

void run_atan2(const Kernels& k, double* y, double* x, std::size_t n) {
  for (std::size_t i = n; i < n + kExpPadding; ++i) {
    y[i] = 0.0;
    x[i] = 1.0;
  }
  k.atan2(y, x, n);
}
#endif

}  // namespace

void exp_in_place(double* x, std::size_t n) {
#ifdef GMNF_HAVE_LIBMVEC
  run_exp(chosen(), x, n);
#else
  for (std::size_t k = 0; k < n; ++k) x[k] = std::exp(x[k]);
#endif
}

void exp_in_place(float* x, std::size_t n) {
#ifdef GMNF_HAVE_LIBMVEC
  run_expf(chosen(), x, n);
#else
  for (std::size_t k = 0; k < n; ++k) x[k] = std::exp(x[k]);
#endif
}

void atan2_in_place(double* y, double* x, std::size_t n) {
#ifdef GMNF_HAVE_LIBMVEC
  run_atan2(chosen(), y, x, n);
#else
  for (std::size_t k = 0; k < n; ++k) y[k] = std::atan2(y[k], x[k]);
#endif
}

namespace detail {
#ifdef GMNF_HAVE_LIBMVEC
namespace {
// Runs `run` on the kernels of `lanes` doubles; false when this CPU lacks
// them (kernels_for gives a whole set or an empty one).
template <typename Run>
bool run_with_lanes(int lanes, const Run& run) {
  const Kernels k = kernels_for(lanes);
  if (!k.exp) return false;
  run(k);
  return true;
}
}  // namespace

bool exp_in_place_lanes(double* x, std::size_t n, int lanes) {
  return run_with_lanes(lanes, [&](const Kernels& k) { run_exp(k, x, n); });
}

bool exp_in_place_lanes(float* x, std::size_t n, int lanes) {
  return run_with_lanes(lanes, [&](const Kernels& k) { run_expf(k, x, n); });
}

bool atan2_in_place_lanes(double* y, double* x, std::size_t n, int lanes) {
  return run_with_lanes(lanes, [&](const Kernels& k) { run_atan2(k, y, x, n); });
}
#else
// Without libmvec there are no vector kernels to choose.
bool exp_in_place_lanes(double*, std::size_t, int) { return false; }
bool exp_in_place_lanes(float*, std::size_t, int) { return false; }
bool atan2_in_place_lanes(double*, double*, std::size_t, int) { return false; }
#endif
}  // namespace detail

}  // namespace gmnf

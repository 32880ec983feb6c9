#include "gmnf/core/batch_exp.hpp"

#include <cmath>
#include <initializer_list>

#include "vector_lanes.hpp"

#if defined(__x86_64__) && defined(__GLIBC__)
#define GMNF_HAVE_LIBMVEC 1
#include <immintrin.h>
// glibc's vector exp, named by the x86-64 vector function ABI (b: SSE, 2 lanes;
// d: AVX2, 4 lanes; e: AVX-512, 8 lanes); libm.so pulls in libmvec.so.
extern "C" {
__m128d _ZGVbN2v_exp(__m128d);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_exp(__m256d);
__attribute__((target("avx512f"))) __m512d _ZGVeN8v_exp(__m512d);
}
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

using ExpKernel = void (*)(double*, std::size_t);

// The kernel of `lanes` doubles, or nullptr when this CPU lacks it.
ExpKernel kernel_for(int lanes) {
  if (!detail::cpu_runs_lanes(lanes)) return nullptr;
  return lanes == 8 ? exp_avx512 : lanes == 4 ? exp_avx2 : lanes == 2 ? exp_sse : nullptr;
}

// The widest kernel this CPU runs (SSE2 at least).
ExpKernel choose_kernel() {
  for (int lanes : {8, 4})
    if (ExpKernel kernel = kernel_for(lanes)) return kernel;
  return exp_sse;
}

// The lanes past n hold whatever the caller left there; give them a harmless value.
void run(ExpKernel kernel, double* x, std::size_t n) {
  for (std::size_t k = n; k < n + kExpPadding; ++k) x[k] = 0.0;
  kernel(x, n);
}
#endif

}  // namespace

void exp_in_place(double* x, std::size_t n) {
#ifdef GMNF_HAVE_LIBMVEC
  static const ExpKernel kernel = choose_kernel();
  run(kernel, x, n);
#else
  for (std::size_t k = 0; k < n; ++k) x[k] = std::exp(x[k]);
#endif
}

namespace detail {
bool exp_in_place_lanes(double* x, std::size_t n, int lanes) {
#ifdef GMNF_HAVE_LIBMVEC
  const ExpKernel kernel = kernel_for(lanes);
  if (!kernel) return false;
  run(kernel, x, n);
  return true;
#else
  (void)x;
  (void)n;
  (void)lanes;
  return false;
#endif
}
}  // namespace detail

}  // namespace gmnf

#pragma once
// Private to gmnf_core: which vector kernels this CPU runs, for the kernels
// chosen at run time (batch_math.cpp, max_pairwise_distance.cpp).

namespace gmnf::detail {

/// True when this CPU runs kernels of `lanes` doubles: 1 (plain C++) always;
/// on x86-64 with GCC or Clang also 2 (SSE2, every x86-64 CPU), 4 (AVX2) and
/// 8 (AVX-512F) where the CPU has them. False for any other count.
inline bool cpu_runs_lanes(int lanes) {
  if (lanes == 1) return true;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (lanes == 2) return true;
  if (lanes == 4) return __builtin_cpu_supports("avx2");
  if (lanes == 8) return __builtin_cpu_supports("avx512f");
#endif
  return false;
}

}  // namespace gmnf::detail

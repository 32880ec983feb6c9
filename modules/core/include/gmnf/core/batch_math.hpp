#pragma once
// exp() and atan2() of many values at once, for the Gaussian kernels and the
// convergence measure of the filters.
#include <cstddef>

namespace gmnf {

/// How many elements past n the functions below may write: a buffer passed
/// to them must hold at least n + kExpPadding doubles.
constexpr std::size_t kExpPadding = 8;

/// x[k] <- exp(x[k]) for k < n. On x86-64 with glibc this calls glibc's vector
/// exp (libmvec: 8 lanes with AVX-512, 4 with AVX2, 2 otherwise; at most a few
/// units in the last place from std::exp, 0 below the underflow limit);
/// elsewhere std::exp. The same CPU always gives the same result for the same
/// value, whatever its position in the buffer. x[n .. n + kExpPadding) is
/// scratch: its contents are overwritten.
void exp_in_place(double* x, std::size_t n);

/// How many elements past n the float exp_in_place may write.
constexpr std::size_t kExpFloatPadding = 16;

/// The same in single precision (libmvec's expf: 16 lanes with AVX-512, 8
/// with AVX2, 4 otherwise; at most a few units in the last place from
/// std::exp); x[n .. n + kExpFloatPadding) is scratch.
void exp_in_place(float* x, std::size_t n);

/// y[k] <- atan2(y[k], x[k]) for k < n, through glibc's vector atan2 where
/// exp_in_place uses its vector exp (at most a few units in the last place
/// from std::atan2), std::atan2 elsewhere. y[n .. n + kExpPadding) and
/// x[n .. n + kExpPadding) are scratch.
void atan2_in_place(double* y, double* x, std::size_t n);

namespace detail {
/// exp_in_place / atan2_in_place with a given kernel, for tests: `lanes` 2
/// (SSE2), 4 (AVX2) or 8 (AVX-512). Return false, leaving the values alone,
/// when this CPU or build lacks it.
bool exp_in_place_lanes(double* x, std::size_t n, int lanes);
/// The float exp_in_place with the kernel of the same registers: `lanes` 2
/// (SSE2: 4 floats), 4 (AVX2: 8) or 8 (AVX-512: 16).
bool exp_in_place_lanes(float* x, std::size_t n, int lanes);
bool atan2_in_place_lanes(double* y, double* x, std::size_t n, int lanes);
}  // namespace detail

}  // namespace gmnf

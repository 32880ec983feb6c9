#pragma once
/// Four floats in one SSE register (every x86-64 CPU; the GCC and Clang
/// vector extension, so arithmetic works lane by lane): records of three
/// coordinates and one more value for the hot loops that run in single
/// precision (the vertex update's sweeps, the bilateral sums of Eq. 4, the
/// patches' mean normals and consistencies).
#include <algorithm>
#include <cmath>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

typedef float Lanes4 __attribute__((vector_size(16)));

/// v rounded to single precision in lanes 0-2, `fourth` in lane 3.
inline Lanes4 to_lanes(const Vec3& v, float fourth = 0.0f) {
  return Lanes4{static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()), fourth};
}

/// The power of two that brings `largest` (the largest of some positive
/// values, such as face areas) to [1/2, 1), at most 2^1000; 1 when `largest`
/// is 0 or not finite. Values multiplied by it fit single precision whatever
/// their units, and the factor is exact and independent of the values' order.
inline double single_precision_scale(double largest) {
  int exponent = 0;
  if (largest > 0.0 && std::isfinite(largest)) std::frexp(largest, &exponent);
  return std::ldexp(1.0, -std::max(exponent, -1000));
}

}  // namespace gmnf

#pragma once
/// Four floats in one SSE register (every x86-64 CPU; the GCC and Clang
/// vector extension, so arithmetic works lane by lane): records of three
/// coordinates and one more value for the hot loops that run in single
/// precision (the vertex update's sweeps, the bilateral sums of Eq. 4, the
/// patches' mean normals and consistencies).

namespace gmnf {

typedef float Lanes4 __attribute__((vector_size(16)));

}  // namespace gmnf

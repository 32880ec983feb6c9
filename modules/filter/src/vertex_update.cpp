#include "gmnf/filter/vertex_update.hpp"

#include <utility>

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/huge_pages.hpp"

namespace gmnf {
namespace {

// 1 / (3 |F_v|) for the usual valences, so that a sweep multiplies instead of dividing.
constexpr int kTabulatedValences = 64;
struct InverseValences {
  double value[kTabulatedValences];
  constexpr InverseValences() : value() {
    for (int k = 1; k < kTabulatedValences; ++k) value[k] = 1.0 / (3.0 * k);
  }
};
constexpr InverseValences kInverseValence;

}  // namespace

void update_vertices(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                     const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                     const VertexUpdateParams& params, VertexUpdateWorkspace* workspace) {
  if (params.iterations < 0) throw Error("vertex_iterations must be >= 0, got " + std::to_string(params.iterations));
  if (normals.size() != triangles.size() || adjacency.face_count != triangles.size() ||
      adjacency.vertex_count != positions.size() ||
      adjacency.incident_others.size() != adjacency.vertex_faces.indices.size())
    throw Error("update_vertices: positions, triangles, adjacency and normals do not match");
  VertexUpdateWorkspace local;
  VertexUpdateWorkspace& w = workspace ? *workspace : local;
  if (params.iterations == 0) return;
  resize_huge(w.next_positions, positions.size());
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  const long long vertex_count = static_cast<long long>(positions.size());
  const CsrLists& vertex_faces = adjacency.vertex_faces;

#pragma omp parallel num_threads(threads)
  {
    // Each thread keeps its own copy of the two buffers' roles and swaps them
    // after every sweep; the barrier at the end of the sweep orders the steps.
    Vec3* current = positions.data();
    Vec3* next = w.next_positions.data();
    for (int step = 0; step < params.iterations; ++step) {
#pragma omp for schedule(static)
      for (long long v = 0; v < vertex_count; ++v) {
        const std::size_t vi = static_cast<std::size_t>(v);
        const Vec3 p = current[vi];
        const int first = vertex_faces.offsets[vi];
        const int last = vertex_faces.offsets[vi + 1];
        if (first == last || (params.fix_boundary && adjacency.boundary_vertex[vi])) {
          next[vi] = p;
          continue;
        }
        // sum_j n_j (n_j . (c_j - v)), with c_j - v = (a + b - 2 v) / 3 for the
        // other corners a, b; the 1/3 is applied once, after the sum.
        const Vec3 two_p = 2.0 * p;
        Vec3 move = Vec3::Zero();
        for (int k = first; k < last; ++k) {
          const std::size_t ks = static_cast<std::size_t>(k);
          const std::array<int, 2>& others = adjacency.incident_others[ks];
          const Vec3& n = normals[static_cast<std::size_t>(vertex_faces.indices[ks])];
          const Vec3 to_centroid_3 = current[others[0]] + current[others[1]] - two_p;
          move += n * n.dot(to_centroid_3);
        }
        const int valence = last - first;
        const double scale = valence < kTabulatedValences ? kInverseValence.value[valence] : 1.0 / (3.0 * valence);
        next[vi] = p + scale * move;
      }
      std::swap(current, next);
    }
  }
  // After an odd number of sweeps the result is in the workspace.
  if (params.iterations % 2 == 1) positions.swap(w.next_positions);
}

}  // namespace gmnf

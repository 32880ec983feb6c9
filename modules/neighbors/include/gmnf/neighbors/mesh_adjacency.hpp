#pragma once
/// Adjacency of a triangle mesh in flat arrays, built once from its triangles.
#include <array>
#include <cstdint>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/csr.hpp"

namespace gmnf {

struct MeshAdjacency {
  std::size_t vertex_count = 0;
  std::size_t face_count = 0;
  /// Faces incident to each vertex, ascending (F_v of Eq. 6).
  CsrLists vertex_faces;
  /// Faces sharing at least one vertex with each face, the face itself
  /// excluded, ascending: the vertex-based ring of Eq. 5, and with the face
  /// itself the guidance patch P_k of Sec. 3.
  CsrLists face_ring;
  /// For face f and k in {0,1,2}: the face across edge (t[k], t[k+1]), or -1
  /// on a boundary or non-manifold edge.
  std::vector<std::array<int, 3>> edge_neighbors;
  /// For face f and k: the index into `interior_edges` of edge (t[k], t[k+1]), or -1.
  std::vector<std::array<int, 3>> edge_ids;
  /// Each pair of faces sharing an edge, once, with first < second.
  std::vector<std::array<int, 2>> interior_edges;
  /// 1 for vertices on a boundary (or non-manifold) edge.
  std::vector<std::uint8_t> boundary_vertex;
};

/// Each vertex's faces, ascending (a counting sort over `triangles`; the
/// vertex_faces of mesh_adjacency). Throws gmnf::Error for an index out of range.
CsrLists vertex_face_lists(const std::vector<Triangle>& triangles, std::size_t vertex_count);

/// Builds the adjacency of `triangles` over `vertex_count` vertices. Edges
/// shared by more than two faces count as boundary. OpenMP-parallel.
MeshAdjacency mesh_adjacency(const std::vector<Triangle>& triangles, std::size_t vertex_count);

/// The vertices sharing an edge with each vertex, ascending (each edge in
/// the lists of both its ends).
CsrLists vertex_neighbors(const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency);
/// The same from each vertex's faces alone (vertex_face_lists), without the rest of the adjacency.
CsrLists vertex_neighbors(const std::vector<Triangle>& triangles, const CsrLists& vertex_faces);

/// Replaces each value by the mean of itself and its neighbours' mean
/// (`neighbors[v]`, as vertex_neighbors gives them), `passes` times, all
/// from the previous pass (so the same for any thread count); a value
/// without neighbours stays. T: double, Vec3 or anything with + and scaling.
template <typename T>
void average_with_neighbors(std::vector<T>& values, const CsrLists& neighbors, int passes) {
  std::vector<T> next(values.size());
  const long long count = static_cast<long long>(values.size());
  for (int pass = 0; pass < passes; ++pass) {
#pragma omp parallel for schedule(static)
    for (long long i = 0; i < count; ++i) {
      const std::size_t v = static_cast<std::size_t>(i);
      const std::size_t k = neighbors.count(v);
      if (k == 0) {
        next[v] = values[v];
        continue;
      }
      T around = values[static_cast<std::size_t>(*neighbors.begin(v))];
      for (const int* u = neighbors.begin(v) + 1; u != neighbors.end(v); ++u) around += values[static_cast<std::size_t>(*u)];
      next[v] = 0.5 * values[v] + 0.5 * around / static_cast<double>(k);
    }
    values.swap(next);
  }
}

/// Mean distance between the centroids of edge-adjacent faces: the length
/// unit of the guided filter's sigma_s and radius. Summed in fixed blocks
/// added in order, so the result does not depend on the thread count. 0 when
/// there are no interior edges.
double mean_adjacent_centroid_distance(const std::vector<Vec3>& centroids, const MeshAdjacency& adjacency);

}  // namespace gmnf

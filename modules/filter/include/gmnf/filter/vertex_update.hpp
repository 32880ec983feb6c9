#pragma once
/// Vertex positions from filtered face normals (Zhang et al. 2015, Eq. 6;
/// the iterative scheme of Sun et al. 2007 as used by Zheng et al. 2011).
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

struct VertexUpdateParams {
  int iterations = 10;        ///< v_iter: gradient steps of Eq. 6
  bool fix_boundary = false;  ///< keep vertices on boundary edges in place
  int threads = 0;            ///< OpenMP threads; 0: OpenMP's default
};

/// Reusable buffers, so that repeated calls allocate nothing.
struct VertexUpdateWorkspace {
  std::vector<Vec3> next_positions;
};

/// `params.iterations` steps of
///   v_i <- v_i + 1/|F_i| * sum_{f_j in F_i} n_j (n_j . (c_j - v_i))     (Eq. 6)
/// with the centroids c_j recomputed at every step, all vertices moved at
/// once (Jacobi: one sweep reads the previous step's positions only).
/// `normals` holds one target unit normal per face; zero normals (zero-area
/// faces) pull nothing. Isolated vertices stay where they are.
void update_vertices(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                     const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                     const VertexUpdateParams& params = {}, VertexUpdateWorkspace* workspace = nullptr);

}  // namespace gmnf

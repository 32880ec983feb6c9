#pragma once
/// Vertex positions from filtered face normals (Zhang et al. 2015, Eq. 6;
/// the iterative scheme of Sun et al. 2007 as used by Zheng et al. 2011).
#include <cstdint>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

/// How the vertices follow the filtered normals.
enum class VertexUpdate {
  Paper,     ///< Eq. 6 as published: every vertex takes its full step
  FlipSafe,  ///< Eq. 6 with steps shortened where they would fold a face (see update_vertices)
};

struct VertexUpdateParams {
  int iterations = 10;        ///< v_iter: gradient steps of Eq. 6
  bool fix_boundary = false;  ///< keep vertices on boundary edges in place
  int threads = 0;            ///< OpenMP threads; 0: OpenMP's default
  VertexUpdate mode = VertexUpdate::Paper;
};

/// Reusable buffers, so that repeated calls allocate nothing.
struct VertexUpdateWorkspace {
  std::vector<Vec3> next_positions;
  // flip-safe only
  std::vector<Vec3> start_normals;           ///< n_f before the update
  std::vector<double> floor;                 ///< least n_f . nbar_f allowed at the end of a step
  std::vector<std::uint8_t> halvings;        ///< per vertex, within one step
  std::vector<std::uint8_t> face_mark;
  std::vector<int> offending, candidates, touched, shortened, against;
};

/// What a flip-safe update did (zero for the paper update).
struct VertexUpdateReport {
  std::size_t steps_shortened = 0;  ///< vertex steps halved (or cancelled), summed over the sweeps
};

/// `params.iterations` steps of
///   v_i <- v_i + 1/|F_i| * sum_{f_j in F_i} n_j (n_j . (c_j - v_i))     (Eq. 6)
/// with the centroids c_j recomputed at every step, all vertices moved at
/// once (Jacobi: one sweep reads the previous step's positions only).
/// `normals` holds one target unit normal per face; zero normals (zero-area
/// faces) pull nothing. Isolated vertices stay where they are.
///
/// VertexUpdate::FlipSafe: after each sweep every face is checked; a face is
/// offending when its normal n would end the sweep with n . n0 <= 0 (n0 its
/// normal before the update; zero area counts as folded) or with
/// n . nbar < min(0, its value at the start of the sweep) (nbar its target:
/// a face that agrees with its target keeps agreeing, one that does not may
/// only turn towards it). The steps of the corners of offending faces are
/// halved, the faces around them checked again, until none offends; a step
/// halved 10 times is cancelled. Each sweep therefore ends in a state
/// where every face passes, because the state it started from passes (a face
/// whose three corners stay put is in that state). The result does not depend
/// on the thread count.
VertexUpdateReport update_vertices(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                   const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                                   const VertexUpdateParams& params = {}, VertexUpdateWorkspace* workspace = nullptr);

/// Faces an update folded: those whose normal after it points against their
/// normal before it (n . n0 <= 0, zero area included; faces that had zero
/// area before are not counted for this), or against their target normal
/// (n . nbar < 0) although they agreed with it before (n0 . nbar >= 0).
/// `normals_before` are unit (or zero) normals of the faces before the
/// update, `targets` the filtered normals it followed. OpenMP-parallel.
std::size_t count_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               const std::vector<Vec3>& normals_before, const std::vector<Vec3>& targets);

/// "paper" / "flip-safe".
std::string to_string(VertexUpdate mode);
VertexUpdate parse_vertex_update(const std::string& name);  ///< throws gmnf::Error

}  // namespace gmnf

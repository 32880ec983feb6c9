#pragma once
/// Vertex positions from filtered face normals (Zhang et al. 2015, Eq. 6;
/// the iterative scheme of Sun et al. 2007 as used by Zheng et al. 2011).
#include <cstdint>
#include <string>
#include <vector>

#include "gmnf/core/lanes.hpp"
#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"

namespace gmnf {

/// How the vertices follow the filtered normals.
enum class VertexUpdate {
  Paper,     ///< Eq. 6 as published: every vertex takes its full step
  FlipSafe,  ///< Eq. 6 with moves shortened where they would fold a face (see update_vertices)
  /// Eq. 6 with moves shortened where they would turn a face over; a face
  /// may end against its target (see update_vertices). What `--auto` uses.
  NoTurnover,
};

struct VertexUpdateParams {
  int iterations = 10;        ///< v_iter: gradient steps of Eq. 6
  bool fix_boundary = false;  ///< keep vertices on boundary edges in place
  int threads = 0;            ///< OpenMP threads; 0: OpenMP's default
  VertexUpdate mode = VertexUpdate::Paper;
  /// When set (one position per vertex): after the sweeps, and before the
  /// flip-safe check, boundary vertices are held within the drift of the
  /// interior from these positions (limit_boundary_drift(), quantile 0.9).
  const std::vector<Vec3>* drift_origin = nullptr;
};

/// One vertex's sweep of Eq. 6: I - M_v / |F_v| as its diagonal (xx, yy,
/// zz) with 1 / (3 |F_v|) in the fourth lane (0 for a vertex that stays
/// put) and its off-diagonal (xy, yz, zx, 0), and the first sweep's move. 48 bytes.
struct VertexSweep {
  Lanes4 diagonal, off_diagonal, first_move;
};

/// Per face: n . (a + b + c) at the start of an update, then, in each
/// sweep, n (n . (d_a + d_b + d_c)) for the corners' displacements d.
struct FaceTerm {
  union {
    double offset;
    Lanes4 pull;
  };
};

/// Reusable buffers, so that repeated calls allocate nothing.
struct VertexUpdateWorkspace {
  std::vector<VertexSweep> sweep;       ///< per vertex
  std::vector<Lanes4> move, next_move;  ///< per vertex, the displacement from the start
  std::vector<FaceTerm> face_term;      ///< per face
  // flip-safe and no-turnover only
  std::vector<Vec3> start_positions, start_normals;  ///< before the update
  std::vector<Vec3> unfold_moves;                    ///< per vertex: the tangential move of a turned-over face's corner
  std::vector<std::uint8_t> halvings;                ///< per vertex
  std::vector<std::uint8_t> face_mark, vertex_mark;  ///< claimed in the current round
  std::vector<std::uint8_t> vertex_cancel;           ///< per vertex: cancelled in the current round
  std::vector<int> offending;                        ///< the faces that fail
  std::vector<std::vector<int>> thread_touched, thread_candidates, thread_offending;  ///< per thread, per round
};

/// What a flip-safe or no-turnover update did (zero for the paper update).
struct VertexUpdateReport {
  std::size_t moves_shortened = 0;  ///< halvings (or cancellations) of a vertex's move
  std::size_t boundary_vertices_limited = 0;  ///< see VertexUpdateParams::drift_origin
};

/// `params.iterations` steps of
///   v_i <- v_i + 1/|F_i| * sum_{f_j in F_i} n_j (n_j . (c_j - v_i))     (Eq. 6)
/// with the centroids c_j recomputed at every step, all vertices moved at
/// once (Jacobi: one sweep reads the previous step's positions only).
/// `normals` holds one target unit normal per face; zero normals (zero-area
/// faces) pull nothing. Isolated vertices stay where they are.
///
/// VertexUpdate::FlipSafe: the same sweeps, then every face is checked at
/// the end of the update. A face that agreed with its target nbar
/// (n0 . nbar >= 0, n0 its normal before the update) fails when its normal n
/// turned over (n . n0 <= 0; zero area counts); any face fails when
/// n . nbar < min(n0 . nbar, cos 60 deg): a face within 60 degrees of its
/// target stays within 60 degrees, one further off may not turn further away
/// (so none that agreed with its target ends against it). A face the noise
/// turned over, against its target and against the sum of its edge
/// neighbours' normals before the update, is exempt: holding it would hold
/// its corners' moves back, and with noise in random directions such faces
/// are common. Eq. 6 moves a vertex along its faces' targets only, so a face
/// turned over within the surface stays turned over; before the check, the
/// corners of such faces (not on the boundary, not where their faces'
/// targets spread beyond 30 degrees from their mean) move half way to their
/// one-ring's centroid in the plane of their mean target. Fandisk0.3 with
/// noise of 0.4 mean edge lengths in random directions: `--auto` delta 6.753
/// with such faces held, 5.327 exempt, 3.068 unfolded (the defaults 6.288).
/// The moves (end - start) of the corners of failing faces are halved and the
/// faces around them checked again until none fails; a move halved 10 times
/// is cancelled, and so at once is every move of a face that would fail even
/// with its corners' moves shortened to 1/1024 (it fails to first order in
/// the move, as a face of zero area at the start whose moved normal is
/// against its target does: a heuristic, since halving might pass at some
/// fraction, but one that only cancels). The loop ends because a face whose corners are all back at
/// the start is as it was, which passes; the check is on the final positions
/// of all corners at once, so neighbours moving together (Jacobi) are
/// accounted for. Vertices that are corners of neither a failing face nor a
/// turned-over one keep the paper's result exactly. The result does not
/// depend on the thread count.
///
/// VertexUpdate::NoTurnover: the same, with the turn-over test alone. A face
/// fails when its normal turned over (n . n0 <= 0; zero area counts), a face
/// of zero area before the update when it opens against its target, and the
/// faces the noise turned over are exempt as above. No face is held within
/// 60 degrees of its target, so one may end against its target without
/// turning over (the report's faces_folded_by_update counts it). On 99
/// inputs (the scan benchmark's 36 scans, 10 scans of other shapes, the
/// shared and generated meshes, low-noise meshes) `--auto` with it instead of
/// flip-safe lowered delta on 53 and raised it on 5 (mean -0.075 degrees,
/// at most +0.11), with faces against the truth 1,232 in all instead of 976
/// (the paper's update several times more): the faces that flip-safe holds
/// hold their corners' moves back, and their neighbours keep their noise.
VertexUpdateReport update_vertices(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                   const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                                   const VertexUpdateParams& params = {}, VertexUpdateWorkspace* workspace = nullptr);

/// Faces an update folded: of the faces that agreed with their target normal
/// before it (n0 . nbar >= 0), those whose normal after it points against
/// their normal before it (n . n0 <= 0, zero area included; faces that had
/// zero area before are not counted for this) or against their target
/// (n . nbar < 0). A face against its target before (turned over by the
/// noise, or by an earlier update) is not counted, whatever it does.
/// `normals_before` are unit (or zero) normals of the faces before the
/// update, `targets` the filtered normals it followed. OpenMP-parallel.
std::size_t count_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               const std::vector<Vec3>& normals_before, const std::vector<Vec3>& targets);

/// "paper" / "flip-safe" / "no-turnover".
std::string to_string(VertexUpdate mode);
VertexUpdate parse_vertex_update(const std::string& name);  ///< throws gmnf::Error

}  // namespace gmnf

#pragma once
/// Repairs of a triangulated scan: folded faces out, small holes closed.
#include <cstddef>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// Faces of `triangles` that fold over their surroundings, one set of the
/// bits below per face (0: not folded). A face is folded
/// when its normal makes more than
///  - `fold_angle_deg` with the area-weighted mean normal of its edge
///    neighbours (faces sharing an edge with it), i.e. it lies turned over
///    against the faces around it, or
///  - the lower of `fold_angle_deg` and `point_fold_angle_deg` with the mean
///    of its three corners' point normals, each read with the sign
///    that agrees with the face's component (`component_of_face`, one sign
///    per component: the one that most of its area agrees with), i.e. it
///    faces away from the surface the points were sampled on.
/// Greedy projection leaves such faces where its projection onto a tangent
/// plane folds, at sharp edges and thin parts; a fold pair (two faces over
/// one edge, normals nearly opposite) is told apart by both tests, since only
/// the turned-over face disagrees with its other neighbours and with the points.
/// The faces a folded face is turned over against (edge neighbours beyond
/// the same angle) are marked too: removing both leaves a hole whose outline
/// is not twisted, so that fill_holes() can close it.
/// `point_normals` may be empty (then only the neighbour test applies).
/// The point normals, fitted over a dozen neighbours, stay close to the
/// surface where a noisy face leans with its neighbours, hence the second,
/// lower angle (FoldAngleRule::point_fold_angle). Throws gmnf::Error for an
/// angle outside [0, 180].
/// Why find_folded_faces() marked a face (bits; 0: not folded).
constexpr char kFoldedAgainstNeighbours = 1;  ///< beyond the angle from its edge neighbours
constexpr char kFoldedAgainstPoints = 2;      ///< beyond the angle from its corners' point normals
constexpr char kFoldPartner = 4;              ///< a folded face lies turned over against it

std::vector<char> find_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals,
                                    const std::vector<int>& component_of_face, double fold_angle_deg = 90.0,
                                    double point_fold_angle_deg = 80.0);

/// How choose_fold_angle() sets the angle triangulate() gives
/// find_folded_faces(): the less the faces of a mesh deviate from their
/// surroundings, the smaller the deviation that marks a fold. A face's
/// deviation is the angle between its normal and the area-weighted mean normal
/// of its edge neighbours (the surroundings of find_folded_faces()'s first
/// test); noise raises it. On the 40,000-point uniform scans of the shared
/// originals its 90th percentile is 4 to 11 degrees noise-free, 5 to 7 at
/// noise 0.0002 x the bounding-box diagonal, 41 at 0.0005 and 56 at 0.001.
/// The angle used is factor x that quantile, clamped to [fold_angle_min,
/// fold_angle]: on a noise-free or nearly noise-free scan, faces turned over
/// by less than 90 degrees (folds at sharp edges) are found too, and on a
/// noisy one no more faces go than with fold_angle alone.
struct FoldAngleRule {
  double fold_angle = 90.0;      ///< the most, degrees (TriangulateParams::fold_angle)
  double fold_angle_min = 60.0;  ///< the least, degrees; at or above fold_angle: fold_angle, fixed
  double quantile = 0.9;         ///< of the faces' deviations (nearest rank), in (0, 1]
  double factor = 2.0;           ///< the angle is this many times the quantile
  /// The most for the test against the corners' point normals, degrees
  /// (TriangulateParams::point_fold_angle): the point normals, fitted over a
  /// dozen neighbours, stay close to the surface where a noisy face's edge
  /// neighbours do not.
  double point_fold_angle = 80.0;
};

/// What choose_fold_angle() chose, with what it measured.
struct FoldAngleChoice {
  double fold_angle_used = 90.0;  ///< the angle to give find_folded_faces(), degrees
  /// The angle of its test against the point normals: the lower of
  /// fold_angle_used and FoldAngleRule::point_fold_angle, degrees.
  double point_fold_angle_used = 80.0;
  /// FoldAngleRule::quantile (the 90th percentile by default) of the faces'
  /// deviations, degrees (faces with an edge neighbour and an area only);
  /// NaN when there is none.
  double face_deviation_p90 = 0.0;
};
/// Throws gmnf::Error for an angle outside [0, 180], a quantile outside (0, 1]
/// or a factor that is negative or not finite.
FoldAngleChoice choose_fold_angle(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                  const FoldAngleRule& rule = {});

/// find_folded_faces() at the two angles choose_fold_angle() chooses
/// (FoldAngleChoice), the faces' surroundings built once for both; `choice`
/// (may be null) receives them.
std::vector<char> find_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals,
                                    const std::vector<int>& component_of_face, const FoldAngleRule& rule,
                                    FoldAngleChoice* choice = nullptr);

/// What fill_holes() did.
struct HoleFillReport {
  std::size_t boundary_loops = 0;  ///< loops before filling
  std::size_t holes_filled = 0;
  std::size_t faces_added = 0;
  std::size_t holes_too_large = 0;  ///< more than max_hole_edges edges
  std::size_t holes_refused = 0;    ///< not simple (a vertex twice), or a face could not go in
  std::size_t holes_widened = 0;    ///< of holes_filled: closed once the faces they turned against were removed
  std::size_t faces_replaced = 0;   ///< faces removed by widenings and not back in the mesh (the new faces are in faces_added)
};

/// The largest max_hole_edges accepted: loops of more than 30 edges are
/// filled by a programme of n^2 entries (12 MB at 500) and n^3 steps.
constexpr std::size_t kMaxHoleEdges = 500;

/// Closes every boundary loop of at most `max_hole_edges` edges (0: none)
/// with triangles between its corners (no new vertices): of all the
/// triangulations of the loop, the one whose largest dihedral angle (between
/// new faces, and between a new face and the face across its loop edge) is
/// smallest, then the one of least area (Liepa 2003, "Filling holes in
/// meshes", Sec. 3.1; exact dynamic programming, O(n^4) per loop, for loops
/// of up to 30 edges; longer ones by Liepa's O(n^3) recursion, which counts
/// the angle across a sub-polygon's closing edge without the triangle beyond
/// it and so may miss the exact optimum). Faces are
/// ordered like their neighbours. A loop that visits a vertex twice, that
/// turns against the faces around it (a pocket behind the surface), whose
/// every triangulation would reuse an edge of the mesh, or whose best
/// triangulation still has a face turned against the face across a loop
/// edge is refused, and so is one where a new face would face away from its
/// corners' `point_normals` (one per vertex, each loop read with the sign
/// that agrees with its faces; empty: no such test). A hole refused because
/// a face turned against the face across is tried once more with those
/// faces removed (they are part of the fold the hole sits in); if the wider
/// hole cannot be closed either, they go back and the hole stays open
/// (holes_refused). Vertex handles are kept (no vertex is deleted).
/// The outer boundary of an open scan is a loop too: max_hole_edges bounds
/// what counts as a hole, so keep it well below the scan's outer boundary.
HoleFillReport fill_holes(Mesh& mesh, std::size_t max_hole_edges, const std::vector<Vec3>& point_normals = {});

}  // namespace gmnf

#pragma once
/// Point cloud to triangle mesh: clean-up (non-finite points, voxel grid,
/// exact duplicates), normal estimation and orientation, greedy projection
/// triangulation (Marton, Rusu, Beetz, ICRA 2009, as implemented by PCL),
/// then orientation repair and insertion into the halfedge mesh.
#include <cstddef>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/core/orientation_repair.hpp"
#include "gmnf/core/point_cloud.hpp"
#include "gmnf/core/progress.hpp"
#include "gmnf/triangulate/mesh_repair.hpp"
#include "gmnf/triangulate/normals.hpp"
#include "gmnf/triangulate/outward_orientation.hpp"

namespace gmnf {

/// About what the guided filter (with `auto`) holds per point of the cloud it
/// filters the triangulation of, from its peak: 283 MB for the 402,637 faces
/// (209,280 points) of the mug scan, 53 MB for Bunny0.2's 69,451 faces, so
/// about 700 bytes a face, and greedy projection makes about two faces a
/// point. The scan pipeline's triangulation warms this much (gmnf::PageWarmer).
constexpr std::size_t kWarmBytesPerPointForGuidedFilter = 1400;

/// Parameters of triangulate(). Angles are in degrees; lengths in the cloud's unit.
struct TriangulateParams {
  // --- clean-up
  double voxel_size = 0.0;         ///< voxel-grid leaf size (PCL VoxelGrid); 0: no downsampling
  bool remove_duplicates = true;   ///< drop exact duplicate points (they break the triangulator)

  // --- normals (as estimate_normals(): PCL NormalEstimationOMP, PCA of the neighbourhood)
  int normal_k = 20;               ///< neighbours per normal; used when normal_radius is 0
  double normal_radius = 0.0;      ///< > 0: all neighbours within this radius instead of k
  bool use_cloud_normals = true;   ///< use the cloud's own normals when it has any finite one (points without one are dropped)
  NormalOrientation orientation = NormalOrientation::Auto;
  int orientation_k = 10;          ///< neighbours per point in the propagation graph

  // --- greedy projection (pcl::GreedyProjectionTriangulation)
  double search_radius = 0.0;      ///< longest edge; 0: auto = auto_radius_factor * mu * mean NN spacing
  double auto_radius_factor = 2.0; ///< see search_radius: the cap binds only past twice the mean spacing
  double mu = 2.5;                 ///< neighbourhood radius = mu * distance to the nearest neighbour
  int max_nearest_neighbors = 100; ///< neighbours considered per fringe point
  double max_surface_angle = 45.0; ///< neighbours whose normal deviates more are ignored (degrees)
  double min_angle = 10.0;         ///< smallest triangle angle aimed for (degrees)
  double max_angle = 120.0;        ///< largest triangle angle allowed (degrees)
  bool normal_consistency = true;  ///< trust the normal signs (true) or let PCL flip them as it goes
  bool consistent_vertex_ordering = true;  ///< ask PCL to order triangle vertices consistently

  // --- mesh repair
  /// Remove faces folded over their surroundings: normal more than the fold
  /// angle (degrees) from their edge neighbours' normals, or more than the
  /// lower of it and point_fold_angle from their points' normals
  /// (find_folded_faces()). The fold angle is at most fold_angle; 180 keeps
  /// every face (no repair, whatever point_fold_angle is).
  double fold_angle = 90.0;
  /// The fold angle drops towards this on a surface sampled with little
  /// noise (choose_fold_angle(): twice the 90th percentile of the faces'
  /// deviation from their edge neighbours, clamped to [fold_angle_min,
  /// fold_angle]); at or above fold_angle, fold_angle is used as it is.
  double fold_angle_min = 60.0;
  /// The test against the corners' point normals uses at most this angle
  /// (degrees; the fold angle when that is lower). A noisy face leans with
  /// its edge neighbours, but the point normals (fitted over normal_k
  /// neighbours) stay close to the surface. At noise 0.002 x the bounding-box
  /// diagonal, 80 instead of 90 took the faces against the original from 0.35
  /// to 1.20 % down to 0.18 to 0.86 % on 40,000-point scans of nine shapes,
  /// for 1 to 2 % fewer faces (docs/reference.md, "Folds and holes").
  double point_fold_angle = 80.0;
  /// Close boundary loops of at most this many edges (fill_holes()): the holes
  /// greedy projection and the fold removal leave; 0 fills none. The default
  /// closes the gaps of a randomly (uniformly) sampled surface, where greedy
  /// projection's mu leaves holes of 30 to 100 edges (noise-free 20,000-point
  /// scans of Bunny0.2 and Block0.4: boundary edges 5,125 -> 3,171 and 5,769
  /// -> 3,914 against 30 edges, delta 5.747 -> 5.752 and 2.980 -> 2.990
  /// degrees), and leaves the outer boundary of a partial scan (hundreds to
  /// thousands of edges) open; a loop that runs the other way round than the
  /// faces along it (the rim of a nearly flat patch) is refused whatever its
  /// size. At most kMaxHoleEdges (500).
  std::size_t max_hole_edges = 100;
  std::size_t min_component_faces = 20;  ///< remove components with fewer faces; 0 keeps all

  int threads = 0;                 ///< OpenMP threads; 0: omp_get_max_threads() (OMP_NUM_THREADS)

  /// Memory for what comes after, bytes per point used: while greedy
  /// projection runs on one core, another thread (when a second core is free
  /// and `threads` is not 1) touches this much and
  /// leaves it to the executables' operator new (gmnf::PageWarmer), which
  /// hands it to the next large requests. 0 (the default): none. For a guided
  /// filter of the mesh, kWarmBytesPerPointForGuidedFilter; more than the
  /// later stages use raises the peak memory.
  std::size_t warm_bytes_per_point = 0;

  /// The normal-estimation part, as estimate_normals() takes it.
  NormalParams normal_params() const { return {normal_k, normal_radius, orientation, orientation_k, threads}; }
};

/// Wall time of one step of triangulate().
struct StepTiming {
  std::string step;
  double seconds = 0.0;
};

/// What triangulate() did. No point and no face is lost without being counted.
struct TriangulateReport {
  std::size_t points_in = 0;            ///< points in the cloud, including non-finite ones
  std::size_t points_finite = 0;        ///< points with three finite coordinates
  std::size_t points_after_voxel = 0;   ///< after voxel-grid downsampling (= points_finite without it)
  std::size_t points_duplicate = 0;     ///< exact duplicates removed
  std::size_t points_without_normal = 0;  ///< too few neighbours for a normal; not triangulated
  std::size_t points_used = 0;          ///< points given to greedy projection
  std::size_t triangles = 0;            ///< triangles greedy projection produced
  std::size_t faces = 0;                ///< faces in the output mesh
  std::size_t vertices = 0;             ///< vertices in the output mesh (points in no face are left out)
  std::size_t faces_flipped = 0;        ///< triangles reversed by the orientation repair
  std::size_t orientation_conflicts = 0;  ///< shared edges still used in the same direction by two faces
  std::size_t nonmanifold_edges = 0;    ///< edges of greedy projection's output used by three or more triangles
  std::size_t faces_refused = 0;        ///< would make an edge or vertex non-manifold
  std::size_t faces_degenerate = 0;     ///< a vertex repeated within the triangle
  std::size_t faces_duplicate = 0;      ///< same three vertices as an earlier triangle
  std::size_t faces_folded = 0;         ///< folded faces and fold partners removed (fold_angle_used), not put back
  std::size_t folds_kept = 0;           ///< fold partners put back: their hole could not be closed
  double fold_angle_used = 0.0;         ///< the angle find_folded_faces() was given (choose_fold_angle()); fold_angle when 180
  /// The angle of its test against the point normals: the lower of
  /// fold_angle_used and point_fold_angle; fold_angle when 180 (no repair).
  double point_fold_angle_used = 0.0;
  /// choose_fold_angle()'s measure of the noise, degrees; NaN when nothing was
  /// measured (fold_angle 180, or no face with an edge neighbour)
  double face_deviation_p90 = 0.0;
  std::size_t boundary_loops_before = 0;  ///< boundary loops of the mesh before the holes were filled
  std::size_t holes_filled = 0;         ///< loops of at most max_hole_edges edges closed
  std::size_t hole_faces = 0;           ///< faces added to close them
  std::size_t holes_too_large = 0;      ///< loops left open: more than max_hole_edges edges
  std::size_t holes_refused = 0;        ///< loops left open: not simple, twisted, or a pocket (fill_holes())
  std::size_t holes_widened = 0;        ///< of holes_filled: closed after the faces they turned against were removed
  std::size_t hole_faces_replaced = 0;  ///< faces widenings removed and not back in the mesh (hole_faces counts what replaced them)
  std::size_t components_removed = 0;   ///< components with fewer than min_component_faces faces
  std::size_t faces_removed = 0;        ///< faces of the removed components
  std::size_t components = 0;           ///< connected components of the output mesh
  std::size_t boundary_loops = 0;       ///< closed boundary loops of the output mesh
  long euler_characteristic = 0;        ///< V - E + F of the output mesh
  std::string normals;                  ///< "estimated" or "cloud"
  std::string orientation;              ///< "viewpoint", "propagated" or "outward" (auto without a viewpoint)
  // Which rule gave each component of greedy projection's output its sign
  // (components over edges shared by two faces, before insertion):
  std::size_t components_by_point_normals = 0;  ///< agree with the point normals (viewpoint, propagated, or
                                                ///< outward: small, with no larger one in their group)
  std::size_t components_by_signed_volume = 0;  ///< outward, closed: positive enclosed volume
  std::size_t components_by_ray_parity = 0;     ///< outward, open inside a closed surface: ray crossing parity
  std::size_t components_by_centroid = 0;       ///< outward, open patch: away from its centroid
  std::size_t components_by_group = 0;          ///< outward, small: as the larger components of their group
  std::size_t components_reversed = 0;          ///< outward: components turned over as a whole
  double mean_spacing = 0.0;            ///< mean nearest-neighbour spacing of the points used
  double search_radius = 0.0;           ///< the search radius used (resolved when auto)
  std::vector<StepTiming> timings;      ///< per step, in order
  double total_seconds = 0.0;
};

struct TriangulateResult {
  Mesh mesh;
  /// Per output vertex, the index of its point in the input cloud (with a
  /// voxel grid: the input point nearest to the voxel centroid).
  std::vector<std::size_t> source_indices;
  TriangulateReport report;
};

/// Triangulates the finite points of `cloud`. Throws gmnf::Error when the
/// cloud is empty, has no finite point, has fewer than three points left
/// after clean-up, or a parameter is out of range; and when no face is left
/// (greedy projection made none, or all were refused, removed as folded or
/// in components below min_component_faces): the message says which, with
/// the counts, instead of an empty mesh.
TriangulateResult triangulate(const PointCloud& cloud, const TriangulateParams& params = {},
                              const Progress& progress = {});

// --- the steps, usable on their own --------------------------------------

/// Flips each normal so that it points towards `viewpoint`.
void orient_normals_towards(const std::vector<Vec3>& points, const Vec3& viewpoint, std::vector<Vec3>& normals);

/// Consistent normal signs by propagation along a minimum spanning tree of
/// the k-NN graph with weights 1 - |n_i . n_j| (Hoppe et al. 1992, Sec. 3.3)
/// plus |n_i . d| |n_j . d|, d the unit vector from p_i to p_j: neighbours
/// across a thin sheet (a plate two or three spacings thick) have parallel
/// normals too, but their offset runs along both, so the sign goes round
/// through the sheet's own surface instead of jumping across it.
/// Each connected part of the graph is seeded at its highest point (largest z),
/// whose normal is made to point to +z. Returns the number of graph components;
/// `component_of_point`, when given, gets each point's component (0-based).
/// Points and normals must be finite (gmnf::Error names the first that is not).
std::size_t orient_normals_by_propagation(const std::vector<Vec3>& points, std::vector<Vec3>& normals, int k = 10,
                                          int threads = 0, std::vector<int>* component_of_point = nullptr);

/// Reverses the normals of each component (labels as orient_normals_by_propagation
/// gives them) whose normals point towards its centroid rather than away from
/// it: the mean of n_i . (p_i - c) / |p_i - c| below -0.05. A flat patch (mean
/// near 0) keeps its sign. Right for closed and convex-ish objects and for a
/// cap seen from outside; the mesh-level rule of orient_components_outward()
/// decides again after triangulation. Returns the components reversed.
std::size_t orient_point_components_outward(const std::vector<Vec3>& points, std::vector<Vec3>& normals,
                                            const std::vector<int>& component_of_point);

/// The closed loops of boundary halfedges of `mesh`, each in traversal order
/// (next_halfedge_handle), and their number.
std::vector<std::vector<Mesh::HalfedgeHandle>> boundary_loops(const Mesh& mesh);
std::size_t count_boundary_loops(const Mesh& mesh);

}  // namespace gmnf

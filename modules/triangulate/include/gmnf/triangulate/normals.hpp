#pragma once
/// Point normals of a cloud: PCA over a neighbourhood (PCL NormalEstimationOMP),
/// then a consistent sign (towards the viewpoint, or by MST propagation,
/// Hoppe et al. 1992). The same steps triangulate() runs before greedy projection.
#include <cstddef>
#include <string>

#include "gmnf/core/point_cloud.hpp"
#include "gmnf/core/progress.hpp"

namespace gmnf {

/// How point normals get a consistent sign.
enum class NormalOrientation {
  Auto,       ///< Viewpoint when the sensor position is known (a stated, non-default PCD VIEWPOINT,
              ///< or an organized cloud: sensor at the origin), else Propagate and then, per
              ///< component, the outward sign (orient_point_components_outward(); after
              ///< triangulation orient_components_outward() decides per mesh component)
  Viewpoint,  ///< flip every normal towards the viewpoint origin (the origin when none is stated)
  Propagate,  ///< minimum spanning tree over the k-NN graph, weights 1 - |n_i . n_j| (Hoppe et al. 1992)
              ///< plus |n_i . d| |n_j . d| (d the unit offset; see orient_normals_by_propagation())
};

/// Parameters of estimate_normals(); lengths in the cloud's unit.
struct NormalParams {
  int normal_k = 20;               ///< neighbours per normal; used when normal_radius is 0
  double normal_radius = 0.0;      ///< > 0: all neighbours within this radius instead of k
  NormalOrientation orientation = NormalOrientation::Auto;
  int orientation_k = 10;          ///< neighbours per point in the propagation graph
  int threads = 0;                 ///< OpenMP threads; 0: omp_get_max_threads() (OMP_NUM_THREADS)
};

/// What estimate_normals() did. points_in = points_non_finite + points_without_normal + points_with_normal.
struct NormalsReport {
  std::size_t points_in = 0;              ///< points in the cloud, including non-finite ones
  std::size_t points_non_finite = 0;      ///< points with a non-finite coordinate (NaN normal)
  std::size_t points_without_normal = 0;  ///< finite, but too few neighbours for a normal (NaN normal)
  std::size_t points_with_normal = 0;     ///< finite unit normals, consistently oriented
  std::size_t orientation_components = 0; ///< parts of the propagation graph, each seeded on its own (0 with viewpoint)
  std::string orientation;                ///< "viewpoint", "propagated" or "outward" (auto, no viewpoint)
  double estimation_seconds = 0.0;
  double orientation_seconds = 0.0;
  double total_seconds = 0.0;
};

/// Replaces cloud.normals with one estimated, oriented unit normal per point;
/// the cloud's size and order stay the same, and points that are non-finite
/// or have too few neighbours get a NaN normal. Throws gmnf::Error when the
/// cloud has fewer than three finite points or a parameter is out of range.
NormalsReport estimate_normals(PointCloud& cloud, const NormalParams& params = {}, const Progress& progress = {});

/// Throws gmnf::Error naming `element` when a parameter is out of range.
void validate_normal_params(const NormalParams& params, const std::string& element = "normal parameters");

}  // namespace gmnf

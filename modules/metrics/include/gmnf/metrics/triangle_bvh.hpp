#pragma once
/// A bounding-volume hierarchy over triangles for exact closest-point and
/// ray queries (axis-aligned boxes, median splits, up to 4 triangles a leaf).
#include <limits>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// The closest point of the indexed surface to a query.
struct ClosestHit {
  int face = -1;  ///< index into the triangles given to the BVH; -1 when none within the bound
  Vec3 point = Vec3::Zero();
  double squared_distance = std::numeric_limits<double>::infinity();
};

/// The first triangle a ray meets.
struct RayHit {
  int face = -1;  ///< -1 when the ray meets nothing before t_max
  double t = std::numeric_limits<double>::infinity();  ///< hit point = origin + t * direction
};

class TriangleBVH {
 public:
  TriangleBVH() = default;
  /// Indexes the triangles (positions are copied). Degenerate triangles are
  /// kept: their closest points are those of their edges. Deterministic.
  TriangleBVH(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles);
  explicit TriangleBVH(const TriangleSoup& soup) : TriangleBVH(soup.positions, soup.triangles) {}

  std::size_t size() const { return face_of_.size(); }

  /// The exact closest point over all triangles (boxes only prune what cannot
  /// be closer). Ties go to the triangle met first; safe from several threads.
  /// Only triangles closer than sqrt(max_squared_distance) are considered.
  ClosestHit closest(const Vec3& query,
                     double max_squared_distance = std::numeric_limits<double>::infinity()) const;

  /// First intersection with t in (t_min, t_max) (Moller-Trumbore, both sides
  /// of each triangle). `direction` need not be unit length.
  RayHit first_hit(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const;

  /// Number of triangles the ray meets with t in (t_min, t_max), both sides
  /// counted (a ray through a shared edge may count both triangles). The
  /// parity of the count says inside or outside of a closed surface.
  std::size_t count_hits(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const;

 private:
  struct Node {
    double lo[3], hi[3];
    int first;  ///< leaf: first triangle slot; inner: index of the right child (the left one is next)
    int count;  ///< leaf: triangles (> 0); inner: 0
  };
  std::vector<Node> nodes_;
  std::vector<double> corners_;  ///< 9 coordinates per triangle slot, in leaf order
  std::vector<int> face_of_;     ///< triangle slot -> index in the input
  struct Builder;
  template <typename OnHit>
  void trace(const Vec3& origin, const Vec3& direction, double t_min, double t_max, OnHit&& on_hit) const;
};

}  // namespace gmnf

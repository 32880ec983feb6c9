#pragma once
/// Exact spatial queries over a fixed set of points: a FLANN k-d tree
/// (single tree, exact search, no result cap).
#include <memory>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

class PointIndex {
 public:
  /// Indexes `points` (copied; non-finite points must not be passed).
  explicit PointIndex(const std::vector<Vec3>& points, int leaf_size = 10);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  std::size_t size() const;

  /// All points p with |p - query| <= radius, in no particular order, into
  /// `indices` (cleared first). Exact in double precision; safe to call from
  /// several threads at once.
  void radius_search(const Vec3& query, double radius, std::vector<int>& indices) const;

  /// The k nearest points (fewer when the index holds fewer), nearest first.
  void nearest(const Vec3& query, int k, std::vector<int>& indices, std::vector<double>& squared_distances) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Mean distance from each finite point to its nearest other finite point
/// (0 for fewer than two finite points). Coincident points count as 0.
/// Isolated points, whose nearest neighbour is more than
/// kIsolatedSpacingFactor times the median distance away, are left out: a
/// single stray point 1,000 units from a unit sphere of 20,000 points made the
/// plain mean 8 times the sphere's spacing, and the triangulation's search
/// radius with it.
double mean_nearest_neighbor_spacing(const std::vector<Vec3>& points);
inline constexpr double kIsolatedSpacingFactor = 10.0;

}  // namespace gmnf

#include "gmnf/neighbors/point_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <flann/flann.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/core/ordered_sums.hpp"

namespace gmnf {
namespace {

using Tree = flann::KDTreeSingleIndex<flann::L2_Simple<double>>;

// Collects every point within a radius, inclusive and in double precision.
// FLANN's own radiusSearch takes the squared radius as a float and caps results
// unless told otherwise; a result set of our own avoids both pitfalls.
class InclusiveRadiusSet : public flann::ResultSet<double> {
 public:
  InclusiveRadiusSet(double squared_radius, std::vector<int>& out)
      : squared_radius_(squared_radius), out_(out),
        // The tree adds a point only when dist < worstDist(): widen by one ulp-ish factor and filter exactly below.
        search_bound_(squared_radius * (1.0 + 1e-12) + 1e-300) {}
  bool full() const override { return true; }
  void addPoint(double dist, size_t index) override {
    if (dist <= squared_radius_) out_.push_back(static_cast<int>(index));
  }
  double worstDist() const override { return search_bound_; }

 private:
  double squared_radius_;
  std::vector<int>& out_;
  double search_bound_;
};

}  // namespace

struct PointIndex::Impl {
  std::vector<double> coordinates;
  std::unique_ptr<Tree> tree;
  std::size_t count = 0;
};

PointIndex::PointIndex(const std::vector<Vec3>& points, int leaf_size) : impl_(std::make_unique<Impl>()) {
  impl_->count = points.size();
  impl_->coordinates.resize(points.size() * 3);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw Error("PointIndex: non-finite point", "", "point " + std::to_string(i));
    for (int k = 0; k < 3; ++k) impl_->coordinates[3 * i + k] = points[i][k];
  }
  if (points.empty()) return;
  flann::Matrix<double> matrix(impl_->coordinates.data(), points.size(), 3);
  impl_->tree = std::make_unique<Tree>(matrix, flann::KDTreeSingleIndexParams(leaf_size, /*reorder=*/true));
  impl_->tree->buildIndex();
}

PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

std::size_t PointIndex::size() const { return impl_->count; }

void PointIndex::radius_search(const Vec3& query, double radius, std::vector<int>& indices) const {
  indices.clear();
  if (!impl_->tree || !(radius >= 0.0)) return;
  InclusiveRadiusSet results(radius * radius, indices);
  flann::SearchParams params;
  params.checks = flann::FLANN_CHECKS_UNLIMITED;
  params.eps = 0.0f;
  const double q[3] = {query.x(), query.y(), query.z()};
  impl_->tree->findNeighbors(results, q, params);
}

void PointIndex::nearest(const Vec3& query, int k, std::vector<int>& indices,
                         std::vector<double>& squared_distances) const {
  indices.clear();
  squared_distances.clear();
  if (!impl_->tree || k <= 0) return;
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(k), impl_->count);
  flann::KNNSimpleResultSet<double> results(n);
  flann::SearchParams params;
  params.checks = flann::FLANN_CHECKS_UNLIMITED;
  const double q[3] = {query.x(), query.y(), query.z()};
  impl_->tree->findNeighbors(results, q, params);
  std::vector<size_t> found(results.size());
  squared_distances.resize(results.size());
  results.copy(found.data(), squared_distances.data(), found.size(), /*sorted=*/true);
  indices.assign(found.begin(), found.end());
}

double mean_nearest_neighbor_spacing(const std::vector<Vec3>& points) {
  std::vector<Vec3> finite;
  finite.reserve(points.size());
  for (const Vec3& p : points)
    if (p.allFinite()) finite.push_back(p);
  if (finite.size() < 2) return 0.0;
  const PointIndex index(finite);
  const long long count = static_cast<long long>(finite.size());
  std::vector<double> spacing(finite.size());
#pragma omp parallel
  {
    std::vector<int> found;
    std::vector<double> distances;
#pragma omp for schedule(static)
    for (long long i = 0; i < count; ++i) {
      index.nearest(finite[static_cast<std::size_t>(i)], 2, found, distances);
      // The nearest hit is the point itself (distance 0) unless a duplicate sits there too.
      spacing[static_cast<std::size_t>(i)] = distances.size() > 1 ? std::sqrt(distances[1]) : 0.0;
    }
  }
  std::vector<double> sorted = spacing;
  auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  // With a median of 0 (mostly coincident points) nothing counts as isolated.
  const double isolated = *middle > 0.0 ? kIsolatedSpacingFactor * *middle : std::numeric_limits<double>::infinity();
  // The same sum on any thread count (the search radius of the triangulation follows it).
  OrderedSums<2> kept(count);  // the spacings kept, and how many
#pragma omp parallel
  {
    OrderedSums<2>::Accumulator sum(kept);
#pragma omp for schedule(static, kept.group)
    for (long long i = 0; i < count; ++i) {
      const double d = spacing[static_cast<std::size_t>(i)];
      if (d <= isolated) sum.add(i, {d, 1.0});
    }
  }
  const std::array<double, 2> total = kept.total();
  return total[0] / total[1];
}

}  // namespace gmnf

#include "gmnf/neighbors/face_neighborhoods.hpp"

#include <algorithm>

#include "gmnf/core/error.hpp"

namespace gmnf {

CsrLists topological_neighborhoods(const MeshAdjacency& adjacency) {
  return build_csr_parallel(adjacency.face_count, [&](std::size_t f, std::vector<int>& out) {
    const std::size_t start = out.size();
    out.insert(out.end(), adjacency.face_ring.begin(f), adjacency.face_ring.end(f));
    out.push_back(static_cast<int>(f));
    std::inplace_merge(out.begin() + static_cast<std::ptrdiff_t>(start), out.end() - 1, out.end());
  }, /*expected_per_item=*/16);
}

CsrLists geometric_neighborhoods(const std::vector<Vec3>& centroids, const MeshAdjacency& adjacency, double radius) {
  if (centroids.size() != adjacency.face_count)
    throw Error("geometric_neighborhoods: " + std::to_string(centroids.size()) + " centroids for " +
                std::to_string(adjacency.face_count) + " faces");
  if (!(radius > 0.0)) throw Error("geometric_neighborhoods: the radius must be positive");
  const std::size_t n = centroids.size();
  for (std::size_t f = 0; f < n; ++f)
    if (!centroids[f].allFinite())
      throw Error("geometric_neighborhoods: the centroid of face " + std::to_string(f) + " is not finite");
  const double squared_radius = radius * radius;

  // Per thread: stamp[g] == f + 1 marks g as reached from f, so nothing is
  // cleared per face.
  std::vector<std::vector<int>> stamps(static_cast<std::size_t>(omp_get_max_threads()));

  return build_csr_parallel(n, [&](std::size_t f, std::vector<int>& out) {
    std::vector<int>& stamp = stamps[static_cast<std::size_t>(omp_get_thread_num())];
    if (stamp.size() != n) assign_huge(stamp, n, 0);
    const int reached = static_cast<int>(f) + 1;
    const Vec3& c = centroids[f];
    // Breadth-first search from f over shared vertices, entering only faces
    // whose centroid lies within the radius; `out` is the queue. The distance
    // is summed as a k-d tree radius search sums it (x, then y, then z), so
    // the set is the ball's faces connected to f, exactly.
    const std::size_t start = out.size();
    out.push_back(static_cast<int>(f));
    stamp[f] = reached;
    for (std::size_t head = start; head < out.size(); ++head) {
      const std::size_t g = static_cast<std::size_t>(out[head]);
      for (const int* h = adjacency.face_ring.begin(g); h != adjacency.face_ring.end(g); ++h) {
        const std::size_t hs = static_cast<std::size_t>(*h);
        if (stamp[hs] == reached) continue;
        const Vec3& d = centroids[hs];
        const double dx = c.x() - d.x(), dy = c.y() - d.y(), dz = c.z() - d.z();
        double distance = dx * dx;
        distance += dy * dy;
        distance += dz * dz;
        if (distance <= squared_radius) {
          stamp[hs] = reached;
          out.push_back(*h);
        }
      }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
  }, /*expected_per_item=*/48);
}

}  // namespace gmnf

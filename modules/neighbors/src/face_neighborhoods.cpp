#include "gmnf/neighbors/face_neighborhoods.hpp"

#include <algorithm>

#include "gmnf/core/error.hpp"
#include "gmnf/core/sort_distinct.hpp"

namespace gmnf {

CsrLists topological_neighborhoods(const MeshAdjacency& adjacency) {
  return build_csr_parallel(adjacency.face_count, [&](std::size_t f, std::vector<int>& out) {
    const std::size_t start = out.size();
    out.insert(out.end(), adjacency.face_ring.begin(f), adjacency.face_ring.end(f));
    out.push_back(static_cast<int>(f));
    std::inplace_merge(out.begin() + static_cast<std::ptrdiff_t>(start), out.end() - 1, out.end());
  }, /*expected_per_item=*/16);
}

CsrLists geometric_neighborhoods(const std::vector<Vec3>& centroids, const std::vector<Triangle>& triangles,
                                 const MeshAdjacency& adjacency, double radius) {
  if (centroids.size() != adjacency.face_count || triangles.size() != adjacency.face_count)
    throw Error("geometric_neighborhoods: " + std::to_string(centroids.size()) + " centroids and " +
                std::to_string(triangles.size()) + " triangles for " + std::to_string(adjacency.face_count) +
                " faces");
  if (!(radius > 0.0)) throw Error("geometric_neighborhoods: the radius must be positive");
  const std::size_t n = centroids.size();
  for (std::size_t f = 0; f < n; ++f)
    if (!centroids[f].allFinite())
      throw Error("geometric_neighborhoods: the centroid of face " + std::to_string(f) + " is not finite");
  const double squared_radius = radius * radius;

  // Per thread: face_seen[g] == f + 1 marks g as tested from f (inside the
  // ball or not), vertex_seen[v] == f + 1 marks v's faces as tested, so
  // nothing is cleared per face; `queue` holds the faces reached.
  struct Scratch {
    std::vector<int> face_seen, vertex_seen, queue;
  };
  std::vector<Scratch> scratch(static_cast<std::size_t>(omp_get_max_threads()));

  return build_csr_parallel(n, [&](std::size_t f, std::vector<int>& out) {
    Scratch& s = scratch[static_cast<std::size_t>(omp_get_thread_num())];
    if (s.face_seen.size() != n) {
      assign_huge(s.face_seen, n, 0);
      assign_huge(s.vertex_seen, adjacency.vertex_count, 0);
      resize_huge(s.queue, n + 1);  // + 1: a face is written past the end before the test drops it
    }
    const int reached = static_cast<int>(f) + 1;
    // Breadth-first search from f over shared vertices, entering only faces
    // whose centroid lies within the radius. A reached face's neighbours over
    // shared vertices are the faces of its corners, so each vertex's faces
    // are tested once, when the first reached face holding it is dequeued,
    // and each face once. The distance is summed as a k-d tree radius search
    // sums it (x, then y, then z), so the set is the ball's faces connected
    // to f, exactly. The inner loop has no branch on the outcome of a test
    // (a face is written to the queue's end, which advances only when it
    // enters): these outcomes are unpredictable, and mispredicted branches
    // were most of the time.
    int* const face_seen = s.face_seen.data();
    int* const vertex_seen = s.vertex_seen.data();
    int* const queue = s.queue.data();
    const int* const offsets = adjacency.vertex_faces.offsets.data();
    const int* const faces_of = adjacency.vertex_faces.indices.data();
    const Vec3* const centre = centroids.data();
    const Triangle* const corners = triangles.data();
    const double cx = centre[f].x(), cy = centre[f].y(), cz = centre[f].z();
    std::size_t size = 0;
    queue[size++] = static_cast<int>(f);
    face_seen[f] = reached;
    for (std::size_t head = 0; head < size; ++head) {
      const Triangle& t = corners[static_cast<std::size_t>(queue[head])];
      for (int k = 0; k < 3; ++k) {
        const std::size_t v = static_cast<std::size_t>(t[k]);
        if (vertex_seen[v] == reached) continue;
        vertex_seen[v] = reached;
        for (int e = offsets[v], last = offsets[v + 1]; e < last; ++e) {
          const int h = faces_of[e];
          const bool fresh = face_seen[h] != reached;
          face_seen[h] = reached;
          const Vec3& d = centre[h];
          const double dx = cx - d.x(), dy = cy - d.y(), dz = cz - d.z();
          double distance = dx * dx;
          distance += dy * dy;
          distance += dz * dz;
          queue[size] = h;
          size += static_cast<std::size_t>(fresh & (distance <= squared_radius));
        }
      }
    }
    sort_distinct(queue, size);  // each face once: distinct
    out.insert(out.end(), queue, queue + size);
  }, /*expected_per_item=*/48);
}

}  // namespace gmnf

#include "gmnf/neighbors/mesh_adjacency.hpp"

#include <algorithm>
#include <limits>

#include "gmnf/core/error.hpp"
#include "gmnf/core/huge_pages.hpp"

namespace gmnf {

namespace {

// The face across edge (t[k], t[k+1]) of face f: among the faces around t[k]
// other than f (each as often as it lists t[k]), the one that also has
// t[k+1]; -1 when there is none or more than one.
int face_across_by_scan(const std::vector<Triangle>& triangles, const CsrLists& vertex_faces, std::size_t f, int k) {
  const Triangle& t = triangles[f];
  const int va = t[k], vb = t[(k + 1) % 3];
  int found = -1, matches = 0;
  for (const int* g = vertex_faces.begin(static_cast<std::size_t>(va)); g != vertex_faces.end(static_cast<std::size_t>(va)); ++g) {
    if (*g == static_cast<int>(f)) continue;
    const Triangle& u = triangles[static_cast<std::size_t>(*g)];
    if (u[0] == vb || u[1] == vb || u[2] == vb) {
      found = *g;
      ++matches;
    }
  }
  return matches == 1 ? found : -1;
}

// Appends the faces sharing a corner with f, f excluded, ascending.
void ring_by_sorting(const std::vector<Triangle>& triangles, const CsrLists& vertex_faces, std::size_t f,
                     std::vector<int>& out) {
  const std::size_t start = out.size();
  for (int v : triangles[f]) out.insert(out.end(), vertex_faces.begin(static_cast<std::size_t>(v)), vertex_faces.end(static_cast<std::size_t>(v)));
  sort_unique_from(out, start);
  out.erase(std::remove(out.begin() + static_cast<std::ptrdiff_t>(start), out.end(), static_cast<int>(f)), out.end());
}

// For face f with three distinct corners t: merges the corners' ascending face
// lists once, appending the ring of f to `out` and setting `across` as
// face_across_by_scan would: a face in the lists of corners k and k+1 counts
// once per time corner k's list holds it (twice when it repeats that corner).
void merge_corner_lists(const CsrLists& vertex_faces, const Triangle& t, int f, std::vector<int>& out,
                        std::array<int, 3>& across) {
  std::array<const int*, 3> at, end;
  for (int c = 0; c < 3; ++c) {
    at[c] = vertex_faces.begin(static_cast<std::size_t>(t[c]));
    end[c] = vertex_faces.end(static_cast<std::size_t>(t[c]));
  }
  int found[3] = {-1, -1, -1}, matches[3] = {0, 0, 0};
  merge_three(at, end, [&](int g, const std::array<int, 3>& held) {
    if (g == f) return;
    out.push_back(g);
    for (int k = 0; k < 3; ++k) {
      // Without a branch: whether g holds both ends of side k is unpredictable.
      const bool both = (held[k] > 0) & (held[(k + 1) % 3] > 0);
      found[k] = both ? g : found[k];
      matches[k] += both ? held[k] : 0;
    }
  });
  for (int k = 0; k < 3; ++k) across[k] = matches[k] == 1 ? found[k] : -1;
}

// The face rings hold at least, per face, the faces of its corner with the
// most faces, but itself. Where that alone passes the 32-bit lists' limit
// (a fan of 100,000 faces around one vertex: 10^10 entries), the error comes
// before any of it is built, naming the vertex, rather than after the memory
// of the first 2^31 entries.
void check_ring_size(const std::vector<Triangle>& triangles, const CsrLists& vertex_faces) {
  // Distinct faces per vertex: a face with a repeated corner is listed once per corner slot.
  auto faces_at = [&](std::size_t v) {
    std::size_t distinct = 0;
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f)
      distinct += f == vertex_faces.begin(v) || *f != f[-1];  // ascending lists
    return distinct;
  };
  std::vector<std::size_t> distinct(vertex_faces.lists());
  for (std::size_t v = 0; v < distinct.size(); ++v) distinct[v] = faces_at(v);
  unsigned long long at_least = 0;
  for (const Triangle& t : triangles) {
    std::size_t most = 0;
    for (int v : t) most = std::max(most, distinct[static_cast<std::size_t>(v)]);
    at_least += most - 1;
  }
  if (at_least <= static_cast<unsigned long long>(std::numeric_limits<int>::max())) return;
  const std::size_t busiest =
      static_cast<std::size_t>(std::max_element(distinct.begin(), distinct.end()) - distinct.begin());
  throw Error("the faces sharing a vertex with each face (the rings of Eq. 5) would hold at least " +
                  std::to_string(at_least) +
                  " entries, more than 32-bit index lists can (2^31); vertex " + std::to_string(busiest) +
                  " is a corner of " + std::to_string(distinct[busiest]) + " faces",
              "", "vertex " + std::to_string(busiest));
}

}  // namespace

CsrLists vertex_face_lists(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  // Counting sort; filling in face order keeps each list ascending.
  CsrLists lists;
  assign_huge(lists.offsets, vertex_count + 1, 0);
  for (const Triangle& t : triangles)
    for (int v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= vertex_count)
        throw Error("mesh_adjacency: vertex index " + std::to_string(v) + " out of range");
      ++lists.offsets[static_cast<std::size_t>(v) + 1];
    }
  for (std::size_t v = 0; v < vertex_count; ++v) lists.offsets[v + 1] += lists.offsets[v];
  resize_huge(lists.indices, static_cast<std::size_t>(lists.offsets.back()));
  std::vector<int> cursor(lists.offsets.begin(), lists.offsets.end() - 1);
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int v : triangles[f]) lists.indices[static_cast<std::size_t>(cursor[v]++)] = static_cast<int>(f);
  return lists;
}

MeshAdjacency mesh_adjacency(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  MeshAdjacency a;
  a.vertex_count = vertex_count;
  a.face_count = triangles.size();
  const long long face_count = static_cast<long long>(triangles.size());

  a.vertex_faces = vertex_face_lists(triangles, vertex_count);
  check_ring_size(triangles, a.vertex_faces);

  // Face -> faces sharing a vertex (the ring of Eq. 5) and face -> face across
  // each edge, from one merge of the corners' ascending face lists.
  assign_huge(a.edge_neighbors, triangles.size(), {-1, -1, -1});
  a.face_ring = build_csr_parallel(triangles.size(), [&](std::size_t f, std::vector<int>& out) {
    const Triangle& t = triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ring_by_sorting(triangles, a.vertex_faces, f, out);
      for (int k = 0; k < 3; ++k) a.edge_neighbors[f][k] = face_across_by_scan(triangles, a.vertex_faces, f, k);
      return;
    }
    merge_corner_lists(a.vertex_faces, t, static_cast<int>(f), out, a.edge_neighbors[f]);
  }, /*expected_per_item=*/16);

  // Number each interior edge once, from its lower face, in order of (face, side):
  // count per face, prefix sums, then fill (the same numbering for any thread count).
  // An edge counts only when both sides agree that it joins exactly these two faces.
  std::vector<std::array<signed char, 3>> side_in_other;
  assign_huge(side_in_other, triangles.size(), {-1, -1, -1});
  std::vector<int> first_id;
  assign_huge(first_id, triangles.size() + 1, 0);
#pragma omp parallel for schedule(static)
  for (long long f = 0; f < face_count; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    int owned = 0;
    for (int k = 0; k < 3; ++k) {
      const int g = a.edge_neighbors[fs][k];
      if (g <= static_cast<int>(f)) continue;
      const int va = triangles[fs][k], vb = triangles[fs][(k + 1) % 3];
      const Triangle& u = triangles[static_cast<std::size_t>(g)];
      for (int j = 0; j < 3; ++j) {
        const int ua = u[j], ub = u[(j + 1) % 3];
        if (((ua == va && ub == vb) || (ua == vb && ub == va)) &&
            a.edge_neighbors[static_cast<std::size_t>(g)][j] == static_cast<int>(f))
          side_in_other[fs][k] = static_cast<signed char>(j);
      }
      owned += side_in_other[fs][k] >= 0;
    }
    first_id[fs + 1] = owned;
  }
  for (std::size_t f = 0; f < triangles.size(); ++f) first_id[f + 1] += first_id[f];
  assign_huge(a.edge_ids, triangles.size(), {-1, -1, -1});
  resize_huge(a.interior_edges, static_cast<std::size_t>(first_id.back()));
  // Each slot edge_ids[g][j] belongs to exactly one edge, so the writes below never collide.
#pragma omp parallel for schedule(static)
  for (long long f = 0; f < face_count; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    int id = first_id[fs];
    for (int k = 0; k < 3; ++k) {
      const int j = side_in_other[fs][k];
      if (j < 0) continue;
      const int g = a.edge_neighbors[fs][k];
      a.interior_edges[static_cast<std::size_t>(id)] = {static_cast<int>(f), g};
      a.edge_ids[fs][k] = id;
      a.edge_ids[static_cast<std::size_t>(g)][j] = id;
      ++id;
    }
  }
  std::vector<std::array<signed char, 3>>().swap(side_in_other);
#pragma omp parallel for schedule(static)
  for (long long f = 0; f < face_count; ++f)
    for (int k = 0; k < 3; ++k)
      if (a.edge_ids[static_cast<std::size_t>(f)][k] < 0) a.edge_neighbors[static_cast<std::size_t>(f)][k] = -1;

  // A vertex is on the boundary when an edge at it has no partner.
  assign_huge(a.boundary_vertex, vertex_count, std::uint8_t{0});
  const long long vertices = static_cast<long long>(vertex_count);
#pragma omp parallel for schedule(static)
  for (long long v = 0; v < vertices; ++v) {
    const std::size_t vs = static_cast<std::size_t>(v);
    for (const int* f = a.vertex_faces.begin(vs); f != a.vertex_faces.end(vs); ++f) {
      const Triangle& t = triangles[static_cast<std::size_t>(*f)];
      for (int k = 0; k < 3; ++k)
        if (a.edge_neighbors[static_cast<std::size_t>(*f)][k] < 0 && (t[k] == v || t[(k + 1) % 3] == v))
          a.boundary_vertex[vs] = 1;
    }
  }
  return a;
}

CsrLists vertex_neighbors(const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency) {
  if (triangles.size() != adjacency.face_count)
    throw Error("vertex_neighbors: the triangles and the adjacency do not match");
  return vertex_neighbors(triangles, adjacency.vertex_faces);
}

CsrLists vertex_neighbors(const std::vector<Triangle>& triangles, const CsrLists& vertex_faces) {
  return build_csr_parallel(vertex_faces.lists(), [&](std::size_t v, std::vector<int>& out) {
    const std::size_t start = out.size();
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f)
      for (int u : triangles[static_cast<std::size_t>(*f)])
        if (u != static_cast<int>(v)) out.push_back(u);
    sort_unique_from(out, start);
  }, /*expected_per_item=*/8);
}

double mean_adjacent_centroid_distance(const std::vector<Vec3>& centroids, const MeshAdjacency& adjacency) {
  const std::size_t edges = adjacency.interior_edges.size();
  if (edges == 0) return 0.0;
  // Partial sums over fixed blocks, added in block order: the same result for any thread count.
  constexpr std::size_t kBlock = 4096;
  const long long blocks = static_cast<long long>((edges + kBlock - 1) / kBlock);
  std::vector<double> partial(static_cast<std::size_t>(blocks), 0.0);
#pragma omp parallel for schedule(static)
  for (long long b = 0; b < blocks; ++b) {
    const std::size_t first = static_cast<std::size_t>(b) * kBlock;
    const std::size_t last = std::min(edges, first + kBlock);
    double sum = 0.0;
    for (std::size_t e = first; e < last; ++e) {
      const auto& faces = adjacency.interior_edges[e];
      sum += (centroids[static_cast<std::size_t>(faces[0])] - centroids[static_cast<std::size_t>(faces[1])]).norm();
    }
    partial[static_cast<std::size_t>(b)] = sum;
  }
  double total = 0.0;
  for (double sum : partial) total += sum;
  return total / static_cast<double>(edges);
}

}  // namespace gmnf

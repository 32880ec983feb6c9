#include "gmnf/filter/guidance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/max_pairwise_distance.hpp"
#include "gmnf/core/prefetch.hpp"

namespace gmnf {
namespace {
constexpr double kSaliencyEpsilon = 1e-9;  // eps of R(P), Sec. 3

/// Adds phi(e) of the edges [first, last) to `sum` and raises `largest` to
/// the largest, leaving out the edges marked -1 (next to a zero-normal face).
void add_saliencies(const int* first, const int* last, const std::vector<double>& saliency, double& sum,
                    double& largest) {
  for (const int* e = first; e != last; ++e) {
    const double phi = saliency[static_cast<std::size_t>(*e)];
    if (phi < 0.0) continue;
    sum += phi;
    largest = std::max(largest, phi);
  }
}

/// How R(P_k) is summed (GuidancePatches::listed). The interior edges of P_k
/// (edges between two of its members) are (a) its corners' spokes and (b)
/// edges with no corner end, whose two faces then hold one corner each, the
/// edge lying opposite it (as at a fold, or around a vertex of valence 3 or
/// 4). The per-vertex spoke sums give (a) exactly when f_k has three distinct
/// corners and the spokes in two corners' lists (an edge has two ends, so
/// never three) are just f_k's own interior edges, which R then subtracts
/// once each; (b) is then appended to `extra`, each edge once (from the lower
/// of its two faces), in ring order, and the patch is kSpokesAndExtra, or
/// kSpokes when there are none. Otherwise the patch is kListed (its edges are
/// listed in full by the caller).
///
/// The spoke condition can fail only where a face of the ring repeats a
/// corner, so the merge that tests it runs only there (most meshes have no
/// such face). A spoke in the lists of corners a and b is an interior edge
/// with ends a and b, and (a, b) is an edge of f_k. Without a repeated corner
/// among the faces that hold a and b (all of them in the ring),
/// mesh_adjacency pairs two faces across (a, b) only when exactly two faces
/// hold both ends, each once, so such an edge is f_k's own (a, b), or there is
/// none. A face such as (a, b, b) can be paired with f_k across both of its
/// sides that join a and b, which gives two interior edges with the same ends.
std::uint8_t patch_sum_kind(const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency,
                            const CsrLists& vertex_spokes, std::size_t k, std::vector<int>& extra) {
  const Triangle& t = triangles[k];
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return GuidancePatches::kListed;
  const int c0 = t[0], c1 = t[1], c2 = t[2];
  auto corners_of = [&](const Triangle& u, int slot) {
    const int v = u[static_cast<std::size_t>(slot)];
    return static_cast<int>(v == c0) + static_cast<int>(v == c1) + static_cast<int>(v == c2);
  };
  const std::size_t first_extra = extra.size();
  bool repeated_corner_in_ring = false;
  // (b): a ring face with one corner, at slot c, has one edge away from the
  // corners, (u[c + 1], u[c + 2]); it is interior to P_k when the face across
  // it is a member (has a corner). Faces with two or three corners have none.
  for (const int* f = adjacency.face_ring.begin(k); f != adjacency.face_ring.end(k); ++f) {
    const std::size_t fs = static_cast<std::size_t>(*f);
    const Triangle& u = triangles[fs];
    repeated_corner_in_ring |= u[0] == u[1] || u[1] == u[2] || u[0] == u[2];
    const int held0 = corners_of(u, 0), held1 = corners_of(u, 1), held2 = corners_of(u, 2);
    if (held0 + held1 + held2 != 1) continue;
    const int away = held0 ? 1 : held1 ? 2 : 0;  // the slot of the edge opposite the corner
    const int across = adjacency.edge_neighbors[fs][static_cast<std::size_t>(away)];
    if (across <= *f) continue;  // none, or counted from the lower face
    const Triangle& w = triangles[static_cast<std::size_t>(across)];
    if (corners_of(w, 0) + corners_of(w, 1) + corners_of(w, 2) > 0)
      extra.push_back(adjacency.edge_ids[fs][static_cast<std::size_t>(away)]);
  }
  const std::uint8_t found = extra.size() > first_extra ? GuidancePatches::kSpokesAndExtra : GuidancePatches::kSpokes;
  if (!repeated_corner_in_ring) return found;
  // The spoke condition, by a merge of the three ascending spoke lists, counting each edge once.
  std::size_t in_lists = 0, distinct_spokes = 0;
  std::array<const int*, 3> at, end;
  for (int c = 0; c < 3; ++c) {
    at[c] = vertex_spokes.begin(static_cast<std::size_t>(t[c]));
    end[c] = vertex_spokes.end(static_cast<std::size_t>(t[c]));
    in_lists += static_cast<std::size_t>(end[c] - at[c]);
  }
  merge_three(at, end, [&](int, const std::array<int, 3>&) { ++distinct_spokes; });
  std::size_t own_edges = 0;
  for (int c = 0; c < 3; ++c) own_edges += adjacency.edge_ids[k][c] >= 0;
  if (in_lists - distinct_spokes == own_edges) return found;
  extra.resize(first_extra);
  return GuidancePatches::kListed;
}

}  // namespace

GuidancePatches guidance_patches(const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency) {
  if (triangles.size() != adjacency.face_count)
    throw Error("guidance_patches: the triangles and the adjacency do not match");
  const std::size_t face_count = triangles.size();
  GuidancePatches p;
  p.vertex_spokes = build_csr_parallel(adjacency.vertex_count, [&](std::size_t v, std::vector<int>& out) {
    const std::size_t start = out.size();
    for (const int* f = adjacency.vertex_faces.begin(v); f != adjacency.vertex_faces.end(v); ++f) {
      const Triangle& t = triangles[static_cast<std::size_t>(*f)];
      for (int k = 0; k < 3; ++k) {
        const int e = adjacency.edge_ids[static_cast<std::size_t>(*f)][k];
        if (e >= 0 && (t[k] == static_cast<int>(v) || t[(k + 1) % 3] == static_cast<int>(v))) out.push_back(e);
      }
    }
    sort_unique_from(out, start);
  }, /*expected_per_item=*/8);

  // Per patch: how R(P) is summed; the edges with no corner end, or every
  // interior edge where the spoke sums do not apply.
  assign_huge(p.listed, face_count, std::uint8_t{0});
  std::vector<std::vector<int>> stamps(static_cast<std::size_t>(omp_get_max_threads()));
  p.listed_edges = build_csr_parallel(face_count, [&](std::size_t k, std::vector<int>& out) {
    p.listed[k] = patch_sum_kind(triangles, adjacency, p.vertex_spokes, k, out);
    if (p.listed[k] != GuidancePatches::kListed) return;
    // stamp[f] == k + 1 marks f as a member of P_k (no clearing per patch).
    std::vector<int>& stamp = stamps[static_cast<std::size_t>(omp_get_thread_num())];
    if (stamp.size() != face_count) assign_huge(stamp, face_count, 0);
    const int mark = static_cast<int>(k) + 1;
    stamp[k] = mark;
    for (const int* f = adjacency.face_ring.begin(k); f != adjacency.face_ring.end(k); ++f)
      stamp[static_cast<std::size_t>(*f)] = mark;
    auto add_edges_of = [&](int a) {
      for (int j = 0; j < 3; ++j) {
        const int b = adjacency.edge_neighbors[static_cast<std::size_t>(a)][j];
        // Each interior edge once: from its lower face, when the other face is in the patch too.
        if (b > a && stamp[static_cast<std::size_t>(b)] == mark)
          out.push_back(adjacency.edge_ids[static_cast<std::size_t>(a)][j]);
      }
    };
    add_edges_of(static_cast<int>(k));
    for (const int* f = adjacency.face_ring.begin(k); f != adjacency.face_ring.end(k); ++f) add_edges_of(*f);
  });
  return p;
}

void patch_guidance_normals(const std::vector<Vec3>& normals, const std::vector<double>& areas,
                            const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency,
                            const GuidancePatches& patches, std::vector<Vec3>& guidance, GuidanceWorkspace& w,
                            int threads, std::vector<int>* chosen_patch) {
  if (triangles.size() != adjacency.face_count || normals.size() != adjacency.face_count ||
      areas.size() != adjacency.face_count || patches.listed.size() != adjacency.face_count ||
      patches.vertex_spokes.lists() != adjacency.vertex_count)
    throw Error("patch_guidance_normals: normals, areas, triangles, adjacency and patches do not match");
  const long long face_count = static_cast<long long>(adjacency.face_count);
  const long long vertex_count = static_cast<long long>(adjacency.vertex_count);
  const long long edge_count = static_cast<long long>(adjacency.interior_edges.size());
  const int team = threads > 0 ? threads : omp_get_max_threads();
  resize_huge(w.edge_saliency, static_cast<std::size_t>(edge_count));
  resize_huge(w.spoke_sum, static_cast<std::size_t>(vertex_count));
  resize_huge(w.spoke_max, static_cast<std::size_t>(vertex_count));
  resize_huge(w.patch, static_cast<std::size_t>(face_count));
  resize_huge(w.face, static_cast<std::size_t>(face_count));
  // The members' areas are scaled by the power of two that brings the
  // largest to [1/2, 1): single precision then holds them whatever the
  // mesh's units (the means are normalized), and the scale, an exact
  // factor, does not depend on the order of the faces or the thread count.
  double area_max = 0.0;
#pragma omp parallel for schedule(static) num_threads(team) reduction(max : area_max)
  for (long long f = 0; f < face_count; ++f) area_max = std::max(area_max, areas[static_cast<std::size_t>(f)]);
  const double area_scale = single_precision_scale(area_max);
  resize_huge(guidance, static_cast<std::size_t>(face_count));
  if (chosen_patch) chosen_patch->resize(static_cast<std::size_t>(face_count));
  const std::size_t largest_patch = adjacency.face_ring.max_count() + 1;
  const int* const ring_end = adjacency.face_ring.indices.data() + adjacency.face_ring.indices.size();
  const CsrLists& vertex_faces = adjacency.vertex_faces;
  const std::size_t largest_fan = vertex_faces.max_count();
  // Corners of large patches with more faces than this keep their pairs'
  // largest squared distance (computed once per vertex); fewer are done per patch.
  constexpr std::size_t kKeptFan = 32;
  const bool any_large = largest_patch > w.large_patch;
  if (any_large) resize_huge(w.vertex_max_squared_distance, static_cast<std::size_t>(vertex_count));
  // The members a patch takes (add_face, fill_fan below): non-zero area and normal.
  auto valid_face = [&](int f) {
    return !(areas[static_cast<std::size_t>(f)] == 0.0 || normals[static_cast<std::size_t>(f)].squaredNorm() == 0.0);
  };
#pragma omp parallel num_threads(team)
  {
    // Every face as a patch member: its normal and relative area in single
    // precision, or -1 for the area of a face that no patch takes.
#pragma omp for schedule(static)
    for (long long f = 0; f < face_count; ++f) {
      const std::size_t fs = static_cast<std::size_t>(f);
      const Vec3& n = normals[fs];
      w.face[fs] = valid_face(static_cast<int>(f)) ? to_lanes(n, static_cast<float>(areas[fs] * area_scale))
                                                   : Lanes4{0.0f, 0.0f, 0.0f, -1.0f};
    }
    // A corner's faces that count (non-zero area and normal): ids and one
    // array per coordinate, padded for max_pairwise_squared_distance.
    struct Fan {
      std::vector<int> id;
      std::vector<float> x, y, z;
      std::size_t m = 0;
      float self_max() const { return max_pairwise_squared_distance(x.data(), y.data(), z.data(), m); }
    };
    auto fill_fan = [&](Fan& fan, std::size_t v) {
      if (fan.id.size() < largest_fan) {
        fan.id.resize(largest_fan);
        fan.x.resize(largest_fan + kPairwisePadding);
        fan.y.resize(largest_fan + kPairwisePadding);
        fan.z.resize(largest_fan + kPairwisePadding);
      }
      fan.m = 0;
      for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f) {
        if (f != vertex_faces.begin(v) && *f == f[-1]) continue;  // a face with a repeated corner, listed twice
        const Lanes4 member = w.face[static_cast<std::size_t>(*f)];
        if (member[3] < 0.0f) continue;
        fan.id[fan.m] = *f;
        fan.x[fan.m] = member[0];
        fan.y[fan.m] = member[1];
        fan.z[fan.m] = member[2];
        ++fan.m;
      }
    };
    std::array<Fan, 3> fans;
    if (any_large) {
#pragma omp for schedule(dynamic, 256)
      for (long long v = 0; v < vertex_count; ++v) {
        const std::size_t vs = static_cast<std::size_t>(v);
        if (vertex_faces.count(vs) <= kKeptFan) continue;
        fill_fan(fans[0], vs);
        w.vertex_max_squared_distance[vs] = fans[0].self_max();
      }
    }
    // phi(e) = |n_e1 - n_e2|; -1 marks edges next to a zero-normal face (left out of R).
#pragma omp for schedule(static)
    for (long long e = 0; e < edge_count; ++e) {
      if (e + kGatherPrefetchDistance < edge_count) {
        const auto& ahead = adjacency.interior_edges[static_cast<std::size_t>(e + kGatherPrefetchDistance)];
        prefetch_record(normals.data() + ahead[0]);
        prefetch_record(normals.data() + ahead[1]);
      }
      const auto& faces = adjacency.interior_edges[static_cast<std::size_t>(e)];
      const Vec3& n0 = normals[static_cast<std::size_t>(faces[0])];
      const Vec3& n1 = normals[static_cast<std::size_t>(faces[1])];
      w.edge_saliency[static_cast<std::size_t>(e)] =
          n0.squaredNorm() == 0.0 || n1.squaredNorm() == 0.0 ? -1.0 : (n0 - n1).norm();
    }

    // Per vertex: the sum and the largest phi over its spokes.
#pragma omp for schedule(static)
    for (long long v = 0; v < vertex_count; ++v) {
      const std::size_t vs = static_cast<std::size_t>(v);
      double sum = 0.0, largest = 0.0;
      add_saliencies(patches.vertex_spokes.begin(vs), patches.vertex_spokes.end(vs), w.edge_saliency, sum, largest);
      w.spoke_sum[vs] = sum;
      w.spoke_max[vs] = largest;
    }

    // H(P_k) = Phi(P_k) R(P_k) and the mean normal of every patch. The
    // members' normals go to one array per coordinate, in single precision,
    // for max_pairwise_squared_distance. Its vector loads would wait for the
    // scalar stores that just filled the arrays (a store cannot be forwarded
    // to a wider load), so each patch's diameter is taken after the next
    // patch's members are gathered, from the other of two buffers.
    const std::size_t stride = largest_patch + kPairwisePadding;
    std::array<std::vector<float>, 2> member_buffers{std::vector<float>(3 * stride), std::vector<float>(3 * stride)};
    auto record = [&](std::size_t k, const Vec3& unit, float max_squared, double max_saliency, double sum_saliency) {
      const double phi_patch = std::sqrt(static_cast<double>(max_squared));  // Phi(P)
      w.patch[k] = to_lanes(unit, static_cast<float>(phi_patch * max_saliency / (kSaliencyEpsilon + sum_saliency)));
    };
    // The buffer the next small patch gathers into: the other one than the
    // waiting patch's (large patches between them take none).
    int free_buffer = 0;
    struct Waiting {  // a small patch whose diameter is still to be taken
      std::size_t k = 0, m = 0;
      int buffer = 0;
      Vec3 unit;
      double max_saliency = 0, sum_saliency = 0;
      bool any = false;
    } waiting;
    auto finish_waiting = [&] {
      const float* x = member_buffers[static_cast<std::size_t>(waiting.buffer)].data();
      record(waiting.k, waiting.unit, max_pairwise_squared_distance(x, x + stride, x + 2 * stride, waiting.m),
             waiting.max_saliency, waiting.sum_saliency);
      waiting.any = false;
    };
#pragma omp for schedule(static) nowait
    for (long long k = 0; k < face_count; ++k) {
      const std::size_t ks = static_cast<std::size_t>(k);
      float* const member_x = member_buffers[static_cast<std::size_t>(free_buffer)].data();
      float* const member_y = member_x + stride;
      float* const member_z = member_y + stride;
      std::size_t m = 0;
      Lanes4 mean{};  // lane 3 unused
      auto add_face = [&](int f) {
        const Lanes4 member = w.face[static_cast<std::size_t>(f)];
        if (member[3] < 0.0f) return;
        member_x[m] = member[0];
        member_y[m] = member[1];
        member_z[m] = member[2];
        ++m;
        mean += member[3] * member;
      };
      auto add_to_mean = [&](int f) {
        const Lanes4 member = w.face[static_cast<std::size_t>(f)];
        if (!(member[3] < 0.0f)) mean += member[3] * member;  // the test of add_face
      };
      float max_squared = 0.0f;  // Phi(P)^2, large patches only
      const bool large = adjacency.face_ring.count(ks) + 1 > w.large_patch;
      if (large) {
        // P_k is the union of its corners' faces: the maximum over each
        // corner's pairs, then over the pairs of each two corners.
        // The mean in the order of the small path: f_k, then its ring.
        add_to_mean(static_cast<int>(k));
        for (const int* f = adjacency.face_ring.begin(ks); f != adjacency.face_ring.end(ks); ++f) add_to_mean(*f);
        const Triangle& t = triangles[ks];
        std::array<int, 3> corners{};
        std::size_t distinct = 0;
        for (int c : t)
          if (std::find(corners.begin(), corners.begin() + static_cast<std::ptrdiff_t>(distinct), c) ==
              corners.begin() + static_cast<std::ptrdiff_t>(distinct))
            corners[distinct++] = c;
        for (std::size_t c = 0; c < distinct; ++c) {
          const std::size_t v = static_cast<std::size_t>(corners[c]);
          fill_fan(fans[c], v);
          const float own = vertex_faces.count(v) > kKeptFan ? w.vertex_max_squared_distance[v] : fans[c].self_max();
          max_squared = std::max(max_squared, own);
        }
        for (std::size_t c = 0; c < distinct; ++c)
          for (std::size_t d = c + 1; d < distinct; ++d)
            max_squared = std::max(
                max_squared, max_cross_squared_distance(fans[c].x.data(), fans[c].y.data(), fans[c].z.data(),
                                                        fans[c].id.data(), fans[c].m, fans[d].x.data(), fans[d].y.data(),
                                                        fans[d].z.data(), fans[d].id.data(), fans[d].m));
      } else {
        add_face(static_cast<int>(k));
        for (const int* f = adjacency.face_ring.begin(ks); f != adjacency.face_ring.end(ks); ++f) {
          prefetch_ahead(w.face.data(), f, ring_end);
          add_face(*f);
        }
      }

      double max_saliency = 0.0, sum_saliency = 0.0;  // R(P)
      if (patches.listed[ks] == GuidancePatches::kListed) {
        add_saliencies(patches.listed_edges.begin(ks), patches.listed_edges.end(ks), w.edge_saliency, sum_saliency,
                       max_saliency);
      } else {
        // The spokes of the three corners; f_k's own edges are spokes of two corners each.
        const Triangle& t = triangles[ks];
        for (int c = 0; c < 3; ++c) {
          const std::size_t corner = static_cast<std::size_t>(t[c]);
          max_saliency = std::max(max_saliency, w.spoke_max[corner]);
          sum_saliency += w.spoke_sum[corner];
        }
        for (int c = 0; c < 3; ++c) {
          const int e = adjacency.edge_ids[ks][c];
          if (e >= 0 && w.edge_saliency[static_cast<std::size_t>(e)] > 0.0) sum_saliency -= w.edge_saliency[static_cast<std::size_t>(e)];
        }
        // The interior edges with no corner end.
        add_saliencies(patches.listed_edges.begin(ks), patches.listed_edges.end(ks), w.edge_saliency, sum_saliency,
                       max_saliency);
        sum_saliency = std::max(0.0, sum_saliency);  // round-off of the subtraction
      }
      const Vec3 sum(mean[0], mean[1], mean[2]);
      const double length = sum.norm();
      const Vec3 unit = length > 0.0 ? Vec3(sum / length) : Vec3::Zero();
      if (large) {
        record(ks, unit, max_squared, max_saliency, sum_saliency);
        continue;
      }
      if (waiting.any) finish_waiting();
      waiting = {ks, m, free_buffer, unit, max_saliency, sum_saliency, true};
      free_buffer ^= 1;
    }
    if (waiting.any) finish_waiting();
#pragma omp barrier

    // Algorithm 2: each face takes the mean normal of the most consistent patch containing it.
#pragma omp for schedule(static)
    for (long long i = 0; i < face_count; ++i) {
      const std::size_t is = static_cast<std::size_t>(i);
      int best = static_cast<int>(i);
      float best_h = std::numeric_limits<float>::infinity();
      for (const int* k = adjacency.face_ring.begin(is); k != adjacency.face_ring.end(is); ++k) {
        prefetch_ahead(w.patch.data(), k, ring_end);
        const float h = w.patch[static_cast<std::size_t>(*k)][3];
        if (h < best_h) {
          best_h = h;
          best = *k;
        }
      }
      if (w.patch[is][3] < best_h) best = static_cast<int>(i);
      const Lanes4 chosen = w.patch[static_cast<std::size_t>(best)];
      guidance[is] = Vec3(chosen[0], chosen[1], chosen[2]);
      if (chosen_patch) (*chosen_patch)[is] = best;
    }
  }
}

}  // namespace gmnf

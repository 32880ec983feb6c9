#include "gmnf/filter/vertex_update.hpp"

#include <omp.h>

#include <algorithm>
#include <utility>

#include "gmnf/core/error.hpp"
#include "gmnf/filter/boundary_drift.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/prefetch.hpp"

namespace gmnf {
namespace {

// 1 / (3 |F_v|) for the usual valences, so that a sweep multiplies instead of dividing.
constexpr int kTabulatedValences = 64;
struct InverseValences {
  double value[kTabulatedValences];
  constexpr InverseValences() : value() {
    for (int k = 1; k < kTabulatedValences; ++k) value[k] = 1.0 / (3.0 * k);
  }
};
constexpr InverseValences kInverseValence;

inline Vec3 area_vector(const Vec3* positions, const Triangle& t) {
  return triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
}

// Eq. 6 as published (the hot path of the guided filter), in a form that
// reads less per sweep. With c_j = (a + b + v) / 3 for face j's corners,
//   n_j (n_j . (c_j - v)) = (q_j - 3 n_j n_j^T v) / 3,   q_j = n_j (n_j . (a + b + v)),
// so a sweep is v <- (I - M_v / |F_v|) v + Q_v / (3 |F_v|), with
// M_v = sum_{f_j in F_v} n_j n_j^T fixed while the normals are, and Q_v the sum
// of the per-face q_j: one pass over the faces (three corners each), then one
// over the vertices gathering one vector per face, instead of two corners and
// a normal per face and vertex.
//
// The sweeps run on the displacement d = v - p from the update's start p,
// in single precision: the sweep is affine, so
//   d <- s_v + (I - M_v / |F_v|) d + Qd_v / (3 |F_v|),
// with Qd_v the sum of n_j (n_j . (d_a + d_b + d_v)) and s_v the first
// sweep's move from p, computed in double as before (an error of about 1e-16
// of the coordinates). The displacements are of the size of the moves, not
// of the coordinates, so single precision holds them to about 1e-7 of the
// move wherever the mesh lies (Fandisk0.3 moved to x = 1e6: the same delta
// to 1e-7 degrees); a vector of four floats is one SSE register (every
// x86-64 CPU), so each face and each gathered term is one load and one
// operation. The positions are p + d in double at the end.
void paper_update(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                  const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                  const VertexUpdateParams& params, int threads, VertexUpdateWorkspace& w) {
  const long long vertex_count = static_cast<long long>(positions.size());
  const long long face_count = static_cast<long long>(triangles.size());
  const CsrLists& vertex_faces = adjacency.vertex_faces;
  resize_huge(w.sweep, positions.size());
  resize_huge(w.move, positions.size());
  resize_huge(w.next_move, positions.size());
  resize_huge(w.face_term, triangles.size());
  const Vec3* const start = positions.data();
#pragma omp parallel num_threads(threads)
  {
    // Per face: n . (a + b + c) at the start.
#pragma omp for schedule(static)
    for (long long f = 0; f < face_count; ++f) {
      const std::size_t fs = static_cast<std::size_t>(f);
      const Triangle& t = triangles[fs];
      w.face_term[fs].offset = normals[fs].dot(start[t[0]] + start[t[1]] + start[t[2]]);
    }
    // Per vertex: I - M_v / |F_v| as its diagonal and its off-diagonal,
    // 1 / (3 |F_v|), and the first sweep's move
    //   s_v = 1 / (3 |F_v|) sum_j n_j (n_j . (a + b + c) - 3 n_j . v),
    // which is also d after it, in double. The difference carries an error
    // of about 1e-16 of the coordinates (as the sweeps did in double
    // before); the rest is of the size of the move.
#pragma omp for schedule(static)
    for (long long v = 0; v < vertex_count; ++v) {
      const std::size_t vi = static_cast<std::size_t>(v);
      const int first = vertex_faces.offsets[vi];
      const int last = vertex_faces.offsets[vi + 1];
      VertexSweep& m = w.sweep[vi];
      if (first == last || (params.fix_boundary && adjacency.boundary_vertex[vi])) {
        m = VertexSweep{Lanes4{1.0f, 1.0f, 1.0f, 0.0f}, Lanes4{}, Lanes4{}};  // stays put
        w.move[vi] = Lanes4{};
        continue;
      }
      const Vec3 p3 = 3.0 * start[vi];
      double xx = 0, yy = 0, zz = 0, xy = 0, yz = 0, zx = 0;
      Vec3 pull = Vec3::Zero();
      for (const int* k = vertex_faces.begin(vi); k != vertex_faces.end(vi); ++k) {
        const std::size_t fs = static_cast<std::size_t>(*k);
        const Vec3& n = normals[fs];
        xx += n.x() * n.x(); yy += n.y() * n.y(); zz += n.z() * n.z();
        xy += n.x() * n.y(); yz += n.y() * n.z(); zx += n.z() * n.x();
        pull += n * (w.face_term[fs].offset - n.dot(p3));
      }
      const int valence = last - first;
      const double third = valence < kTabulatedValences ? kInverseValence.value[valence] : 1.0 / (3.0 * valence);
      const double whole = 3.0 * third;  // 1 / |F_v|
      auto f = [](double x) { return static_cast<float>(x); };
      m.diagonal = Lanes4{f(1.0 - whole * xx), f(1.0 - whole * yy), f(1.0 - whole * zz), f(third)};
      m.off_diagonal = Lanes4{f(-whole * xy), f(-whole * yz), f(-whole * zx), 0.0f};
      m.first_move = w.move[vi] = to_lanes(third * pull);
    }
    // Each thread keeps its own copy of the two buffers' roles and swaps them
    // after every sweep; the barriers at the end of each loop order the steps.
    Lanes4* current = w.move.data();
    Lanes4* next = w.next_move.data();
    const int* const index_end = vertex_faces.indices.data() + vertex_faces.indices.size();
    for (int step = 1; step < params.iterations; ++step) {
#pragma omp for schedule(static)
      for (long long f = 0; f < face_count; ++f) {
        const std::size_t fs = static_cast<std::size_t>(f);
        const Triangle& t = triangles[fs];
        const Lanes4 n = to_lanes(normals[fs]);
        const Lanes4 along = n * (current[t[0]] + current[t[1]] + current[t[2]]);
        w.face_term[fs].pull = n * (along[0] + along[1] + along[2]);
      }
#pragma omp for schedule(static)
      for (long long v = 0; v < vertex_count; ++v) {
        const std::size_t vi = static_cast<std::size_t>(v);
        const VertexSweep& m = w.sweep[vi];
        Lanes4 pull{};
        for (const int* f = vertex_faces.begin(vi); f != vertex_faces.end(vi); ++f) {
          prefetch_ahead(w.face_term.data(), f, index_end);
          pull += w.face_term[static_cast<std::size_t>(*f)].pull;
        }
        // (I - M_v / |F_v|) d from its diagonal and off-diagonal (xy, yz, zx).
        // A vertex that stays put: the identity, no move, 1 / (3 |F_v|) = 0, so
        // d stays 0 (while its faces' pulls are finite: moves near 1e38 would not be).
        const Lanes4 d = current[vi];
        const Lanes4 o = m.off_diagonal;
        Lanes4 moved = m.first_move + m.diagonal * d + o * __builtin_shufflevector(d, d, 1, 2, 0, 3) +
                       __builtin_shufflevector(o, o, 2, 0, 1, 3) * __builtin_shufflevector(d, d, 2, 0, 1, 3) +
                       m.diagonal[3] * pull;
        moved[3] = 0.0f;
        next[vi] = moved;
      }
      std::swap(current, next);
    }
    // v = p + d; a vertex that stays put keeps p bit for bit (-0.0 included).
#pragma omp for schedule(static)
    for (long long v = 0; v < vertex_count; ++v) {
      const std::size_t vi = static_cast<std::size_t>(v);
      if (w.sweep[vi].diagonal[3] == 0.0f) continue;
      const Lanes4 d = current[vi];
      positions[vi] += Vec3(d[0], d[1], d[2]);
    }
  }
}

// Corners of faces the noise turned over, moved towards the centroid of
// their one-ring in the plane of their faces' mean target: Eq. 6 moves a
// vertex along its faces' targets only, so a face turned over within the
// surface (noise in random directions does that) would stay turned over. Half
// the way per update (kUnfoldStep); boundary vertices, and corners whose
// faces' targets spread beyond 30 degrees from their mean (a crease, where
// the plane of the mean target is neither side), are left alone. The moves
// are computed from `end` as it is and then all applied (the same for any
// thread count); the flip-safe check that follows covers them like Eq. 6's.
constexpr double kUnfoldStep = 0.5;
constexpr double kUnfoldCreaseCos = 0.8660254037844387;  // cos 30 degrees

template <typename TurnedOver>
void unfold_turned_over_corners(Vec3* end, const std::vector<Triangle>& triangles, const MeshAdjacency& adjacency,
                                const std::vector<Vec3>& targets, const TurnedOver& turned_over_by_noise, int threads,
                                VertexUpdateWorkspace& w) {
  const CsrLists& vertex_faces = adjacency.vertex_faces;
  const long long vertices = static_cast<long long>(adjacency.vertex_count);
  resize_huge(w.unfold_moves, adjacency.vertex_count);
  bool any = false;
#pragma omp parallel for schedule(static) num_threads(threads) reduction(|| : any)
  for (long long i = 0; i < vertices; ++i) {
    const std::size_t v = static_cast<std::size_t>(i);
    Vec3& move = w.unfold_moves[v];
    move.setZero();
    if (adjacency.boundary_vertex[v]) continue;
    bool corner = false;
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v) && !corner; ++f) {
      const std::size_t fs = static_cast<std::size_t>(*f);
      corner = w.start_normals[fs].dot(targets[fs]) < 0.0 && turned_over_by_noise(fs);
    }
    if (!corner) continue;  // most vertices: nothing more to read
    Vec3 ring = Vec3::Zero(), target = Vec3::Zero();
    int others = 0;
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f) {
      const std::size_t fs = static_cast<std::size_t>(*f);
      for (int u : triangles[fs])
        if (u != static_cast<int>(v)) ring += end[u], ++others;
      target += targets[fs];
    }
    if (others == 0 || !(target.squaredNorm() > 0.0)) continue;
    target.normalize();
    bool crease = false;
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f)
      crease = crease || targets[static_cast<std::size_t>(*f)].dot(target) < kUnfoldCreaseCos;
    if (crease) continue;
    const Vec3 toward = ring / others - end[v];
    move = kUnfoldStep * (toward - toward.dot(target) * target);
    any = true;
  }
  if (!any) return;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long long i = 0; i < vertices; ++i) end[i] += w.unfold_moves[static_cast<std::size_t>(i)];
}

constexpr int kMaxHalvings = 10;
// Rounds of the backtracking with at least this many faces to check run on all threads.
constexpr long long kParallelCheck = 2048;
// cos 60 degrees: a face within 60 degrees of its target stays so; one further off may not turn away.
constexpr double kAlignmentFloor = 0.5;

// The flip-safe update (see the header): the paper's sweeps, then
// backtracking of the whole update's moves where a face would end folded.
VertexUpdateReport flip_safe_update(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                                    const VertexUpdateParams& params, int threads, VertexUpdateWorkspace& w) {
  VertexUpdateReport report;
  const std::size_t vertex_count = positions.size();
  const std::size_t face_count = triangles.size();
  const long long faces = static_cast<long long>(face_count);
  const CsrLists& vertex_faces = adjacency.vertex_faces;
  resize_huge(w.start_normals, face_count);
  w.start_positions = positions;
  w.halvings.assign(vertex_count, 0);
  w.face_mark.assign(face_count, 0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long long f = 0; f < faces; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    const Triangle& t = triangles[fs];
    w.start_normals[fs] = triangle_normal(positions[t[0]], positions[t[1]], positions[t[2]]);
  }
  paper_update(positions, triangles, adjacency, normals, params, threads, w);
  if (params.drift_origin)
    report.boundary_vertices_limited =
        limit_boundary_drift(positions, *params.drift_origin, adjacency.boundary_vertex);

  const Vec3* start = w.start_positions.data();
  Vec3* end = positions.data();
  // Face f's normal before the update points against the sum of its edge
  // neighbours' (zero area: never).
  auto turned_over_by_noise = [&](std::size_t f) {
    const Vec3& n0 = w.start_normals[f];
    Vec3 around = Vec3::Zero();
    for (int g : adjacency.edge_neighbors[f])
      if (g >= 0) around += w.start_normals[static_cast<std::size_t>(g)];
    return n0.squaredNorm() > 0.0 && n0.dot(around) < 0.0;
  };
  unfold_turned_over_corners(end, triangles, adjacency, normals, turned_over_by_noise, threads, w);
  // True when face f, with its corners at `end`, fails the test of the
  // header: a face that agreed with its target (n0 . nbar >= 0) turned over
  // (n . n0 <= 0); or it moved away from its target beyond
  // min(n0 . nbar, cos 60 degrees). That covers the folds of
  // count_folded_faces. A face that the noise turned over (against its target
  // and against its edge neighbours' normals before the update) is free:
  // unfolding it is what the update is for. A face whose corners all stay put
  // is as it was, which passes.
  // The test on face f's area vector `cross` with its corners somewhere.
  // VertexUpdate::NoTurnover keeps the turn-over test only (every face with
  // a normal, not just those that agreed with their target): a face of zero
  // area at the start may not open against its target; the faces the noise
  // turned over are free in both modes.
  const bool turn_over_only = params.mode == VertexUpdate::NoTurnover;
  auto fails = [&](std::size_t f, const Vec3& cross) {
    const Vec3& n0 = w.start_normals[f];
    const double before = n0.dot(normals[f]), along = cross.dot(normals[f]);
    if (before < 0.0 && turned_over_by_noise(f)) return false;
    if (turn_over_only) return n0.squaredNorm() > 0.0 ? !(cross.dot(n0) > 0.0) : along < 0.0;
    if (before >= 0.0 && n0.squaredNorm() > 0.0 && !(cross.dot(n0) > 0.0)) return true;
    return along < std::min(before, kAlignmentFloor) * cross.norm();
  };
  auto offends = [&](std::size_t f) {
    const Triangle& t = triangles[f];
    if (end[t[0]] == start[t[0]] && end[t[1]] == start[t[1]] && end[t[2]] == start[t[2]]) return false;
    return fails(f, area_vector(end, t));
  };
  // True when face f fails even with its corners' moves (as they stand)
  // shortened to 1 / 2^kMaxHalvings: it fails to first order in the move (a
  // face of zero area at the start whose moved normal is against its target,
  // or one more than 60 degrees off that turns further away), and halving
  // would most likely keep it failing, one round at a time, until the moves
  // are cancelled. A heuristic: the test is not monotone in the fraction of
  // the move, so a halving might have passed where this cancels; it only
  // ever cancels, so no face ends folded. On the mug scan's mesh about 3,000
  // faces per update failed in each of 10 rounds before.
  auto fails_to_first_order = [&](std::size_t f) {
    const Triangle& t = triangles[f];
    constexpr double kShortest = 1.0 / (1 << kMaxHalvings);
    auto near_start = [&](int v) { return Vec3(start[v] + kShortest * (end[v] - start[v])); };
    return fails(f, triangle_area_vector(near_start(t[0]), near_start(t[1]), near_start(t[2])));
  };
  std::vector<std::vector<int>> found(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    std::vector<int>& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
    mine.clear();
#pragma omp for schedule(static)
    for (long long f = 0; f < faces; ++f)
      if (offends(static_cast<std::size_t>(f))) mine.push_back(static_cast<int>(f));
  }
  // Backtracking, the same whatever the thread count: the moves of the
  // corners of folded faces are halved (each once per round), the faces
  // around them checked again, until none is folded. A round is three steps
  // over sets (the corners to halve, the faces to check, those that fail), so
  // it runs on all threads (on large rounds): a thread claims a corner or a
  // face by its mark, halves the corners it claimed, and after a barrier
  // checks the faces it claimed. The sets, and so the positions, do not
  // depend on which thread claimed what.
  w.offending.clear();
  for (const std::vector<int>& list : found) w.offending.insert(w.offending.end(), list.begin(), list.end());
  w.vertex_mark.assign(vertex_count, 0);
  w.vertex_cancel.assign(vertex_count, 0);
  w.thread_touched.resize(static_cast<std::size_t>(threads));
  w.thread_candidates.resize(static_cast<std::size_t>(threads));
  w.thread_offending.resize(static_cast<std::size_t>(threads));
  // Marks are claimed and cleared atomically (GCC's builtins: std::atomic_ref is C++20).
  auto claim = [](std::uint8_t& mark) {
    return __atomic_load_n(&mark, __ATOMIC_RELAXED) == 0 && __atomic_exchange_n(&mark, 1, __ATOMIC_RELAXED) == 0;
  };
  auto clear = [](std::uint8_t& mark) { __atomic_store_n(&mark, 0, __ATOMIC_RELAXED); };
  while (!w.offending.empty()) {
    const long long offending = static_cast<long long>(w.offending.size());
#pragma omp parallel num_threads(threads) if (3 * offending >= kParallelCheck)
    {
      const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
      std::vector<int>& touched = w.thread_touched[me];
      std::vector<int>& candidates = w.thread_candidates[me];
      std::vector<int>& failing = w.thread_offending[me];
      touched.clear();
      candidates.clear();
      failing.clear();
#pragma omp for schedule(static)
      for (long long i = 0; i < offending; ++i) {
        const std::size_t f = static_cast<std::size_t>(w.offending[static_cast<std::size_t>(i)]);
        // The corners of a face that fails to first order are cancelled at
        // once (a flag, set by any such face: the same whichever thread sees it).
        const bool cancel = fails_to_first_order(f);
        for (int v : triangles[f]) {
          // A corner that stays put has nothing to halve.
          if (end[v] == start[v]) continue;
          if (cancel) __atomic_store_n(&w.vertex_cancel[static_cast<std::size_t>(v)], 1, __ATOMIC_RELAXED);
          if (claim(w.vertex_mark[static_cast<std::size_t>(v)])) touched.push_back(v);
        }
      }
      // (The loop's barrier: every flag of the round is set.)
      for (int v : touched) {
        const std::size_t vs = static_cast<std::size_t>(v);
        if (w.vertex_cancel[vs]) w.halvings[vs] = kMaxHalvings - 1;
        ++w.halvings[vs];
        end[vs] = w.halvings[vs] >= kMaxHalvings ? start[vs] : Vec3(start[vs] + 0.5 * (end[vs] - start[vs]));
        for (const int* f = vertex_faces.begin(vs); f != vertex_faces.end(vs); ++f)
          if (claim(w.face_mark[static_cast<std::size_t>(*f)])) candidates.push_back(*f);
      }
#pragma omp barrier
      // Every corner of the round is halved: the claimed faces are checked.
      for (int f : candidates)
        if (offends(static_cast<std::size_t>(f))) failing.push_back(f);
#pragma omp barrier
      // Every claim of the round is made: the marks are cleared.
      for (int f : candidates) clear(w.face_mark[static_cast<std::size_t>(f)]);
      for (int v : touched) {
        clear(w.vertex_mark[static_cast<std::size_t>(v)]);
        clear(w.vertex_cancel[static_cast<std::size_t>(v)]);
      }
    }
    w.offending.clear();
    for (std::size_t t = 0; t < w.thread_offending.size(); ++t) {
      report.moves_shortened += w.thread_touched[t].size();
      w.offending.insert(w.offending.end(), w.thread_offending[t].begin(), w.thread_offending[t].end());
      w.thread_touched[t].clear();
      w.thread_offending[t].clear();
    }
  }
  return report;
}

}  // namespace

VertexUpdateReport update_vertices(std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                   const MeshAdjacency& adjacency, const std::vector<Vec3>& normals,
                                   const VertexUpdateParams& params, VertexUpdateWorkspace* workspace) {
  if (params.iterations < 0) throw Error("vertex_iterations must be >= 0, got " + std::to_string(params.iterations));
  if (normals.size() != triangles.size() || adjacency.face_count != triangles.size() ||
      adjacency.vertex_count != positions.size())
    throw Error("update_vertices: positions, triangles, adjacency and normals do not match");
  VertexUpdateWorkspace local;
  VertexUpdateWorkspace& w = workspace ? *workspace : local;
  if (params.iterations == 0) return {};
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  if (params.mode == VertexUpdate::FlipSafe || params.mode == VertexUpdate::NoTurnover)
    return flip_safe_update(positions, triangles, adjacency, normals, params, threads, w);
  paper_update(positions, triangles, adjacency, normals, params, threads, w);
  VertexUpdateReport report;
  if (params.drift_origin)
    report.boundary_vertices_limited =
        limit_boundary_drift(positions, *params.drift_origin, adjacency.boundary_vertex);
  return report;
}

std::size_t count_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                               const std::vector<Vec3>& normals_before, const std::vector<Vec3>& targets) {
  if (normals_before.size() != triangles.size() || targets.size() != triangles.size())
    throw Error("count_folded_faces: triangles and normals do not match");
  const long long faces = static_cast<long long>(triangles.size());
  long long folded = 0;
#pragma omp parallel for schedule(static) reduction(+ : folded)
  for (long long f = 0; f < faces; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    const Vec3 cross = area_vector(positions.data(), triangles[fs]);
    const Vec3& n0 = normals_before[fs];
    const bool agreed = n0.dot(targets[fs]) >= 0.0;
    const bool turned_over = agreed && n0.squaredNorm() > 0.0 && !(cross.dot(n0) > 0.0);
    const bool against_target = agreed && cross.dot(targets[fs]) < 0.0;
    folded += turned_over || against_target;
  }
  return static_cast<std::size_t>(folded);
}

std::string to_string(VertexUpdate mode) {
  switch (mode) {
    case VertexUpdate::FlipSafe: return "flip-safe";
    case VertexUpdate::NoTurnover: return "no-turnover";
    case VertexUpdate::Paper: break;
  }
  return "paper";
}

VertexUpdate parse_vertex_update(const std::string& name) {
  if (name == "paper") return VertexUpdate::Paper;
  if (name == "flip-safe") return VertexUpdate::FlipSafe;
  if (name == "no-turnover") return VertexUpdate::NoTurnover;
  throw Error("unknown vertex_update '" + name + "' (expected paper, flip-safe or no-turnover)");
}

}  // namespace gmnf

#include "gmnf/filter/auto_parameters.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <utility>

#include "denoise_common.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/neighbors/spatial_order.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/noise/random.hpp"

namespace gmnf {
namespace {

struct MeshEvidence {
  double mean_edge_length = 0.0;
  double noise_estimate = 0.0;  // in mean edge lengths
  double noise_rms = 0.0;       // in mean edge lengths
  double boundary_vertex_fraction = 0.0;
  double residual_correlation = 0.0;
  std::vector<Vec3> vertex_normals;  // unit area-weighted normals; zero where a vertex has none
  std::vector<double> residuals;     // signed, along vertex_normals; NaN where a vertex has none
  double mean_square_residual = 0.0;
};

// The evidence auto reports, in one pass over each vertex's faces (no edge
// table, no sort of the whole mesh): per vertex, its neighbours from its
// faces with how often each occurs. An edge at the vertex is interior when
// exactly two of its faces hold it, so a vertex is on the boundary when some
// neighbour occurs other than twice (an open fan, a fold-over edge). The
// residual of an interior vertex is its distance from its neighbours'
// centroid along its area-weighted normal (the faces' area vectors summed in
// face order); the noise estimate is their median / 0.6745 (= 1.4826 x the
// median absolute value), in mean edge lengths, each undirected edge counted
// once (from its lower vertex; the sum grouped by vertex, so it agrees with
// mean_edge_length() to round-off). The noise RMS is the root mean square of
// the same distances, each squared one divided by 1 + 1 / k (k neighbours:
// their centroid carries 1 / k of the noise variance). The residual
// correlation is that of the signed residuals between edge neighbours (both
// interior): the mean of r_u r_v over those edges over the mean of r_v^2.
// Faces with a repeated corner have no edges or area to measure and are left out.
MeshEvidence mesh_evidence(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  const std::size_t n = positions.size();
  auto degenerate = [](const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; };
  const CsrLists faces_of = vertex_face_lists(triangles, n);
  std::vector<double> residual(n, -1.0), edge_sum(n, 0.0);  // residual -1: none (boundary, unused, no normal)
  std::vector<double> corrected_square(n, 0.0);              // residual^2 / (1 + 1 / k)
  std::vector<double> signed_residual(n, 0.0);
  MeshEvidence e;
  e.vertex_normals.assign(n, Vec3::Zero());
  std::vector<int> edge_count(n, 0);
  std::vector<std::uint8_t> used(n, 0), boundary(n, 0);
  const long long count = static_cast<long long>(n);
#pragma omp parallel
  {
    std::vector<int> around;
#pragma omp for schedule(dynamic, 1024)
    for (long long i = 0; i < count; ++i) {
      const std::size_t v = static_cast<std::size_t>(i);
      around.clear();
      Vec3 normal = Vec3::Zero();
      for (const int* f = faces_of.begin(v); f != faces_of.end(v); ++f) {
        const Triangle& t = triangles[static_cast<std::size_t>(*f)];
        if (degenerate(t)) continue;
        normal += triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
        for (int u : t)
          if (u != static_cast<int>(v)) around.push_back(u);
      }
      if (around.empty()) continue;  // no face with three corners: unused
      used[v] = 1;
      std::sort(around.begin(), around.end());
      Vec3 centroid = Vec3::Zero();
      std::size_t distinct = 0;
      bool open = false;
      for (std::size_t a = 0; a < around.size();) {
        std::size_t b = a + 1;
        while (b < around.size() && around[b] == around[a]) ++b;
        const std::size_t u = static_cast<std::size_t>(around[a]);
        open = open || b - a != 2;
        centroid += positions[u];
        ++distinct;
        if (u > v) {
          edge_sum[v] += (positions[v] - positions[u]).norm();
          ++edge_count[v];
        }
        a = b;
      }
      boundary[v] = open;
      const double length = normal.norm();
      if (!(length > 0.0)) continue;
      e.vertex_normals[v] = normal / length;
      if (open) continue;
      centroid /= static_cast<double>(distinct);
      signed_residual[v] = e.vertex_normals[v].dot(positions[v] - centroid);
      residual[v] = std::abs(signed_residual[v]);
      corrected_square[v] = residual[v] * residual[v] / (1.0 + 1.0 / static_cast<double>(distinct));
    }
  }
  // The residuals' correlation between edge neighbours, each edge once (from
  // its lower end), summed per vertex so that the total does not depend on
  // the thread count.
  std::vector<double> cross(n, 0.0);
  std::vector<int> cross_count(n, 0);
#pragma omp parallel
  {
    std::vector<int> around;
#pragma omp for schedule(dynamic, 1024)
    for (long long i = 0; i < count; ++i) {
      const std::size_t v = static_cast<std::size_t>(i);
      if (residual[v] < 0.0) continue;
      around.clear();
      for (const int* f = faces_of.begin(v); f != faces_of.end(v); ++f) {
        const Triangle& t = triangles[static_cast<std::size_t>(*f)];
        if (degenerate(t)) continue;
        for (int u : t)
          if (u > static_cast<int>(v)) around.push_back(u);
      }
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      for (int u : around)
        if (residual[static_cast<std::size_t>(u)] >= 0.0) {
          cross[v] += signed_residual[v] * signed_residual[static_cast<std::size_t>(u)];
          ++cross_count[v];
        }
    }
  }
  double cross_sum = 0.0, signed_square_sum = 0.0;
  long long cross_edges = 0;
  double length_sum = 0.0;
  long long edges = 0;
  std::size_t used_count = 0, boundary_count = 0;
  double square_sum = 0.0;
  std::vector<double> distances;
  distances.reserve(n);
  for (std::size_t v = 0; v < n; ++v) {
    length_sum += edge_sum[v];
    edges += edge_count[v];
    used_count += used[v];
    boundary_count += boundary[v];
    if (residual[v] >= 0.0) {
      distances.push_back(residual[v]);
      square_sum += corrected_square[v];
      signed_square_sum += residual[v] * residual[v];
    }
    cross_sum += cross[v];
    cross_edges += cross_count[v];
  }
  if (cross_edges > 0 && signed_square_sum > 0.0) {
    e.mean_square_residual = signed_square_sum / static_cast<double>(distances.size());
    e.residual_correlation = (cross_sum / static_cast<double>(cross_edges)) / e.mean_square_residual;
  }
  e.residuals.assign(n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t v = 0; v < n; ++v)
    if (residual[v] >= 0.0) e.residuals[v] = signed_residual[v];
  if (edges > 0) e.mean_edge_length = length_sum / static_cast<double>(edges);
  if (!distances.empty() && e.mean_edge_length > 0.0) {
    e.noise_rms = std::sqrt(square_sum / static_cast<double>(distances.size())) / e.mean_edge_length;
    auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), middle, distances.end());
    e.noise_estimate = 1.4826 * *middle / e.mean_edge_length;
  }
  e.boundary_vertex_fraction =
      used_count > 0 ? static_cast<double>(boundary_count) / static_cast<double>(used_count) : 0.0;
  return e;
}

// The residuals' correlation between vertices d rings apart, d = 1 ..
// kProfileRings (index d - 1): the mean of r_u r_v over such pairs over the
// mean of r_v^2, from breadth-first searches out of an even sample of about
// 4,000 vertices (all of them on smaller meshes).
constexpr int kProfileRings = 6;
struct ResidualProfile {
  std::vector<double> correlation;  // index d - 1
  std::vector<long long> pairs;     // vertex pairs d rings apart it averaged over
};
// The profiles of several residual fields in one pass (the same vertex
// pairs; a field is NaN where the first one is).
std::vector<ResidualProfile> residual_profiles(const std::vector<const std::vector<double>*>& fields,
                                               const std::vector<double>& mean_squares, const CsrLists& rings) {
  const std::vector<double>& first = *fields.front();
  const std::size_t n = first.size(), k = fields.size();
  std::vector<double> sum(k * (kProfileRings + 1), 0.0);
  std::vector<long long> pairs(kProfileRings + 1, 0);
  std::vector<int> depth(n, -1), visited, frontier, next;
  const std::size_t stride = std::max<std::size_t>(1, n / 4000);
  for (std::size_t v = 0; v < n; v += stride) {
    if (std::isnan(first[v])) continue;
    frontier.assign(1, static_cast<int>(v));
    visited.assign(1, static_cast<int>(v));
    depth[v] = 0;
    for (int d = 1; d <= kProfileRings; ++d) {
      next.clear();
      for (int a : frontier)
        for (const int* b = rings.begin(static_cast<std::size_t>(a)); b != rings.end(static_cast<std::size_t>(a)); ++b)
          if (depth[static_cast<std::size_t>(*b)] < 0) {
            depth[static_cast<std::size_t>(*b)] = d;
            next.push_back(*b);
            visited.push_back(*b);
          }
      for (int b : next) {
        const std::size_t u = static_cast<std::size_t>(b);
        if (std::isnan(first[u])) continue;
        for (std::size_t f = 0; f < k; ++f)
          sum[f * (kProfileRings + 1) + static_cast<std::size_t>(d)] += (*fields[f])[v] * (*fields[f])[u];
        ++pairs[static_cast<std::size_t>(d)];
      }
      frontier.swap(next);
    }
    for (int b : visited) depth[static_cast<std::size_t>(b)] = -1;
  }
  std::vector<ResidualProfile> out(k);
  for (std::size_t f = 0; f < k; ++f) {
    out[f].correlation.assign(kProfileRings, 0.0);
    out[f].pairs.assign(pairs.begin() + 1, pairs.end());
    for (int d = 1; d <= kProfileRings; ++d)
      if (pairs[static_cast<std::size_t>(d)] > 0 && mean_squares[f] > 0.0)
        out[f].correlation[static_cast<std::size_t>(d - 1)] =
            sum[f * (kProfileRings + 1) + static_cast<std::size_t>(d)] /
            static_cast<double>(pairs[static_cast<std::size_t>(d)]) / mean_squares[f];
  }
  return out;
}

// The first ring d >= 2 at which the residuals correlate negatively beyond
// what the sample can tell from zero (below -max(floor, 2 / sqrt(pairs))),
// 0 when none. The residual is a one-ring Laplacian of the noise: for noise
// independent per vertex it correlates negatively with the neighbours' and
// positively two rings apart (they share neighbours); the residual of a
// shape's curvature correlates positively out to its extent. Noise averaged
// over a ring or two turns the sign once more, two or three rings apart
// (rings 2 to 6 are checked).
int negative_ring(const ResidualProfile& profile, double floor) {
  for (std::size_t i = 1; i < profile.correlation.size(); ++i) {
    if (profile.pairs[i] <= 0) continue;
    const double bound = std::max(floor, 2.0 / std::sqrt(static_cast<double>(profile.pairs[i])));
    if (profile.correlation[i] < -bound) return static_cast<int>(i) + 1;
  }
  return 0;
}

// For the field a on the vertices with a residual: the RMS of its one-ring
// residual a_v - mean(a_u), each square divided by 1 + 1 / k as noise_rms
// does, and that residual's correlation between neighbours; the residual
// itself (NaN where the input has none) and its mean square.
struct FieldResidual {
  double rms = 0.0;
  double correlation = 0.0;
  std::vector<double> residual;
  double mean_square = 0.0;
};
FieldResidual field_residual(const std::vector<double>& a, const CsrLists& rings, const MeshEvidence& e) {
  const std::size_t n = a.size();
  std::vector<double> r(n, std::numeric_limits<double>::quiet_NaN());
  double corrected = 0.0, square = 0.0;
  std::size_t used = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const std::size_t k = rings.count(v);
    if (std::isnan(e.residuals[v]) || k == 0) continue;
    double around = 0.0;
    for (const int* u = rings.begin(v); u != rings.end(v); ++u) around += a[static_cast<std::size_t>(*u)];
    r[v] = a[v] - around / static_cast<double>(k);
    corrected += r[v] * r[v] / (1.0 + 1.0 / static_cast<double>(k));
    square += r[v] * r[v];
    ++used;
  }
  double cross = 0.0;
  long long pairs = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (std::isnan(r[v])) continue;
    for (const int* u = rings.begin(v); u != rings.end(v); ++u)
      if (static_cast<std::size_t>(*u) > v && !std::isnan(r[static_cast<std::size_t>(*u)])) {
        cross += r[v] * r[static_cast<std::size_t>(*u)];
        ++pairs;
      }
  }
  FieldResidual out;
  if (used > 0) out.mean_square = square / static_cast<double>(used);
  out.residual = std::move(r);
  if (used == 0 || !(square > 0.0)) return out;
  out.rms = std::sqrt(corrected / static_cast<double>(used));
  if (pairs > 0) out.correlation = (cross / static_cast<double>(pairs)) / (square / static_cast<double>(used));
  return out;
}

// The mesh the probes run on. Up to `budget` faces (at least 2,500; 0: no
// limit) it is the whole mesh; beyond, a sample: up to 16 runs of at least
// 2,500 consecutive faces in the Morton order of their centroids (compact
// pieces), spread evenly along the curve, budget faces in all. `normals`
// are the scoring normals, zero where a vertex is not scored: it has no
// normal, or it lies within two rings of the cut (a vertex with a face
// outside the sample), where the sample's artificial boundary moves
// differently from the mesh.
struct ProbeMesh {
  std::vector<Triangle> triangles;
  std::vector<int> vertex_of;  // probe vertex -> input vertex
  std::vector<Vec3> normals;
  std::size_t scored = 0;
};

ProbeMesh probe_sample(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                       const std::vector<Vec3>& vertex_normals, std::size_t budget) {
  ProbeMesh m;
  const std::size_t face_count = triangles.size();
  constexpr std::size_t kSmallestPiece = 2500;
  if (budget > 0) budget = std::max(budget, kSmallestPiece);
  std::vector<int> faces;  // input faces in the sample, ascending
  if (budget == 0 || face_count <= budget) {
    faces.resize(face_count);
    for (std::size_t f = 0; f < face_count; ++f) faces[f] = static_cast<int>(f);
  } else {
    const std::vector<int> along = morton_order(face_centroids(positions, triangles));
    // At least 2,500 faces a piece: smaller pieces are mostly cut band, and
    // their boundaries bend the probes' counts (a 20,000-face torus sampled
    // in 16 pieces of 312 faces chose 7 iterations instead of 75).
    const std::size_t pieces = std::clamp<std::size_t>(budget / kSmallestPiece, 1, 16);
    const std::size_t piece = budget / pieces;
    for (std::size_t k = 0; k < pieces; ++k) {
      const std::size_t first = k * face_count / pieces;
      for (std::size_t i = first; i < std::min(face_count, first + piece); ++i) faces.push_back(along[i]);
    }
    std::sort(faces.begin(), faces.end());
  }
  std::vector<std::uint8_t> in_sample(face_count, 0);
  for (int f : faces) in_sample[static_cast<std::size_t>(f)] = 1;
  // Vertices with a face outside the sample: the cut.
  std::vector<std::uint8_t> near_cut(positions.size(), 0);
  for (std::size_t f = 0; f < face_count; ++f)
    if (!in_sample[f])
      for (int v : triangles[f]) near_cut[static_cast<std::size_t>(v)] = 1;
  for (int ring = 0; ring < 2; ++ring) {  // widened by two rings through the sample's faces
    std::vector<std::uint8_t> wider = near_cut;
    for (int f : faces) {
      const Triangle& t = triangles[static_cast<std::size_t>(f)];
      if (near_cut[static_cast<std::size_t>(t[0])] || near_cut[static_cast<std::size_t>(t[1])] ||
          near_cut[static_cast<std::size_t>(t[2])])
        for (int v : t) wider[static_cast<std::size_t>(v)] = 1;
    }
    near_cut.swap(wider);
  }
  std::vector<int> probe_vertex(positions.size(), -1);
  m.triangles.reserve(faces.size());
  for (int f : faces) {
    Triangle t = triangles[static_cast<std::size_t>(f)];
    for (int& v : t) {
      int& mapped = probe_vertex[static_cast<std::size_t>(v)];
      if (mapped < 0) {
        mapped = static_cast<int>(m.vertex_of.size());
        m.vertex_of.push_back(v);
        const Vec3& n = vertex_normals[static_cast<std::size_t>(v)];
        const bool scored = !near_cut[static_cast<std::size_t>(v)] && n.squaredNorm() > 0.0;
        m.normals.push_back(scored ? n : Vec3::Zero());
        m.scored += scored;
      }
      v = mapped;
    }
    m.triangles.push_back(t);
  }
  // Pieces so thin that every vertex is near the cut (a mesh in many small
  // components): the whole mesh instead.
  if (m.scored == 0 && faces.size() < face_count) return probe_sample(positions, triangles, vertex_normals, 0);
  return m;
}

// The parameters every run of auto shares: the local scheme, the
// no-turnover update, no whiteness test unless stop_when_white() adds it.
GuidedFilterParams auto_base(const GuidedFilterParams& base, int normal_iterations) {
  GuidedFilterParams p = base;
  p.scheme = Scheme::Local;
  p.normal_iterations = normal_iterations;
  p.vertex_update = VertexUpdate::NoTurnover;
  p.stop_when_residual_white = false;
  return p;
}

void stop_when_white(GuidedFilterParams& p, const AutoRules& rules) {
  p.stop_when_residual_white = true;
  p.residual_white_threshold = rules.white_threshold;
  p.residual_white_value_threshold = rules.white_value_threshold;
}

std::string whiteness_text(const AutoRules& rules) {
  return "until the residual is white (correlation between edge neighbours >= " + number_text(rules.white_threshold) +
         " by sign and >= " + number_text(rules.white_value_threshold) + " by value), at most " +
         std::to_string(rules.max_normal_iterations);
}

// The probes' parameters but sigma_r: they share one setup.
GuidedFilterParams probe_params(const GuidedFilterParams& base, const AutoRules& rules) {
  GuidedFilterParams p = auto_base(base, std::min(rules.max_probe_iterations, rules.max_normal_iterations));
  p.stop_change_deg = 0.0;  // the probe's own rule ends it
  return p;
}

// The seed of the recorrupting noise's stream: rules.seed through the
// SplitMix64 finalizer (Steele, Lea, Flood, "Fast splittable pseudorandom
// number generators", OOPSLA 2014), salted. add_noise() draws one normal
// sample per vertex in vertex order from RandomStream(seed), along the vertex
// normals, as the probes do: with the same seed as the input's noise, z was
// that noise scaled, y2 = y - z nearly the clean mesh, and the probes scored
// against the ground truth (scores of 0.2 to 0.4 instead of about 2 on
// meshes made by `gmnf noise --seed 1`, until 2026-12-25).
std::uint64_t recorruption_seed(std::uint64_t seed) {
  std::uint64_t z = seed ^ 0x7265636F72727570ull;  // "recorrup"
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One probe: the filter with `sigma_r` on y1, scored against y2 after every
// iteration, until probe_patience says the best count is behind it.

RecorruptionProbe run_probe(const std::vector<Vec3>& y1, const std::vector<Vec3>& y2,
                            const std::vector<Triangle>& triangles, const GuidedFilterSetup& setup,
                            const std::vector<Vec3>& normals, double noise_sigma, std::size_t scored,
                            const GuidedFilterParams& base, double sigma_r, const AutoRules& rules) {
  RecorruptionProbe probe;
  probe.sigma_r = sigma_r;
  GuidedFilterParams p = probe_params(base, rules);
  const int probe_iterations = p.normal_iterations;
  p.sigma_r = sigma_r;
  std::vector<Vec3> work = y1;
  const double scale = 1.0 / (noise_sigma * noise_sigma * static_cast<double>(scored));
  guided_filter(work, triangles, p, setup, {}, [&](const IterationState& state) {
    // Serial, in vertex order: the same sum for any thread count.
    double sum = 0.0;
    const std::vector<Vec3>& x = *state.positions;
    for (std::size_t v = 0; v < x.size(); ++v) {
      const double along = normals[v].dot(x[v] - y2[v]);
      sum += along * along;
    }
    const double score = sum * scale;
    probe.scores.push_back(score);
    if (probe.best_iterations == 0 || score < probe.best_score) {
      probe.best_score = score;
      probe.best_iterations = state.iteration;
    }
    if (state.iteration >= probe.best_iterations + rules.probe_patience) *state.stop = true;
  });
  probe.still_falling = probe.best_iterations == probe_iterations;
  return probe;
}

}  // namespace

AutoParameters choose_parameters(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                 const GuidedFilterParams& base, const AutoRules& rules) {
  const auto start = std::chrono::steady_clock::now();
  auto seconds_so_far = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  try {
    detail::check_mesh(positions, triangles);  // faces, finite coordinates, indices in range
  } catch (const Error& e) {
    throw Error("auto parameters: " + e.reason(), "", e.element());
  }
  if (rules.max_normal_iterations < 0 || rules.max_probe_iterations < 1)
    throw Error("auto parameters: max_normal_iterations must be at least 0 and max_probe_iterations at least 1");
  if (rules.method == AutoMethod::Recorrupted) {
    if (rules.sigma_r_candidates.empty()) throw Error("auto parameters: no candidate sigma_r");
    if (rules.probe_patience < 1)
      throw Error("auto parameters: probe_patience must be at least 1, got " + std::to_string(rules.probe_patience));
    for (std::size_t i = 0; i < rules.sigma_r_candidates.size(); ++i)
      if (!(rules.sigma_r_candidates[i] > 0.0) || (i > 0 && !(rules.sigma_r_candidates[i] > rules.sigma_r_candidates[i - 1])))
        throw Error("auto parameters: the candidate sigma_r must be positive and ascending");
  }
  AutoParameters out;
  out.method = rules.method;
  const MeshEvidence evidence = mesh_evidence(positions, triangles);
  out.mean_edge_length = evidence.mean_edge_length;
  out.noise_estimate = evidence.noise_estimate;
  out.noise_rms = evidence.noise_rms;
  out.boundary_vertex_fraction = evidence.boundary_vertex_fraction;
  out.residual_correlation = evidence.residual_correlation;
  GuidedFilterParams& p = out.params;
  const double noise_sigma = evidence.noise_rms * evidence.mean_edge_length;

  if (rules.max_normal_iterations == 0) {  // nothing to choose: no iterations
    p = auto_base(base, 0);
    p.sigma_r = rules.method == AutoMethod::Whiteness ? rules.sigma_r : rules.sigma_r_candidates.front();
    out.reason = "normal iterations: 0, as given (nothing chosen)";
    out.choose_seconds = seconds_so_far();
    return out;
  }
  if (rules.method == AutoMethod::Whiteness || !(noise_sigma > 0.0)) {
    p = auto_base(base, rules.max_normal_iterations);
    stop_when_white(p, rules);
    p.sigma_r = rules.sigma_r;
    out.count_by_whiteness = true;
    out.reason = std::string(rules.method == AutoMethod::Recorrupted ? "no noise measured, so no probes; " : "") +
                 "normal iterations: " + whiteness_text(rules) + "; sigma_r " + number_text(rules.sigma_r) +
                 "; no-turnover vertex update; other parameters as given";
    out.choose_seconds = seconds_so_far();
    return out;
  }

  // y1 = y + z and y2 = y - z, z ~ N(0, s^2) along the vertex normals, drawn
  // for every vertex in order, then the probes' mesh: the whole mesh or its sample.
  RandomStream random(recorruption_seed(rules.seed));
  std::vector<Vec3> z(positions.size(), Vec3::Zero());
  for (std::size_t v = 0; v < positions.size(); ++v)
    if (evidence.vertex_normals[v].squaredNorm() > 0.0)  // unused, or no area: not recorrupted, not scored
      z[v] = noise_sigma * random.normal() * evidence.vertex_normals[v];
  // Noise spanning several edges (docs/auto_parameters.md, "Known limit"):
  // recorrupting noise independent per vertex makes the probes stop after
  // one or two iterations there. When the residuals correlate between
  // neighbours beyond rules.correlated_residual, their correlation d rings
  // apart tells noise from shape: noise decorrelates within a few rings
  // (4 to 6 rings apart its correlation is below rules.decorrelated_fraction
  // of the neighbours'), a smooth surface's residual (curvature, the
  // triangulation's pattern) keeps a tail. Noise averaged over only a ring or
  // two correlates little between neighbours, but its residual turns
  // negative two or three rings apart (negative_ring), which neither noise
  // independent per vertex nor a shape does; where the triangulation is
  // irregular it stays near zero two rings apart, well below the white
  // recorrupting noise's on the same mesh. For such noise, z is averaged
  // with the neighbours as many times (0, 1, 2, 4, ..., 32) as brings its own
  // residual's neighbour correlation closest to the input's, then scaled so
  // that its residual has the input's RMS (the estimate z matched before).
  std::string smoothing_text;
  {
    const CsrLists rings = vertex_neighbors(triangles, vertex_face_lists(triangles, positions.size()));
    // The input's residual profile, and that of the white recorrupting noise
    // z on this mesh (its one-ring residual, where the input's is measured).
    std::vector<double> white_field(positions.size(), 0.0);
    for (std::size_t v = 0; v < positions.size(); ++v) white_field[v] = z[v].dot(evidence.vertex_normals[v]);
    const FieldResidual white_residual = field_residual(white_field, rings, evidence);
    const std::vector<ResidualProfile> profiles =
        residual_profiles({&evidence.residuals, &white_residual.residual},
                          {evidence.mean_square_residual, white_residual.mean_square}, rings);
    const ResidualProfile& profile = profiles[0];
    const ResidualProfile& white = profiles[1];
    const double below_white = white.correlation[1] - profile.correlation[1];
    out.residual_profile = profile.correlation;
    const double far_correlation = *std::min_element(out.residual_profile.begin() + 3, out.residual_profile.end());
    const bool correlated = evidence.residual_correlation > rules.correlated_residual;
    const bool decorrelates = far_correlation < rules.decorrelated_fraction * out.residual_profile.front();
    const int sign_ring = negative_ring(profile, rules.negative_correlation);
    std::string why;
    if (correlated && decorrelates)
      why = "the input's " + number_text(evidence.residual_correlation) + ", which 4 to " +
            std::to_string(kProfileRings) + " rings apart falls below " + number_text(rules.decorrelated_fraction) +
            " of that: noise spanning several edges";
    else if (sign_ring > 0)
      why = "the input's " + number_text(evidence.residual_correlation) + ", whose correlation " +
            std::to_string(sign_ring) + " rings apart is negative (" +
            number_text(out.residual_profile[static_cast<std::size_t>(sign_ring - 1)]) +
            "): noise spanning a ring or more";
    else if (below_white > std::max(rules.below_white_correlation,
                                    3.0 / std::sqrt(static_cast<double>(std::max<long long>(1, profile.pairs[1])))))
      // The difference of two estimates over the same pairs: on small meshes
      // (fewer than 10,000 pairs two rings apart) their spread sets the bar.
      why = "the input's " + number_text(evidence.residual_correlation) + ", whose correlation two rings apart (" +
            number_text(profile.correlation[1]) + ") is " + number_text(below_white) +
            " below that of noise independent per vertex on this mesh: noise spanning a ring or more";
    if (why.empty()) {
      if (correlated)
        smoothing_text = "; the residuals correlate between neighbours (" + number_text(evidence.residual_correlation) +
                         ") and still by " + number_text(far_correlation) + " or more 4 to " +
                         std::to_string(kProfileRings) +
                         " rings apart: taken for the shape (a smooth surface with little noise), so the recorrupting "
                         "noise is independent per vertex";
    } else {
      std::vector<double> field = white_field, best_field;
      double best_gap = std::numeric_limits<double>::infinity(), best_rms = 0.0, best_correlation = 0.0;
      int done = 0;
      // 0 passes (independent per vertex) is a candidate too: where only the
      // sign of the profile or the comparison with white noise said so, white
      // recorrupting noise may still match best.
      for (int passes : {0, 1, 2, 4, 8, 16, 32}) {
        if (passes > done) average_with_neighbors(field, rings, passes - done);
        done = passes;
        const FieldResidual r = passes == 0 ? white_residual : field_residual(field, rings, evidence);
        const double gap = std::abs(r.correlation - evidence.residual_correlation);
        if (gap < best_gap && r.rms > 0.0) {
          best_gap = gap;
          best_field = field;
          best_rms = r.rms;
          best_correlation = r.correlation;
          out.recorruption_passes = passes;
        }
      }
      if (out.recorruption_passes > 0) {
        const double scale = noise_sigma / best_rms;
        for (std::size_t v = 0; v < positions.size(); ++v) z[v] = scale * best_field[v] * evidence.vertex_normals[v];
        smoothing_text = "; recorrupting noise averaged with the neighbours " + std::to_string(out.recorruption_passes) +
                         " times (its residual's neighbour correlation " + number_text(best_correlation) + ", " + why + ")";
      } else {
        smoothing_text = "; noise spanning a ring or more suspected (" + why +
                         "), but recorrupting noise independent per vertex matched best (its residual's neighbour "
                         "correlation " + number_text(best_correlation) + ")";
      }
    }
  }
  ProbeMesh probe_mesh = probe_sample(positions, triangles, evidence.vertex_normals, rules.probe_faces);
  out.probe_faces = probe_mesh.triangles.size();
  out.probe_scored_vertices = probe_mesh.scored;
  if (probe_mesh.scored == 0) throw Error("auto parameters: no vertex to score the probes on");
  std::vector<Vec3> y1(probe_mesh.vertex_of.size()), y2(probe_mesh.vertex_of.size());
  for (std::size_t v = 0; v < probe_mesh.vertex_of.size(); ++v) {
    const std::size_t original = static_cast<std::size_t>(probe_mesh.vertex_of[v]);
    y1[v] = positions[original] + z[original];
    y2[v] = positions[original] - z[original];
  }
  const std::vector<Triangle>& probe_triangles = probe_mesh.triangles;
  // One setup (order, adjacency, N_i, patches) for every probe: they filter the same y1.
  const GuidedFilterSetup setup = prepare_guided_filter(y1, probe_triangles, probe_params(base, rules));
  const std::vector<Vec3>& probe_normals = probe_mesh.normals;
  const std::size_t scored = probe_mesh.scored;
  // Narrowest first. When its probe still improves at its last iteration,
  // the shape takes many iterations of it, unless it is smooth: the narrowest
  // is kept as soon as a wider kernel scores worse than it (the shape has
  // features a wide kernel rounds off, so it is piecewise flat); a smooth
  // shape scores better under every wider kernel. The widest is tried first
  // (on a piecewise-flat shape it is the surest to score worse, and its
  // probe ends soonest); the outcome does not depend on the order. Otherwise
  // the candidates are tried in ascending order until one scores worse than
  // the one before (the score is taken to have one minimum over sigma_r).
  const std::vector<double>& candidates = rules.sigma_r_candidates;
  out.probes.push_back(run_probe(y1, y2, probe_triangles, setup, probe_normals, noise_sigma, scored, base, candidates[0], rules));
  bool narrowest_kept = false;
  if (out.probes.front().still_falling) {
    for (std::size_t k = 1; k < candidates.size(); ++k) {
      // k = 1 is the widest, then the others in ascending order.
      const double sigma_r = k == 1 ? candidates.back() : candidates[k - 1];
      out.probes.push_back(run_probe(y1, y2, probe_triangles, setup, probe_normals, noise_sigma, scored, base, sigma_r, rules));
      if (out.probes.back().best_score > out.probes.front().best_score) {
        narrowest_kept = true;
        break;
      }
    }
  } else {
    for (std::size_t i = 1; i < candidates.size(); ++i) {
      out.probes.push_back(run_probe(y1, y2, probe_triangles, setup, probe_normals, noise_sigma, scored, base, candidates[i], rules));
      if (out.probes[i].best_score > out.probes[i - 1].best_score) break;
    }
  }
  const RecorruptionProbe& best =
      narrowest_kept ? out.probes.front()
                     : *std::min_element(out.probes.begin(), out.probes.end(),
                                         [](const RecorruptionProbe& a, const RecorruptionProbe& b) {
                                           return a.best_score < b.best_score;
                                         });
  p = auto_base(base, best.still_falling ? rules.max_normal_iterations : best.best_iterations);
  p.sigma_r = best.sigma_r;
  std::string count_text =
      best.still_falling
          ? std::to_string(rules.max_normal_iterations) +
                ", the most (the probe's score was still falling at its last iteration)"
          : std::to_string(best.best_iterations) + ", the probe's best count";
  if (best.sigma_r == rules.sigma_r_candidates.front() && rules.sigma_r_candidates.size() > 1 &&
      out.recorruption_passes == 0) {
    // The narrowest kernel won: a piecewise-flat (CAD-like) shape, whose
    // normals keep improving long after its positions stop (faces that
    // straddle a crease straighten as their corners slide onto it), so the
    // probe's own count is too low; the most is run. Until 2026-12-25 the
    // whiteness test decided it: on the CAD scans of the scan benchmark it
    // stopped after 9 to 39 iterations where 75 to 150 were best
    // (docs/auto_parameters.md, "The count when the narrow kernel wins").
    // With recorrupting noise averaged over the neighbours the probe's count
    // stands, as before; where the narrow kernel won there on the inputs
    // measured (scans of Fandisk0.3 and Block0.4 at noise 0 to 0.0002), its
    // probe was still falling, so that count is the most as well.
    p.normal_iterations = rules.max_normal_iterations;
    count_text = std::to_string(rules.max_normal_iterations) +
                 ", the most" +
                 (narrowest_kept ? " (the narrowest sigma_r still improved at its probe's last iteration and a "
                                   "wider one scored worse: a piecewise-flat shape)"
                                 : " (the narrowest sigma_r scored lowest: a piecewise-flat shape)");
  }
  out.reason = "recorrupted probes (noise RMS " + number_text(evidence.noise_rms) + " mean edge lengths" +
               smoothing_text + "; best score per sigma_r " + probes_text(out.probes) + "): sigma_r " +
               number_text(best.sigma_r) + "; normal iterations " + count_text +
               "; no-turnover vertex update; other parameters as given";
  out.choose_seconds = seconds_so_far();
  return out;
}

std::string probes_text(const std::vector<RecorruptionProbe>& probes) {
  std::string text;
  for (const RecorruptionProbe& probe : probes)
    text += (text.empty() ? "" : ", ") + number_text(probe.sigma_r) + ": " + number_text(probe.best_score) + " at " +
            std::to_string(probe.best_iterations);
  return text;
}

std::string to_string(AutoMethod method) { return method == AutoMethod::Whiteness ? "whiteness" : "recorrupted"; }

AutoMethod parse_auto_method(const std::string& name) {
  if (name == "recorrupted") return AutoMethod::Recorrupted;
  if (name == "whiteness") return AutoMethod::Whiteness;
  throw Error("unknown auto_method '" + name + "' (expected recorrupted or whiteness)");
}

}  // namespace gmnf

#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <random>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/guidance.hpp"
#include "gmnf/filter/residual_whiteness.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/filter/vertex_update.hpp"
#include "gmnf/generate/shapes.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/noise/noise.hpp"
#include "reference_guided_filter.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {

double max_displacement(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

double diagonal(const std::vector<Vec3>& p) { return bounding_box(p).diagonal(); }

/// Mean angle (degrees) between the face normals of two meshes with the same faces.
double mean_angle(const TriangleSoup& a, const TriangleSoup& b) {
  const auto na = face_normals(a.positions, a.triangles);
  const auto nb = face_normals(b.positions, b.triangles);
  double sum = 0.0;
  for (std::size_t f = 0; f < na.size(); ++f) sum += std::acos(std::clamp(na[f].dot(nb[f]), -1.0, 1.0));
  return sum / double(na.size()) * 180.0 / M_PI;
}

/// Faces whose normal points against the truth's (the flipped_faces of gmnf evaluate).
std::size_t flipped_faces(const TriangleSoup& a, const TriangleSoup& truth) {
  const auto na = face_normals(a.positions, a.triangles);
  const auto nb = face_normals(truth.positions, truth.triangles);
  std::size_t flipped = 0;
  for (std::size_t f = 0; f < na.size(); ++f) flipped += na[f].dot(nb[f]) < 0.0;
  return flipped;
}

/// A "roof": the grid folded along x = n/2 by `angle` radians; side(f) tells which half a face is on.
TriangleSoup roof(int n, double angle) {
  TriangleSoup s = test::grid(n);
  const double ridge = n / 2.0;
  for (Vec3& p : s.positions)
    if (p.x() > ridge) {
      const double d = p.x() - ridge;
      p = Vec3(ridge + d * std::cos(angle), p.y(), d * std::sin(angle));
    }
  return s;
}

/// Compares patch_guidance_normals with a brute-force evaluation of Eq. 7-11
/// and Algorithm 2 straight from the definitions.
/// True when faces f and g of `s` share at least one vertex.
bool share_a_vertex(const TriangleSoup& s, std::size_t f, std::size_t g) {
  for (int u : s.triangles[f])
    for (int w : s.triangles[g])
      if (u == w) return true;
  return false;
}

/// Also checks that at least `listed_at_least` patches keep an explicit edge
/// list, at least `shortcut_at_least` take the spoke sums alone and at least
/// `extra_at_least` the spoke sums and the edges with no corner end.
void check_guidance_by_brute_force(const TriangleSoup& s, std::size_t listed_at_least,
                                   std::size_t shortcut_at_least, std::size_t extra_at_least = 0) {
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const auto normals = face_normals(s.positions, s.triangles);
  const auto areas = face_areas(s.positions, s.triangles);
  std::vector<Vec3> guidance;
  std::vector<int> chosen;
  GuidanceWorkspace workspace;
  const GuidancePatches patches = guidance_patches(s.triangles, a);
  auto patches_of_kind = [&](std::uint8_t kind) {
    return static_cast<std::size_t>(std::count(patches.listed.begin(), patches.listed.end(), kind));
  };
  CHECK(patches_of_kind(GuidancePatches::kListed) >= listed_at_least);
  CHECK(patches_of_kind(GuidancePatches::kSpokes) >= shortcut_at_least);
  CHECK(patches_of_kind(GuidancePatches::kSpokesAndExtra) >= extra_at_least);
  patch_guidance_normals(normals, areas, s.triangles, a, patches, guidance, workspace, 0, &chosen);

  // Brute force, straight from the definitions: P_k = the faces sharing a vertex with f_k.
  const std::size_t faces = s.triangles.size();
  auto shares_vertex = [&](std::size_t f, std::size_t g) { return share_a_vertex(s, f, g); };
  auto valid = [&](std::size_t f) { return areas[f] > 0.0 && normals[f].squaredNorm() > 0.0; };
  std::vector<double> h(faces);
  std::vector<Vec3> mean(faces);
  for (std::size_t k = 0; k < faces; ++k) {
    std::vector<std::size_t> patch;
    for (std::size_t f = 0; f < faces; ++f)
      if (shares_vertex(k, f)) patch.push_back(f);
    double phi_patch = 0.0, max_phi = 0.0, sum_phi = 0.0;  // Phi(P) (Eq. 8), R(P) (Eq. 9)
    Vec3 m = Vec3::Zero();
    for (std::size_t x : patch) {
      if (!valid(x)) continue;
      m += areas[x] * normals[x];
      for (std::size_t y : patch)
        if (valid(y)) phi_patch = std::max(phi_patch, (normals[x] - normals[y]).norm());
    }
    for (const auto& e : a.interior_edges) {  // edges whose two faces are both in P_k
      const std::size_t f0 = static_cast<std::size_t>(e[0]), f1 = static_cast<std::size_t>(e[1]);
      if (!shares_vertex(k, f0) || !shares_vertex(k, f1) || !valid(f0) || !valid(f1)) continue;
      const double phi = (normals[f0] - normals[f1]).norm();
      max_phi = std::max(max_phi, phi);
      sum_phi += phi;
    }
    h[k] = phi_patch * max_phi / (1e-9 + sum_phi);  // H(P) (Eq. 10)
    mean[k] = m.norm() > 0.0 ? Vec3(m.normalized()) : Vec3::Zero();
  }
  for (std::size_t k = 0; k < faces; ++k) {
    INFO("patch " << k);
    // H and the mean normals are kept in single precision (GuidanceWorkspace::patch).
    CHECK(workspace.patch[k][3] == Approx(h[k]).epsilon(1e-6).margin(1e-12));
  }
  // Algorithm 2: each face takes the mean normal of the patch of least H among those containing it.
  for (std::size_t i = 0; i < faces; ++i) {
    double best = 1e300;
    for (std::size_t k = 0; k < faces; ++k)
      if (shares_vertex(i, k)) best = std::min(best, h[k]);
    const std::size_t k = static_cast<std::size_t>(chosen[i]);
    INFO("face " << i << " chose patch " << k);
    CHECK(shares_vertex(i, k));
    CHECK(h[k] <= best * (1 + 1e-6) + 1e-12);  // H in single precision: a near tie may go either way
    CHECK((guidance[i] - mean[k]).norm() < 1e-6);
  }
}

/// The guidance of `s` with every patch taking Phi(P) from its corners' face
/// lists (large_patch 0) equals, bit for bit, the one of the pairwise path
/// (large_patch beyond every patch).
void check_large_patch_path(const TriangleSoup& s) {
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const auto normals = face_normals(s.positions, s.triangles);
  const auto areas = face_areas(s.positions, s.triangles);
  const GuidancePatches patches = guidance_patches(s.triangles, a);
  std::vector<Vec3> pairwise, by_corners;
  std::vector<int> chosen_pairwise, chosen_by_corners;
  GuidanceWorkspace w_pairwise, w_by_corners;
  w_pairwise.large_patch = std::numeric_limits<std::size_t>::max();
  w_by_corners.large_patch = 0;
  patch_guidance_normals(normals, areas, s.triangles, a, patches, pairwise, w_pairwise, 0, &chosen_pairwise);
  patch_guidance_normals(normals, areas, s.triangles, a, patches, by_corners, w_by_corners, 0, &chosen_by_corners);
  for (std::size_t k = 0; k < w_pairwise.patch.size(); ++k) CHECK(w_by_corners.patch[k][3] == w_pairwise.patch[k][3]);
  CHECK(chosen_by_corners == chosen_pairwise);
  CHECK(by_corners == pairwise);
  // A threshold inside the range of patch sizes: large and small patches
  // interleave (each small patch's diameter is taken after the next small
  // patch's members are gathered, from the other of two buffers), on one
  // thread and on two (whose chunks start elsewhere).
  std::vector<std::size_t> sizes(a.face_count);
  for (std::size_t k = 0; k < a.face_count; ++k) sizes[k] = a.face_ring.count(k) + 1;
  const std::size_t smallest = *std::min_element(sizes.begin(), sizes.end());
  const std::size_t largest = *std::max_element(sizes.begin(), sizes.end());
  if (smallest == largest) return;
  std::vector<std::size_t> sorted = sizes;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const std::size_t threshold = std::min(sorted[sorted.size() / 2], largest - 1);
  std::size_t switches = 0;  // consecutive patches of different kinds
  for (std::size_t k = 1; k < sizes.size(); ++k) switches += (sizes[k] > threshold) != (sizes[k - 1] > threshold);
  CHECK(switches > 0);
  for (int threads : {1, 2}) {
    std::vector<Vec3> mixed;
    std::vector<int> chosen_mixed;
    GuidanceWorkspace w_mixed;
    w_mixed.large_patch = threshold;
    patch_guidance_normals(normals, areas, s.triangles, a, patches, mixed, w_mixed, threads, &chosen_mixed);
    INFO("large_patch " << threshold << ", " << threads << " threads, " << switches << " switches");
    std::size_t differing = 0;
    for (std::size_t k = 0; k < w_pairwise.patch.size(); ++k) differing += w_mixed.patch[k][3] != w_pairwise.patch[k][3];
    CHECK(differing == 0);
    CHECK(chosen_mixed == chosen_pairwise);
    CHECK(mixed == pairwise);
  }
}

/// Two apexes over a ring of n vertices (a double cone, closed), the ring
/// jittered: every face's patch holds the n faces around its apex.
TriangleSoup double_cone(int n) {
  TriangleSoup s;
  for (int i = 0; i < n; ++i) {
    const double angle = 2.0 * 3.14159265358979323846 * i / n;
    s.positions.emplace_back(std::cos(angle), std::sin(angle), 0.02 * std::sin(7.0 * i));
  }
  s.positions.emplace_back(0.0, 0.0, 1.0);
  s.positions.emplace_back(0.0, 0.0, -1.0);
  for (int i = 0; i < n; ++i) {
    s.triangles.push_back({i, (i + 1) % n, n});
    s.triangles.push_back({(i + 1) % n, i, n + 1});
  }
  return s;
}


}  // namespace

TEST_CASE("a noise-free plane comes back unchanged", "[filter]") {
  for (Neighborhood neighborhood : {Neighborhood::Geometric, Neighborhood::Topological})
    for (Guidance guidance : {Guidance::Patch, Guidance::Self, Guidance::None}) {
      TriangleSoup plane = test::grid(12, 0.1);
      const std::vector<Vec3> before = plane.positions;
      GuidedFilterParams params;
      params.neighborhood = neighborhood;
      params.guidance = guidance;
      guided_filter(plane.positions, plane.triangles, params);
      CHECK(max_displacement(before, plane.positions) < 1e-9 * diagonal(before));
    }
}

TEST_CASE("a noise-free cube comes back unchanged", "[filter]") {
  // With sigma_r = 0.35 a face next to an edge still gives the perpendicular side a
  // range weight of exp(-2 / (2 * 0.35^2)) = 2.9e-4, which rounds the edges slightly
  // (a property of Eq. 4: measured 2.6e-4 of the diagonal for this cube). With
  // sigma_r = 0.2 that weight is 1.4e-11 and the cube stays put to round-off.
  // (A triangle whose three vertices all lie on cube edges has no one-sided patch
  // at all; test::cube splits its squares so that none does.)
  TriangleSoup cube = test::cube(8);
  const std::vector<Vec3> before = cube.positions;
  GuidedFilterParams params;
  params.sigma_r = 0.2;
  guided_filter(cube.positions, cube.triangles, params);
  CHECK(max_displacement(before, cube.positions) < 1e-9 * diagonal(before));

  TriangleSoup at_defaults = test::cube(8);
  guided_filter(at_defaults.positions, at_defaults.triangles);
  const double moved = max_displacement(before, at_defaults.positions) / diagonal(before);
  INFO("relative displacement at default sigma_r: " << moved);
  CHECK(moved < 1e-3);
}

TEST_CASE("filtered normals are unit length and the output finite", "[filter]") {
  TriangleSoup sphere_like = test::cube(6);
  test::jitter(sphere_like, 0.01, 5);
  int observed = 0;
  guided_filter(sphere_like.positions, sphere_like.triangles, {}, {}, [&](const IterationState& state) {
    ++observed;
    for (const Vec3& n : *state.filtered_normals) REQUIRE(std::abs(n.norm() - 1.0) < 1e-12);
  });
  CHECK(observed == 20);
  CHECK(all_finite(sphere_like.positions));
}

TEST_CASE("the guided filter lowers the normal error on a noisy cube", "[filter]") {
  const TriangleSoup clean = test::cube(10);
  TriangleSoup noisy = clean;
  test::jitter(noisy, 0.01, 9);  // 0.1 of the edge length
  const double before = mean_angle(noisy, clean);
  guided_filter(noisy.positions, noisy.triangles);
  const double after = mean_angle(noisy, clean);
  INFO("mean angle before " << before << " after " << after);
  // Measured 0.6098 deg (from 5.204). The run is deterministic (fixed seed, the
  // same result for any thread count), so only libm and compiler round-off can
  // move it, by far less than the 1 % allowed; halving the Eq. 6 step or
  // dropping the guidance moves it by more.
  CHECK(after == Approx(0.6098).epsilon(0.01));
}

TEST_CASE("guidance patches on a two-plane crease do not straddle it", "[filter]") {
  const int n = 16;
  const TriangleSoup s = roof(n, 1.2);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const auto normals = face_normals(s.positions, s.triangles);
  const auto areas = face_areas(s.positions, s.triangles);
  const auto centroids = face_centroids(s.positions, s.triangles);
  const GuidancePatches patches = guidance_patches(s.triangles, a);
  std::vector<Vec3> guidance;
  std::vector<int> chosen;
  GuidanceWorkspace workspace;
  patch_guidance_normals(normals, areas, s.triangles, a, patches, guidance, workspace, 0, &chosen);
  // Side of a face: which plane its centroid lies on (the fold is at x = n/2 in the unfolded grid).
  auto side = [&](int f) { return centroids[static_cast<std::size_t>(f)].z() > 1e-12; };
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const int k = chosen[i];
    const bool side_i = side(static_cast<int>(i));
    CHECK(side(k) == side_i);
    for (const int* f = a.face_ring.begin(static_cast<std::size_t>(k)); f != a.face_ring.end(static_cast<std::size_t>(k)); ++f)
      CHECK(side(*f) == side_i);
    CHECK((guidance[i] - normals[i]).norm() < 1e-6);  // the patch means are kept in single precision
  }
}

TEST_CASE("guidance equals a brute-force evaluation of Eq. 7-11 and Algorithm 2", "[filter]") {
  // A noisy cube plus irregular pieces: a fin on an edge (non-manifold), a
  // zero-area face, a face with a repeated corner, an exact duplicate face, a
  // vertex of valence 3, a separate grid with a boundary, and a patch with an
  // interior edge that touches none of its face's corners.
  TriangleSoup s = test::cube(6);
  test::jitter(s, 0.02, 5);
  const int base = static_cast<int>(s.positions.size());
  const TriangleSoup sheet = test::grid(5, 0.2);
  for (const Vec3& p : sheet.positions) s.positions.push_back(p + Vec3(3.0, 0.0, 0.0));
  for (const Triangle& t : sheet.triangles) s.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const Triangle first = s.triangles[0];
  s.positions.push_back(Vec3(0.3, -0.4, 0.2));
  const int apex = static_cast<int>(s.positions.size()) - 1;
  s.triangles.push_back({first[0], first[1], apex});  // fin: edge (first[0], first[1]) now has three faces
  s.positions.push_back(0.5 * (s.positions[static_cast<std::size_t>(first[0])] + s.positions[static_cast<std::size_t>(first[2])]));
  s.triangles.push_back({first[0], first[2], static_cast<int>(s.positions.size()) - 1});  // zero area
  s.triangles.push_back({s.triangles[40][0], s.triangles[40][0], s.triangles[40][1]});   // repeated corner
  s.triangles.push_back(s.triangles[60]);                                                // duplicate
  s.positions.push_back(Vec3(3.1, 0.1, 0.3));  // valence 3: a spike over one sheet triangle
  const Triangle under = s.triangles[s.triangles.size() - 1 - 4 - 30];
  const int spike = static_cast<int>(s.positions.size()) - 1;
  s.triangles.push_back({under[0], under[1], spike});
  s.triangles.push_back({under[1], under[2], spike});
  s.triangles.push_back({under[2], under[0], spike});
  // Face (a, b, c) and a fold (x, y, a), (y, x, b): edge xy lies inside P_(a,b,c) without touching its corners.
  const int v0 = static_cast<int>(s.positions.size());
  for (const Vec3& p : {Vec3(6, 0, 0), Vec3(7, 0, 0), Vec3(6.5, -1, 0), Vec3(6.4, 0.5, 0.6), Vec3(6.6, 0.5, -0.5)})
    s.positions.push_back(p);
  s.triangles.push_back({v0, v0 + 1, v0 + 2});
  s.triangles.push_back({v0 + 3, v0 + 4, v0});
  s.triangles.push_back({v0 + 4, v0 + 3, v0 + 1});

  // The repeated corner takes the listed path; the fold (and the spike's
  // valence-3 vertex) the spoke sums and the edges with no corner end.
  check_guidance_by_brute_force(s, 1, 101, 2);
  check_large_patch_path(s);  // fins, zero area, repeated corners, duplicates: the same by the corners' lists
}

TEST_CASE("guidance of patches around a vertex of many faces: Phi from the corners' lists is the pairwise one", "[filter]") {
  // 600 faces around each apex: beyond the default large_patch (256), so
  // the default run takes the corners' lists and must match brute force.
  check_guidance_by_brute_force(double_cone(600), 0, 1);
  check_large_patch_path(double_cone(600));
  check_large_patch_path(double_cone(40));  // apexes of 40 faces (kept per vertex) beside ring vertices of 4
}

TEST_CASE("guidance: a repeated-corner face that doubles an edge of a patch with a fold", "[filter]") {
  // g = (0, 1, 1) matches both its sides (0, 1) and (1, 0) with f = (0, 1, 2),
  // so the adjacency holds two interior edges between g and f; with the fold
  // (3, 4, 0), (4, 3, 1) the corner spokes of f count as many edges as its
  // patch holds, yet miss the fold's edge 34.
  TriangleSoup s;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 1, 0.1), Vec3(0.3, -0.6, 0.5), Vec3(0.7, -0.6, -0.4)};
  s.triangles = {{0, 1, 1}, {0, 1, 2}, {3, 4, 0}, {4, 3, 1}};
  check_guidance_by_brute_force(s, 1, 0);
}

TEST_CASE("guidance: a repeated-corner face that doubles an edge keeps its neighbour's edge list", "[filter]") {
  // Without a fold: g = (0, 1, 1) is paired with f = (0, 1, 2) across both of
  // its sides that join 0 and 1, so the spokes of f's corners hold two edges
  // with the same ends, and the spoke sums would count one of them twice.
  TriangleSoup s;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.4, 1, 0.1)};
  s.triangles = {{0, 1, 1}, {0, 1, 2}};
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  REQUIRE(a.interior_edges.size() == 2);
  const GuidancePatches patches = guidance_patches(s.triangles, a);
  CHECK(patches.listed[0] == GuidancePatches::kListed);  // a repeated corner
  CHECK(patches.listed[1] == GuidancePatches::kListed);  // the doubled edge
  check_guidance_by_brute_force(s, 2, 0);
}

TEST_CASE("the thread count changes neither the result nor the reported sums", "[filter]") {
  // 19,200 faces: several groups of the ordered sums (4096 items each).
  TriangleSoup one = test::cube(40);
  test::jitter(one, 0.01, 21);
  TriangleSoup two = one;
  const test::FixedThreads fixed_threads;
  GuidedFilterParams params;
  params.normal_iterations = 6;
  params.stop_when_residual_white = true;  // its correlations are reported after every iteration
  params.vertex_update = VertexUpdate::FlipSafe;
  params.threads = 1;
  const FilterReport a = guided_filter(one.positions, one.triangles, params);
  params.threads = 2;
  const FilterReport b = guided_filter(two.positions, two.triangles, params);
  REQUIRE(b.threads == 2);
  // Every sum runs in an order fixed by the mesh alone, so the results are identical, not just close.
  CHECK(max_displacement(one.positions, two.positions) == 0.0);
  CHECK(a.normal_change_deg == b.normal_change_deg);
  CHECK(a.residual_correlation == b.residual_correlation);
  CHECK(a.residual_value_correlation == b.residual_value_correlation);
  CHECK(a.mean_centroid_distance == b.mean_centroid_distance);
  CHECK(a.vertex_moves_shortened == b.vertex_moves_shortened);
}

TEST_CASE("a prepared setup serves several runs with the one-shot results, and checks its input", "[filter]") {
  TriangleSoup noisy = test::cube(10);
  test::jitter(noisy, 0.02, 8);
  noisy.triangles.push_back({noisy.triangles[7][0], noisy.triangles[7][0], noisy.triangles[7][1]});  // repeated corner
  GuidedFilterParams params;
  params.normal_iterations = 6;
  params.vertex_update = VertexUpdate::FlipSafe;
  params.threads = 1;
  const GuidedFilterSetup setup = prepare_guided_filter(noisy.positions, noisy.triangles, params);
  CHECK(setup.seconds() > 0.0);
  for (double sigma_r : {0.2, 0.5, 0.2}) {  // the same setup three times, once more for the first sigma_r
    params.sigma_r = sigma_r;
    std::vector<Vec3> fresh = noisy.positions, prepared = noisy.positions;
    const FilterReport one_shot = guided_filter(fresh, noisy.triangles, params);
    std::vector<double> observed_changes;
    const FilterReport reused = guided_filter(prepared, noisy.triangles, params, setup, {},
                                              [&](const IterationState&) { observed_changes.push_back(0.0); });
    INFO("sigma_r " << sigma_r);
    CHECK(prepared == fresh);  // bit for bit
    CHECK(reused.normal_change_deg == one_shot.normal_change_deg);
    CHECK(reused.mean_centroid_distance == one_shot.mean_centroid_distance);
    CHECK(reused.radius == one_shot.radius);
    CHECK(reused.mean_neighborhood_size == one_shot.mean_neighborhood_size);
    CHECK(reused.vertex_moves_shortened == one_shot.vertex_moves_shortened);
    CHECK(observed_changes.size() == 6);
    CHECK(reused.neighborhood_seconds == 0.0);  // built once, before
  }
  // Another mesh, or parameters the setup depends on: refused, with the reason.
  std::vector<Vec3> moved = noisy.positions;
  moved[3].x() += 1e-9;
  CHECK_THROWS_WITH(guided_filter(moved, noisy.triangles, params, setup), Catch::Matchers::Contains("not the one"));
  GuidedFilterParams wider = params;
  wider.radius_scale = 3.0;
  std::vector<Vec3> same = noisy.positions;
  CHECK_THROWS_WITH(guided_filter(same, noisy.triangles, wider, setup), Catch::Matchers::Contains("radius"));
  GuidedFilterParams unguided = params;
  unguided.guidance = Guidance::None;
  CHECK_THROWS_WITH(guided_filter(same, noisy.triangles, unguided, setup), Catch::Matchers::Contains("guidance"));
  CHECK_THROWS_WITH(guided_filter(same, noisy.triangles, params, GuidedFilterSetup()), Catch::Matchers::Contains("empty"));
  CHECK(same == noisy.positions);  // nothing ran
}

TEST_CASE("observers see the caller's face and vertex numbering", "[filter]") {
  // A noise-free cube: each filtered normal must be its own face's normal. The
  // filter runs renumbered inside; a numbering leak would hand faces normals
  // from other sides of the cube (90 degrees off).
  TriangleSoup cube = test::cube(6);
  const std::vector<Vec3> input_normals = face_normals(cube.positions, cube.triangles);
  GuidedFilterParams params;
  params.sigma_r = 0.2;
  params.normal_iterations = 3;
  std::vector<Vec3> last_observed;
  guided_filter(cube.positions, cube.triangles, params, {}, [&](const IterationState& state) {
    REQUIRE(state.filtered_normals->size() == input_normals.size());
    for (std::size_t f = 0; f < input_normals.size(); ++f)
      REQUIRE(((*state.filtered_normals)[f] - input_normals[f]).norm() < 1e-6);
    REQUIRE(state.triangles == &cube.triangles);
    last_observed = *state.positions;
  });
  CHECK(last_observed == cube.positions);
}

TEST_CASE("the joint bilateral filter equals Eq. 4 evaluated directly", "[filter]") {
  // 242 faces: not a multiple of the 16 faces whose exponents are batched.
  TriangleSoup s = test::grid(11, 0.1);
  for (Vec3& p : s.positions) p.z() = 0.05 * std::sin(13.0 * p.x()) * std::cos(7.0 * p.y());
  test::jitter(s, 0.02, 17);
  const std::vector<Vec3> n = face_normals(s.positions, s.triangles);
  const std::vector<double> area = face_areas(s.positions, s.triangles);
  const std::vector<Vec3> c = face_centroids(s.positions, s.triangles);
  const std::size_t faces = s.triangles.size();
  // sigma_s: the mean distance between centroids of faces sharing an edge.
  double distance_sum = 0.0;
  int pairs = 0;
  for (std::size_t f = 0; f < faces; ++f)
    for (std::size_t g = f + 1; g < faces; ++g) {
      int shared = 0;
      for (int u : s.triangles[f])
        for (int v : s.triangles[g]) shared += u == v;
      if (shared == 2) {
        distance_sum += (c[f] - c[g]).norm();
        ++pairs;
      }
    }
  const double sigma_s = distance_sum / pairs, sigma_r = 0.35;
  // Eq. 4 with g = n (guidance "self") over the faces sharing a vertex (Eq. 5).
  std::vector<Vec3> expected(faces);
  for (std::size_t i = 0; i < faces; ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t j = 0; j < faces; ++j) {
      if (!share_a_vertex(s, i, j)) continue;
      sum += area[j] * std::exp(-(c[i] - c[j]).squaredNorm() / (2 * sigma_s * sigma_s)) *
             std::exp(-(n[i] - n[j]).squaredNorm() / (2 * sigma_r * sigma_r)) * n[j];
    }
    expected[i] = sum.normalized();
  }
  for (int threads : {1, 2}) {
    GuidedFilterParams params;
    params.normal_iterations = 1;
    params.vertex_iterations = 0;
    params.neighborhood = Neighborhood::Topological;
    params.guidance = Guidance::Self;
    params.threads = threads;
    std::vector<Vec3> filtered;
    std::vector<Vec3> positions = s.positions;
    guided_filter(positions, s.triangles, params, {}, [&](const IterationState& state) { filtered = *state.filtered_normals; });
    REQUIRE(filtered.size() == faces);
    double worst = 0.0;
    for (std::size_t i = 0; i < faces; ++i) worst = std::max(worst, (filtered[i] - expected[i]).norm());
    INFO(threads << " threads");
    // The filter sums Eq. 4 in single precision (guided_filter.cpp): unit
    // vectors within about 1e-7 of the double sums.
    CHECK(worst < 1e-6);
    CHECK(expected[7] != n[7]);  // the filter did something
  }
}

TEST_CASE("vertex update: k steps at once equal k single steps (odd and even k)", "[filter]") {
  TriangleSoup s = test::cube(5);
  test::jitter(s, 0.05, 8);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  std::vector<Vec3> targets = face_normals(s.positions, s.triangles);
  for (Vec3& n : targets) n = (n + Vec3(0.1, -0.2, 0.05)).normalized();  // pull somewhere definite
  for (int steps : {1, 2, 3}) {
    std::vector<Vec3> at_once = s.positions, one_by_one = s.positions;
    update_vertices(at_once, s.triangles, a, targets, {steps, false, 0});
    for (int k = 0; k < steps; ++k) update_vertices(one_by_one, s.triangles, a, targets, {1, false, 0});
    // The sweeps after the first run in single precision on the moves from
    // the update's start (vertex_update.cpp), so the two agree to about
    // 1e-7 of the move, not bit for bit; a wrong buffer or step count is off
    // by the size of a step.
    double moved = 0.0, apart = 0.0;
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
      moved = std::max(moved, (one_by_one[v] - s.positions[v]).norm());
      apart = std::max(apart, (at_once[v] - one_by_one[v]).norm());
    }
    INFO(steps << " steps");
    CHECK(moved > 1e-3);
    CHECK(apart < 1e-6 * moved);
    if (steps > 1) {
      std::vector<Vec3> fewer = s.positions;
      update_vertices(fewer, s.triangles, a, targets, {steps - 1, false, 0});
      double step = 0.0;
      for (std::size_t v = 0; v < s.positions.size(); ++v) step = std::max(step, (fewer[v] - at_once[v]).norm());
      CHECK(step > 1e3 * apart);  // one step fewer is far further off than the round-off
    }
  }
}

TEST_CASE("boundaries, holes, several components and zero-area faces stay finite", "[filter]") {
  TriangleSoup s = test::grid(10, 0.1);
  test::jitter(s, 0.01, 2);
  // Collapse one triangle to a point (zero area) and add a second, separate component.
  s.positions[s.triangles[40][1]] = s.positions[s.triangles[40][0]];
  s.positions[s.triangles[40][2]] = s.positions[s.triangles[40][0]];
  const std::size_t offset = s.positions.size();
  const TriangleSoup other = test::cube(3);
  for (const Vec3& p : other.positions) s.positions.push_back(p + Vec3(5, 0, 0));
  for (const Triangle& t : other.triangles) s.triangles.push_back({t[0] + int(offset), t[1] + int(offset), t[2] + int(offset)});
  for (Neighborhood neighborhood : {Neighborhood::Geometric, Neighborhood::Topological}) {
    TriangleSoup work = s;
    GuidedFilterParams params;
    params.neighborhood = neighborhood;
    const FilterReport report = guided_filter(work.positions, work.triangles, params);
    CHECK(all_finite(work.positions));
    CHECK(report.normal_iterations_run == 20);
  }
}

TEST_CASE("kernel widths whose square underflows give finite results, not NaN", "[filter]") {
  TriangleSoup s = test::cube(6);
  test::jitter(s, 0.01, 31);
  GuidedFilterParams params;
  params.normal_iterations = 2;
  params.guidance = Guidance::None;  // no range kernel: sigma_r must not matter at all
  TriangleSoup wide = s, tiny = s;
  guided_filter(wide.positions, wide.triangles, params);
  params.sigma_r = 1e-160;
  guided_filter(tiny.positions, tiny.triangles, params);
  CHECK(tiny.positions == wide.positions);
  for (Guidance guidance : {Guidance::Patch, Guidance::Self}) {
    TriangleSoup work = s;
    params.guidance = guidance;
    guided_filter(work.positions, work.triangles, params);
    CHECK(all_finite(work.positions));
    CHECK(max_displacement(work.positions, s.positions) < 0.1);
  }
  params.sigma_r = 0.35;
  params.sigma_s_scale = 1e-160;
  TriangleSoup work = s;
  guided_filter(work.positions, work.triangles, params);
  CHECK(all_finite(work.positions));
}

TEST_CASE("fix_boundary keeps boundary vertices in place", "[filter]") {
  TriangleSoup s = test::grid(8, 0.1);
  test::jitter(s, 0.01, 8);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  std::size_t negative_zeros = 0;  // they stay negative zeros
  for (std::size_t v = 0; v < s.positions.size(); ++v)
    if (a.boundary_vertex[v] && v % 2 == 0) {
      s.positions[v].z() = -0.0;
      ++negative_zeros;
    }
  REQUIRE(negative_zeros > 4);
  const std::vector<Vec3> before = s.positions;
  GuidedFilterParams params;
  params.fix_boundary = true;
  guided_filter(s.positions, s.triangles, params);
  for (std::size_t v = 0; v < before.size(); ++v)
    if (a.boundary_vertex[v]) {
      CHECK(s.positions[v] == before[v]);
      CHECK(std::signbit(s.positions[v].z()) == std::signbit(before[v].z()));
    }
}

TEST_CASE("the report states the parameters actually used", "[filter]") {
  TriangleSoup s = test::grid(6, 1.0);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const double unit = mean_adjacent_centroid_distance(face_centroids(s.positions, s.triangles), a);
  GuidedFilterParams params;
  params.normal_iterations = 3;
  params.radius_scale = 1.5;
  params.sigma_s_scale = 0.5;
  const FilterReport report = guided_filter(s.positions, s.triangles, params);
  CHECK(report.mean_centroid_distance == Approx(unit));
  CHECK(report.radius == Approx(1.5 * unit));
  CHECK(report.sigma_s_first == Approx(0.5 * unit));
  CHECK(report.iterations.size() == 3);
  CHECK(report.faces == s.triangles.size());
}

TEST_CASE("invalid parameters and meshes give clear errors", "[filter]") {
  TriangleSoup s = test::grid(3);
  auto fails_with = [&](GuidedFilterParams p, const std::string& text) {
    try {
      guided_filter(s.positions, s.triangles, p);
      FAIL("no error for " << text);
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find(text) != std::string::npos);
    }
  };
  GuidedFilterParams p;
  p.normal_iterations = -1;
  fails_with(p, "normal_iterations");
  p = {};
  p.vertex_iterations = -2;
  fails_with(p, "vertex_iterations");
  p = {};
  p.sigma_r = 0.0;
  fails_with(p, "sigma_r");
  p = {};
  p.sigma_s_scale = -1.0;
  fails_with(p, "sigma_s");
  p = {};
  p.radius_scale = std::nan("");
  fails_with(p, "radius");

  std::vector<Vec3> no_positions;
  CHECK_THROWS_WITH(guided_filter(no_positions, {}), Catch::Contains("no faces"));
  TriangleSoup lonely;
  lonely.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}};
  lonely.triangles = {{0, 1, 2}, {3, 4, 5}};
  CHECK_THROWS_WITH(guided_filter(lonely.positions, lonely.triangles), Catch::Contains("no edge-adjacent faces"));
  TriangleSoup nan_mesh = test::grid(2);
  nan_mesh.positions[3].x() = std::nan("");
  CHECK_THROWS_WITH(guided_filter(nan_mesh.positions, nan_mesh.triangles), Catch::Contains("vertex 3"));
  CHECK_THROWS(parse_guidance("pach"));
  CHECK(parse_neighborhood("topological") == Neighborhood::Topological);
}

TEST_CASE("fidelity: the reference implementation's deltas on the shared meshes", "[filter][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  // Mean face-normal angle (face i against face i) of the authors' implementation at its
  // defaults, from ../shared/data/README.md (three decimals). Ours must be within 0.005 degrees.
  const struct { const char* model; double reference; } cases[] = {
      {"Fandisk0.3", 2.933}, {"Block0.4", 4.095}, {"Twelve0.5Impulsive", 3.841}, {"Bunny0.2", 6.664}};
  for (const auto& c : cases) {
    const auto folder = test::shared_data() / "meshes" / c.model;
    TriangleSoup noisy = read_mesh_file(folder / "Noisy.obj").soup;
    const TriangleSoup original = read_mesh_file(folder / "Original.obj").soup;
    guided_filter(noisy.positions, noisy.triangles);
    const double delta = mean_angle(noisy, original);
    INFO(c.model << ": delta " << delta << " (reference " << c.reference << ")");
    CHECK(std::abs(delta - c.reference) < 0.005);
  }
}

TEST_CASE("the README's C++ example denoises a mesh file", "[filter]") {
  test::TempDir dir;
  TriangleSoup noisy = test::cube(6);
  test::jitter(noisy, 0.01, 31);
  write_mesh(noisy, dir / "noisy.obj");
  const std::string example = std::string(GMNF_BINARY_DIR) + "/examples/gmnf_denoise_example";
  std::string output;
  REQUIRE(test::run_command(example + " " + (dir / "noisy.obj").string() + " " + (dir / "out.ply").string(),
                            &output) == 0);
  CHECK(output.find("radius") != std::string::npos);
  const TriangleSoup denoised = read_mesh_file(dir / "out.ply").soup;
  CHECK(denoised.triangles.size() == noisy.triangles.size());
  // Measured 0.3362 deg (from 5.646); 1 % for round-off, as in "the guided filter lowers the normal error".
  CHECK(mean_angle(denoised, test::cube(6)) == Approx(0.3362).epsilon(0.01));
  // Bad input: one line naming the file, non-zero exit.
  CHECK(test::run_command(example + " " + (dir / "missing.obj").string() + " " + (dir / "x.ply").string(),
                          &output) == 1);
  CHECK(output.find("missing.obj: no such file") != std::string::npos);
}

namespace {

/// A noisy open sheet: a wavy grid folded into a crease, with one triangle
/// collapsed to a point (zero area in the first iteration, and its three
/// edge neighbours with it).
TriangleSoup noisy_sheet() {
  TriangleSoup s = test::grid(16, 1.0 / 16);
  for (Vec3& p : s.positions) p.z() = 0.05 * std::sin(9.0 * p.y()) + 0.4 * std::max(0.0, p.x() - 0.5);
  test::jitter(s, 0.006, 41);
  const Triangle collapsed = s.triangles[200];
  s.positions[static_cast<std::size_t>(collapsed[1])] = s.positions[static_cast<std::size_t>(collapsed[0])];
  s.positions[static_cast<std::size_t>(collapsed[2])] = s.positions[static_cast<std::size_t>(collapsed[0])];
  return s;
}

test::reference::Params reference_params(const GuidedFilterParams& p) {
  test::reference::Params r;
  r.normal_iterations = p.normal_iterations;
  r.vertex_iterations = p.vertex_iterations;
  r.sigma_r = p.sigma_r;
  r.sigma_s_scale = p.sigma_s_scale;
  r.radius_scale = p.radius_scale;
  r.neighbours = p.neighborhood == Neighborhood::Geometric ? test::reference::Neighbours::Geometric
                                                           : test::reference::Neighbours::Topological;
  r.range = p.guidance == Guidance::Patch  ? test::reference::RangeInput::Patch
            : p.guidance == Guidance::Self ? test::reference::RangeInput::Self
                                           : test::reference::RangeInput::None;
  r.fix_boundary = p.fix_boundary;
  return r;
}

}  // namespace

TEST_CASE("guided_filter equals a brute-force reference of Algorithm 1 to 1e-7", "[filter]") {
  // Three generated meshes (closed with sharp edges, CAD-like, open with a
  // crease and zero-area faces), both neighbourhoods, all three range inputs,
  // fix_boundary on and off where there is a boundary. Each mesh takes other
  // non-default widths, so that swapping two of them shows.
  TriangleSoup cube = test::cube(8);  // 768 faces
  test::jitter(cube, 0.012, 3);
  TriangleSoup fandisk = make_shape(Shape::Fandisk, 1200);
  test::jitter(fandisk, 0.2 * mean_edge_length(fandisk.positions, fandisk.triangles), 4);
  const TriangleSoup sheet = noisy_sheet();  // 512 faces
  struct Case {
    const char* name;
    const TriangleSoup* mesh;
    GuidedFilterParams params;
    bool has_boundary;
  };
  auto params = [](int k, int v, double sigma_r, double sigma_s, double radius) {
    GuidedFilterParams p;
    p.normal_iterations = k;
    p.vertex_iterations = v;
    p.sigma_r = sigma_r;
    p.sigma_s_scale = sigma_s;
    p.radius_scale = radius;
    p.limit_boundary_drift = false;  // the paper's Algorithm 1 lets the boundary move freely
    return p;
  };
  const Case cases[] = {{"cube", &cube, params(3, 5, 0.3, 1.3, 1.8), false},
                        {"fandisk", &fandisk, params(2, 10, 0.45, 0.8, 2.5), false},
                        {"sheet", &sheet, params(4, 3, 0.25, 1.6, 2.2), true}};
  for (const Case& c : cases)
    for (Neighborhood neighborhood : {Neighborhood::Geometric, Neighborhood::Topological})
      for (Guidance guidance : {Guidance::Patch, Guidance::Self, Guidance::None})
        for (bool fix_boundary : {false, true}) {
          if (fix_boundary && !c.has_boundary) continue;
          GuidedFilterParams p = c.params;
          p.neighborhood = neighborhood;
          p.guidance = guidance;
          p.fix_boundary = fix_boundary;
          std::vector<Vec3> positions = c.mesh->positions;
          guided_filter(positions, c.mesh->triangles, p);
          const std::vector<Vec3> expected = test::reference::guided_filter(*c.mesh, reference_params(p));
          INFO(c.name << ", " << to_string(neighborhood) << ", " << to_string(guidance)
                      << (fix_boundary ? ", boundary fixed" : ""));
          // Meshes of unit size; the bilateral sums and the vertex update's
          // sweeps run in single precision (about 1e-9 here, 1e-13 in double).
          CHECK(max_displacement(positions, expected) < 1e-7);
          CHECK(max_displacement(expected, c.mesh->positions) > 1e-3);  // the filter did move the mesh
        }
}

TEST_CASE("vertex update: one step of Eq. 6 on a four-triangle fan equals the hand-derived positions", "[filter]") {
  // Apex p0 = (0, 0, h) over the corners (+-1, 0, 0), (0, +-1, 0); every face
  // asks for the same unit normal n. Eq. 6 moves v by n (n . (mean_j c_j - v)).
  // Apex: the mean centroid of its four faces is p0 / 3 (the corners sum to 0),
  //   p0' = p0 - (2/3) n (n . p0).
  // Corner p1 = (1, 0, 0), faces (0, 1, 2) and (0, 4, 1): mean centroid
  //   (p0 + p1) / 3 (p2 + p4 = 0), so p1' = p1 + n (n . (p0 - 2 p1)) / 3;
  // likewise for the other corners (the neighbours' sum is 0 each time).
  const double h = 0.7;
  TriangleSoup fan;
  fan.positions = {Vec3(0, 0, h), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0)};
  fan.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  const MeshAdjacency a = mesh_adjacency(fan.triangles, fan.positions.size());
  for (const Vec3& n : {Vec3(0, 0, 1), Vec3(0.3, -0.4, std::sqrt(0.75)).normalized()}) {
    const std::vector<Vec3> targets(4, n);
    std::vector<Vec3> expected(5);
    const Vec3& p0 = fan.positions[0];
    expected[0] = p0 - (2.0 / 3.0) * n * n.dot(p0);
    for (std::size_t v = 1; v < 5; ++v) expected[v] = fan.positions[v] + n * n.dot(p0 - 2.0 * fan.positions[v]) / 3.0;
    if (n.z() == 1.0) {  // the upright case in plain numbers: the apex drops to h/3, the corners rise to h/3
      CHECK((expected[0] - Vec3(0, 0, h / 3)).norm() < 1e-15);
      CHECK((expected[1] - Vec3(1, 0, h / 3)).norm() < 1e-15);
    }
    for (bool fix_boundary : {false, true}) {
      std::vector<Vec3> moved = fan.positions;
      update_vertices(moved, fan.triangles, a, targets, {1, fix_boundary, 0});
      INFO("n = " << n.transpose() << (fix_boundary ? ", boundary fixed" : ""));
      // Vertex 0 is interior (all its edges have two faces), the corners are on the boundary.
      CHECK(!a.boundary_vertex[0]);
      // The move is computed in double and kept in single precision
      // (vertex_update.cpp): within about 1e-7 of its length.
      CHECK((moved[0] - expected[0]).norm() < 1e-6 * (expected[0] - p0).norm());
      for (std::size_t v = 1; v < 5; ++v) {
        CHECK(a.boundary_vertex[v]);
        if (fix_boundary) {
          CHECK(moved[v] == fan.positions[v]);
        } else {
          CHECK((moved[v] - expected[v]).norm() < 1e-6 * (expected[v] - fan.positions[v]).norm());
          if (n.z() == 1.0) CHECK((moved[v] - fan.positions[v]).norm() > 0.2);  // h / 3
        }
      }
    }
  }
}

TEST_CASE("vertex update: one step of Eq. 6 with a different normal per face equals the formula", "[filter]") {
  // Two triangles (0, 1, 2), (0, 2, 3) of a square folded along 0-2, target
  // normals n_a and n_b. Vertex 0 and 2 see both faces, 1 only a, 3 only b:
  //   v' = v + 1/|F_v| sum_j n_j (n_j . (c_j - v)),  c_j the centroid of face j.
  TriangleSoup s;
  s.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0.2), Vec3(1, 1, 0), Vec3(0, 1, -0.3)};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Vec3 na = Vec3(0.1, -0.2, 1).normalized(), nb = Vec3(-0.3, 0.1, 1).normalized();
  const Vec3 ca = (s.positions[0] + s.positions[1] + s.positions[2]) / 3.0;
  const Vec3 cb = (s.positions[0] + s.positions[2] + s.positions[3]) / 3.0;
  auto pull = [](const Vec3& n, const Vec3& c, const Vec3& v) { return Vec3(n * n.dot(c - v)); };
  const std::vector<Vec3> expected = {
      s.positions[0] + 0.5 * (pull(na, ca, s.positions[0]) + pull(nb, cb, s.positions[0])),
      s.positions[1] + pull(na, ca, s.positions[1]),
      s.positions[2] + 0.5 * (pull(na, ca, s.positions[2]) + pull(nb, cb, s.positions[2])),
      s.positions[3] + pull(nb, cb, s.positions[3])};
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  std::vector<Vec3> moved = s.positions;
  update_vertices(moved, s.triangles, a, {na, nb}, {1, false, 0});
  for (std::size_t v = 0; v < 4; ++v) {
    INFO("vertex " << v);
    // The move in single precision (vertex_update.cpp): within about 1e-7 of its length.
    CHECK((moved[v] - expected[v]).norm() < 1e-6 * (expected[v] - s.positions[v]).norm());
    CHECK((moved[v] - s.positions[v]).norm() > 1e-3);
  }
}

TEST_CASE("global scheme: the filtered normals solve the system of global_normals.hpp (dense check)", "[filter]") {
  // 200 faces: small enough for a dense solve of ((1 - lambda) M^T M + lambda I) X = lambda N.
  TriangleSoup s = test::grid(10, 0.1);
  for (Vec3& p : s.positions) p.z() = 0.05 * std::sin(13.0 * p.x()) * std::cos(7.0 * p.y());
  test::jitter(s, 0.02, 23);
  const std::vector<Vec3> n = face_normals(s.positions, s.triangles);
  const std::vector<double> area = face_areas(s.positions, s.triangles);
  const std::vector<Vec3> c = face_centroids(s.positions, s.triangles);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::size_t faces = s.triangles.size();
  const double sigma_s = mean_adjacent_centroid_distance(c, a), sigma_r = 0.35;
  for (Guidance guidance : {Guidance::Self, Guidance::Patch}) {
    // g: the current normals, or the patch guidance (itself checked against a brute force above).
    std::vector<Vec3> g = n;
    if (guidance == Guidance::Patch) {
      GuidanceWorkspace workspace;
      patch_guidance_normals(n, area, s.triangles, a, guidance_patches(s.triangles, a), g, workspace);
    }
    for (double lambda : {0.01, 0.3}) {
      // W over the faces sharing a vertex with f_i, f_i included (Eq. 5); M = I - D^-1 W.
      Eigen::MatrixXd w = Eigen::MatrixXd::Zero(faces, faces);
      for (std::size_t i = 0; i < faces; ++i)
        for (std::size_t j = 0; j < faces; ++j)
          if (share_a_vertex(s, i, j))
            w(i, j) = area[j] * std::exp(-(c[i] - c[j]).squaredNorm() / (2 * sigma_s * sigma_s)) *
                      std::exp(-(g[i] - g[j]).squaredNorm() / (2 * sigma_r * sigma_r));
      const Eigen::VectorXd d = w.rowwise().sum();
      const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(faces, faces) - d.cwiseInverse().asDiagonal() * w;
      const Eigen::MatrixXd system =
          (1 - lambda) * m.transpose() * m + lambda * Eigen::MatrixXd::Identity(faces, faces);
      Eigen::MatrixXd rhs(faces, 3);
      for (std::size_t i = 0; i < faces; ++i) rhs.row(i) = lambda * n[i].transpose();
      const Eigen::MatrixXd x = system.ldlt().solve(rhs);
      for (GlobalSolver solver : {GlobalSolver::ConjugateGradient, GlobalSolver::Cholesky})
        for (int threads : {1, 2}) {
          GuidedFilterParams params;
          params.scheme = Scheme::Global;
          params.smoothness = lambda;
          params.solver = solver;
          params.normal_iterations = 1;
          params.vertex_iterations = 0;
          params.neighborhood = Neighborhood::Topological;
          params.guidance = guidance;
          params.threads = threads;
          std::vector<Vec3> filtered, positions = s.positions;
          const FilterReport report = guided_filter(positions, s.triangles, params, {},
                                                    [&](const IterationState& st) { filtered = *st.filtered_normals; });
          REQUIRE(filtered.size() == faces);
          double worst = 0.0, moved = 0.0;
          for (std::size_t i = 0; i < faces; ++i) {
            const Vec3 expected = x.row(i).transpose().normalized();
            worst = std::max(worst, (filtered[i] - expected).norm());
            moved = std::max(moved, (expected - n[i]).norm());
          }
          INFO(to_string(guidance) << ", lambda " << lambda << ", " << to_string(solver) << ", " << threads
                                   << " threads, " << report.solver_iterations << " CG iterations");
          // CG stops at a relative residual of 1e-6 (GlobalNormalParams::tolerance).
          // The patch guidance's means are kept in single precision and summed
          // in the filter's face order, so g agrees with the one above to about 1e-7.
          const double tolerance = solver == GlobalSolver::Cholesky ? (guidance == Guidance::Patch ? 1e-6 : 1e-10) : 1e-5;
          CHECK(worst < tolerance);
          CHECK(moved > 0.05);  // the solve did something
          CHECK(report.solver_residual < (solver == GlobalSolver::Cholesky ? 1e-12 : 1e-6));
        }
    }
  }
}

TEST_CASE("global scheme: --scheme global runs 1 iteration by default and validates smoothness", "[filter]") {
  CHECK(default_normal_iterations(Scheme::Global) == 1);
  CHECK(default_normal_iterations(Scheme::Local) == GuidedFilterParams{}.normal_iterations);
  CHECK(parse_scheme("global") == Scheme::Global);
  CHECK_THROWS_WITH(parse_scheme("globl"), Catch::Contains("scheme"));
  TriangleSoup s = test::cube(4);
  test::jitter(s, 0.02, 5);
  GuidedFilterParams params;
  params.scheme = Scheme::Global;
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    params.smoothness = bad;
    std::vector<Vec3> positions = s.positions;
    CHECK_THROWS_WITH(guided_filter(positions, s.triangles, params), Catch::Contains("smoothness"));
    CHECK(positions == s.positions);
  }
  params.smoothness = 1.0;  // lambda = 1: X = N, the vertices do not move beyond Eq. 6 on the current normals
  params.normal_iterations = 1;
  std::vector<Vec3> positions = s.positions;
  const FilterReport report = guided_filter(positions, s.triangles, params);
  CHECK(report.solver_iterations == 0);  // the warm start N is the solution
  CHECK(all_finite(positions));
}

/// A flat grid whose target normals lean up to 80 degrees in random directions:
/// the paper's vertex update folds faces there.
struct FoldingCase {
  TriangleSoup mesh = test::grid(8);
  std::vector<Vec3> targets;
  FoldingCase() {
    test::jitter(mesh, 0.05, 3);
    for (Vec3& p : mesh.positions) p.z() = 0.0;
    std::mt19937_64 random(11);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), tilt(0.0, 80.0 * M_PI / 180.0);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      const double a = angle(random), t = tilt(random);
      targets.emplace_back(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
    }
  }
};

TEST_CASE("flip-safe vertex update: no face folds where the paper update folds some", "[filter]") {
  const FoldingCase c;
  const TriangleSoup& s = c.mesh;
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::vector<Vec3> before = face_normals(s.positions, s.triangles);
  std::vector<Vec3> paper = s.positions;
  update_vertices(paper, s.triangles, a, c.targets, {10, false, 0, VertexUpdate::Paper});
  const std::size_t paper_folded = count_folded_faces(paper, s.triangles, before, c.targets);
  INFO("the paper update folded " << paper_folded << " faces");
  REQUIRE(paper_folded > 0);
  for (int threads : {1, 2}) {
    std::vector<Vec3> safe = s.positions;
    const VertexUpdateReport r =
        update_vertices(safe, s.triangles, a, c.targets, {10, false, threads, VertexUpdate::FlipSafe});
    CHECK(count_folded_faces(safe, s.triangles, before, c.targets) == 0);
    CHECK(r.moves_shortened > 0);
    // The guarantee, checked directly: every face (all of them agree with their
    // targets here) keeps n . n0 > 0 and agrees with its target.
    const std::vector<Vec3> after = face_normals(safe, s.triangles);
    for (std::size_t f = 0; f < after.size(); ++f) {
      INFO("face " << f);
      CHECK(after[f].dot(before[f]) > 0.0);
      if (before[f].dot(c.targets[f]) >= 0.0) CHECK(after[f].dot(c.targets[f]) >= 0.0);
    }
    CHECK(max_displacement(safe, s.positions) > 0.1);  // it did move
    if (threads == 2) {
      std::vector<Vec3> one = s.positions;
      update_vertices(one, s.triangles, a, c.targets, {10, false, 1, VertexUpdate::FlipSafe});
      CHECK(one == safe);
    }
  }
  // Where nothing would fold, flip-safe is the paper update.
  TriangleSoup cube = test::cube(5);
  test::jitter(cube, 0.01, 8);
  const MeshAdjacency ca = mesh_adjacency(cube.triangles, cube.positions.size());
  const std::vector<Vec3> targets = face_normals(test::cube(5).positions, cube.triangles);
  std::vector<Vec3> p1 = cube.positions, p2 = cube.positions;
  update_vertices(p1, cube.triangles, ca, targets, {10, false, 0, VertexUpdate::Paper});
  const VertexUpdateReport r = update_vertices(p2, cube.triangles, ca, targets, {10, false, 0, VertexUpdate::FlipSafe});
  CHECK(r.moves_shortened == 0);
  CHECK(p1 == p2);
  CHECK(parse_vertex_update("flip-safe") == VertexUpdate::FlipSafe);
  CHECK_THROWS_WITH(parse_vertex_update("safe"), Catch::Contains("vertex_update"));
}


TEST_CASE("no-turnover vertex update: no face turns over, and it moves where flip-safe holds", "[filter]") {
  const FoldingCase c;
  const TriangleSoup& s = c.mesh;
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::vector<Vec3> before = face_normals(s.positions, s.triangles);
  std::vector<Vec3> safe = s.positions;
  update_vertices(safe, s.triangles, a, c.targets, {10, false, 0, VertexUpdate::FlipSafe});
  for (int threads : {1, 2}) {
    std::vector<Vec3> loose = s.positions;
    const VertexUpdateReport r =
        update_vertices(loose, s.triangles, a, c.targets, {10, false, threads, VertexUpdate::NoTurnover});
    CHECK(r.moves_shortened > 0);
    // Its guarantee: every face (all agree with their targets here) keeps n . n0 > 0.
    const std::vector<Vec3> after = face_normals(loose, s.triangles);
    for (std::size_t f = 0; f < after.size(); ++f) {
      INFO("face " << f);
      CHECK(after[f].dot(before[f]) > 0.0);
    }
    // It holds fewer moves back than flip-safe, which also keeps faces within 60 degrees of their targets.
    double loose_moved = 0.0, safe_moved = 0.0;
    for (std::size_t v = 0; v < loose.size(); ++v) {
      loose_moved += (loose[v] - s.positions[v]).norm();
      safe_moved += (safe[v] - s.positions[v]).norm();
    }
    CHECK(loose_moved > safe_moved);
    if (threads == 2) {
      std::vector<Vec3> one = s.positions;
      update_vertices(one, s.triangles, a, c.targets, {10, false, 1, VertexUpdate::NoTurnover});
      CHECK(one == loose);
    }
  }
  CHECK(parse_vertex_update("no-turnover") == VertexUpdate::NoTurnover);
  CHECK(to_string(VertexUpdate::NoTurnover) == "no-turnover");
}

TEST_CASE("no-turnover vertex update: a bumpy sphere of thin faces denoises better than with flip-safe",
          "[filter]") {
  // A latitude-longitude sphere with bumps (240 thin faces meet at each
  // pole, every face is twice as long as wide) and noise of 0.1 mean edge
  // lengths: the thin faces the noise tilted start far from their filtered
  // normals, flip-safe holds every move that would turn one further away,
  // and their corners keep their noise. Measured when this test was
  // written: 4.257 degrees and 63 faces against the truth with flip-safe,
  // 4.069 and 55 with no-turnover (the paper's update 4.633 and 248).
  const int rings = 60, segments = 240;
  auto radius = [](double theta, double phi) {
    return 1.0 + 0.08 * std::sin(5 * theta) * std::cos(4 * phi) + 0.05 * std::cos(7 * phi) * std::sin(3 * theta);
  };
  TriangleSoup sphere;
  sphere.positions.push_back(Vec3(0, 0, radius(0, 0)));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = M_PI * i / rings, phi = 2.0 * M_PI * j / segments, r = radius(theta, phi);
      sphere.positions.push_back(
          r * Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  sphere.positions.push_back(Vec3(0, 0, -radius(M_PI, 0)));
  const int south = static_cast<int>(sphere.positions.size()) - 1;
  auto at = [&](int ring, int j) { return 1 + (ring - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) sphere.triangles.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      sphere.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      sphere.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) sphere.triangles.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
  TriangleSoup noisy = sphere;
  NoiseParams noise;
  noise.level = 0.1;
  noise.seed = 1;
  add_noise(noisy, noise);
  GuidedFilterParams params;
  params.sigma_r = 0.5;
  double delta[2];
  std::size_t flipped[2];
  int k = 0;
  for (VertexUpdate mode : {VertexUpdate::FlipSafe, VertexUpdate::NoTurnover}) {
    TriangleSoup result = noisy;
    params.vertex_update = mode;
    guided_filter(result.positions, result.triangles, params);
    delta[k] = mean_angle(result, sphere);
    flipped[k] = flipped_faces(result, sphere);
    ++k;
  }
  INFO("flip-safe " << delta[0] << " degrees, " << flipped[0] << " flipped; no-turnover " << delta[1] << ", "
                    << flipped[1] << " (input " << mean_angle(noisy, sphere) << ", " << flipped_faces(noisy, sphere)
                    << ")");
  CHECK(delta[1] < delta[0]);
  CHECK(flipped[1] <= flipped[0]);
}

TEST_CASE("flip-safe vertex update: faces of zero area at the start end folded nowhere", "[filter]") {
  // Rows 5 and 6 of the folding grid on one line (y = 5, z = 0): the 16
  // faces between them have zero area, so any move of their corners gives
  // them a normal, and the moves that turn one against its target fail at
  // every fraction of the move (cancelled at once, not halved 10 times).
  FoldingCase c;
  TriangleSoup& s = c.mesh;
  for (int i = 0; i <= 8; ++i) {
    s.positions[static_cast<std::size_t>(5 * 9 + i)].y() = 5.0;
    s.positions[static_cast<std::size_t>(6 * 9 + i)] = Vec3(s.positions[static_cast<std::size_t>(6 * 9 + i)].x(), 5.0, 0.0);
  }
  const std::vector<double> areas = face_areas(s.positions, s.triangles);
  REQUIRE(std::count(areas.begin(), areas.end(), 0.0) == 16);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::vector<Vec3> before = face_normals(s.positions, s.triangles);
  std::vector<Vec3> paper = s.positions;
  update_vertices(paper, s.triangles, a, c.targets, {10, false, 0, VertexUpdate::Paper});
  REQUIRE(count_folded_faces(paper, s.triangles, before, c.targets) > 0);
  const test::FixedThreads fixed_threads;
  std::vector<Vec3> one = s.positions, two = s.positions;
  const VertexUpdateReport r1 = update_vertices(one, s.triangles, a, c.targets, {10, false, 1, VertexUpdate::FlipSafe});
  const VertexUpdateReport r2 = update_vertices(two, s.triangles, a, c.targets, {10, false, 2, VertexUpdate::FlipSafe});
  // A zero-area face that ends with a normal counts as folded when it is against its target.
  CHECK(count_folded_faces(one, s.triangles, before, c.targets) == 0);
  CHECK(r1.moves_shortened > 0);
  CHECK(one == two);  // the same whatever the thread count
  CHECK(r1.moves_shortened == r2.moves_shortened);
  CHECK(max_displacement(one, s.positions) > 0.1);  // it did move
  // no-turnover keeps the zero-area rule, and no other face turns over.
  std::vector<Vec3> loose = s.positions;
  update_vertices(loose, s.triangles, a, c.targets, {10, false, 1, VertexUpdate::NoTurnover});
  const std::vector<Vec3> after = face_normals(loose, s.triangles);
  for (std::size_t f = 0; f < after.size(); ++f) {
    INFO("face " << f << (areas[f] == 0.0 ? " (zero area before)" : ""));
    if (areas[f] == 0.0) CHECK(after[f].dot(c.targets[f]) >= 0.0);
    else CHECK(after[f].dot(before[f]) > 0.0);
  }
  CHECK(max_displacement(loose, s.positions) > 0.1);
}
TEST_CASE("flip-safe vertex update: faces the noise turned over do not hold their corners back", "[filter]") {
  // A flat grid with noise along z, and one vertex pushed across its
  // neighbour in the plane: the faces around it are turned over (against
  // their target +z and against their edge neighbours). No update along the
  // targets can turn them back (it moves vertices along z only), but the
  // rest of their corners' noise can go, as in the paper's update. Before,
  // every move that turned such a face further from +z was backtracked, so
  // their corners kept their noise.
  TriangleSoup s = test::grid(8);
  std::mt19937_64 random(5);
  std::normal_distribution<double> gauss(0.0, 0.1);
  for (Vec3& p : s.positions) p.z() = gauss(random);
  s.positions[4 * 9 + 4].x() += 1.5;
  const std::vector<Vec3> before = face_normals(s.positions, s.triangles);
  const std::vector<Vec3> targets(s.triangles.size(), Vec3(0, 0, 1));
  std::vector<char> turned(s.triangles.size(), 0);
  for (std::size_t f = 0; f < before.size(); ++f) turned[f] = before[f].z() < 0.0;
  REQUIRE(std::count(turned.begin(), turned.end(), 1) >= 2);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  std::vector<Vec3> paper = s.positions, safe = s.positions;
  update_vertices(paper, s.triangles, a, targets, {10, false, 0, VertexUpdate::Paper});
  update_vertices(safe, s.triangles, a, targets, {10, false, 0, VertexUpdate::FlipSafe});
  CHECK(count_folded_faces(safe, s.triangles, before, targets) == 0);
  // Every corner of a turned-over face ends as flat as the paper's update leaves it, or nearly.
  const std::vector<Vec3> after = face_normals(safe, s.triangles);
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    if (!turned[f]) {
      CHECK(after[f].dot(before[f]) > 0.0);  // the others keep the guarantee
      continue;
    }
    for (int v : s.triangles[f]) {
      INFO("face " << f << ", corner " << v << ": z " << s.positions[v].z() << " -> " << safe[v].z()
                   << " (paper: " << paper[v].z() << ")");
      CHECK(std::abs(safe[v].z() - paper[v].z()) <= 0.25 * std::abs(s.positions[v].z() - paper[v].z()) + 1e-9);
    }
  }
}

TEST_CASE("flip-safe vertex update: a face turned over within the surface is unfolded", "[filter]") {
  // A flat grid with one interior vertex pushed across its neighbour in the
  // plane: the faces between them are turned over, and with every target +z
  // Eq. 6 moves vertices along z only, so the paper's update leaves them so.
  // The flip-safe update moves their corners towards their one-ring within
  // the plane; after a few updates no face is against +z, and none of the
  // others ever was.
  TriangleSoup s = test::grid(8);
  const std::size_t pushed = 4 * 9 + 4;
  s.positions[pushed].x() += 1.5;
  const std::vector<Vec3> targets(s.triangles.size(), Vec3(0, 0, 1));
  auto against = [&](const std::vector<Vec3>& positions) {
    std::size_t n = 0;
    for (const Vec3& normal : face_normals(positions, s.triangles)) n += normal.z() <= 0.0;
    return n;
  };
  REQUIRE(against(s.positions) >= 2);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  std::vector<Vec3> paper = s.positions;
  for (int update = 0; update < 5; ++update)
    update_vertices(paper, s.triangles, a, targets, {10, false, 0, VertexUpdate::Paper});
  CHECK(against(paper) == against(s.positions));
  for (int threads : {1, 2}) {
    std::vector<Vec3> safe = s.positions;
    for (int update = 0; update < 5; ++update) {
      const std::vector<Vec3> before = face_normals(safe, s.triangles);
      update_vertices(safe, s.triangles, a, targets, {10, false, threads, VertexUpdate::FlipSafe});
      CHECK(count_folded_faces(safe, s.triangles, before, targets) == 0);
    }
    INFO(threads << " threads: the pushed vertex at " << safe[pushed].transpose());
    CHECK(against(safe) == 0);
    for (const Vec3& p : safe) CHECK(p.z() == Approx(0.0).margin(1e-12));  // moved within the plane only
    for (std::size_t v = 0; v < safe.size(); ++v)
      if (a.boundary_vertex[v]) CHECK(safe[v] == s.positions[v]);  // the boundary is not pulled in
  }
}

TEST_CASE("the filter reports the faces its vertex update folded", "[filter]") {
  TriangleSoup s = test::cube(6);
  test::jitter(s, 0.06, 41);
  GuidedFilterParams params;
  params.normal_iterations = 5;
  for (VertexUpdate mode : {VertexUpdate::Paper, VertexUpdate::FlipSafe, VertexUpdate::NoTurnover}) {
    params.vertex_update = mode;
    std::size_t counted = 0;
    std::vector<Vec3> previous = s.positions;
    std::vector<Vec3> positions = s.positions;
    const FilterReport report = guided_filter(positions, s.triangles, params, {}, [&](const IterationState& st) {
      counted +=
          count_folded_faces(*st.positions, s.triangles, face_normals(previous, s.triangles), *st.filtered_normals);
      previous = *st.positions;
    });
    INFO(to_string(mode));
    CHECK(report.faces_folded_by_update == counted);
    if (mode == VertexUpdate::FlipSafe) CHECK(report.faces_folded_by_update == 0);
  }
}

namespace {
struct SharedCase {
  const char* model;
  double reference;  // delta (degrees) of the reference implementation
  std::size_t noisy_flipped;
};
const SharedCase kGlobalCases[] = {
    {"Fandisk0.3", 5.054, 4}, {"Block0.4", 6.950, 6}, {"Twelve0.5Impulsive", 7.143, 7}, {"Bunny0.2", 5.363, 33}};
const SharedCase kLocalCases[] = {
    {"Fandisk0.3", 2.933, 4}, {"Block0.4", 4.095, 6}, {"Twelve0.5Impulsive", 3.841, 7}, {"Bunny0.2", 6.664, 33}};
}  // namespace

TEST_CASE("fidelity: the reference's global scheme on the shared meshes", "[filter][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  // The reference implementation's guided filter, Denoise Type Global, at its defaults
  // (1 iteration, smoothness 0.01), from ../shared/data/README.md; ours within 0.05 degrees.
  for (const SharedCase& c : kGlobalCases) {
    const auto folder = test::shared_data() / "meshes" / c.model;
    TriangleSoup noisy = read_mesh_file(folder / "Noisy.obj").soup;
    const TriangleSoup original = read_mesh_file(folder / "Original.obj").soup;
    GuidedFilterParams params;
    params.scheme = Scheme::Global;
    params.normal_iterations = default_normal_iterations(Scheme::Global);
    const FilterReport report = guided_filter(noisy.positions, noisy.triangles, params);
    const double delta = mean_angle(noisy, original);
    INFO(c.model << ": delta " << delta << " (reference " << c.reference << "), " << report.solver_iterations
                 << " CG iterations");
    CHECK(std::abs(delta - c.reference) < 0.05);
  }
}

TEST_CASE("flip-safe and no-turnover updates on the shared meshes: no more flipped faces than the input, delta within 2%",
          "[filter][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  for (const SharedCase& c : kLocalCases) {
    const auto folder = test::shared_data() / "meshes" / c.model;
    const TriangleSoup input = read_mesh_file(folder / "Noisy.obj").soup;
    const TriangleSoup original = read_mesh_file(folder / "Original.obj").soup;
    REQUIRE(flipped_faces(input, original) == c.noisy_flipped);
    for (VertexUpdate mode : {VertexUpdate::FlipSafe, VertexUpdate::NoTurnover}) {
      TriangleSoup noisy = input;
      GuidedFilterParams params;
      params.vertex_update = mode;
      const FilterReport report = guided_filter(noisy.positions, noisy.triangles, params);
      const double delta = mean_angle(noisy, original);
      const std::size_t flipped = flipped_faces(noisy, original);
      INFO(c.model << ", " << to_string(mode) << ": delta " << delta << " (paper update " << c.reference
                   << "), flipped " << flipped << " (noisy " << c.noisy_flipped << ")");
      CHECK(delta <= 1.02 * c.reference);
      CHECK(flipped <= c.noisy_flipped);
      if (mode == VertexUpdate::FlipSafe) CHECK(report.faces_folded_by_update == 0);
    }
  }
}

TEST_CASE("stop_change_deg: the convergence measure, and stopping on it", "[filter]") {
  TriangleSoup noisy = test::cube(10);
  test::jitter(noisy, 0.01, 5);
  GuidedFilterParams params;
  params.normal_iterations = 30;
  // The measure, recomputed from the observer's filtered normals: the
  // area-weighted mean angle to the previous iteration's (the input's face
  // normals first), areas of the mesh the iteration started from.
  std::vector<double> expected;
  {
    TriangleSoup run = noisy;
    std::vector<Vec3> before = face_normals(run.positions, run.triangles);
    std::vector<double> areas = face_areas(run.positions, run.triangles);
    guided_filter(run.positions, run.triangles, params, {}, [&](const IterationState& s) {
      double sum = 0, area = 0;
      for (std::size_t f = 0; f < before.size(); ++f) {
        const double cosine = std::clamp(before[f].dot((*s.filtered_normals)[f]), -1.0, 1.0);
        sum += areas[f] * std::acos(cosine) * 180.0 / 3.14159265358979323846;
        area += areas[f];
      }
      expected.push_back(sum / area);
      before = *s.filtered_normals;
      areas = face_areas(*s.positions, *s.triangles);
    });
  }
  TriangleSoup full = noisy;
  const FilterReport all = guided_filter(full.positions, full.triangles, params);
  REQUIRE(all.normal_change_deg.size() == 30);
  CHECK_FALSE(all.converged);
  for (std::size_t i = 0; i < expected.size(); ++i) CHECK(all.normal_change_deg[i] == Approx(expected[i]).epsilon(1e-6));
  CHECK(all.normal_change_deg.front() > 10 * all.normal_change_deg.back());  // it does converge

  // Stopping at a tolerance between two iterations' changes: the first
  // iteration whose change is below it is the last one run, and the result
  // equals running exactly that many iterations.
  const double tolerance = 0.5 * (all.normal_change_deg[7] + all.normal_change_deg[8]);
  int first_below = 0;
  while (!(all.normal_change_deg[static_cast<std::size_t>(first_below)] < tolerance)) ++first_below;
  TriangleSoup stopped = noisy;
  params.stop_change_deg = tolerance;
  const FilterReport early = guided_filter(stopped.positions, stopped.triangles, params);
  CHECK(early.converged);
  CHECK(early.normal_iterations_run == first_below + 1);
  TriangleSoup fixed = noisy;
  GuidedFilterParams exact;
  exact.normal_iterations = first_below + 1;
  guided_filter(fixed.positions, fixed.triangles, exact);
  CHECK(max_displacement(stopped.positions, fixed.positions) == 0.0);

  params.stop_change_deg = -1.0;
  CHECK_THROWS_WITH(guided_filter(stopped.positions, stopped.triangles, params),
                    Catch::Matchers::Contains("stop_change_deg"));
}

TEST_CASE("residual_correlation: 0 for no residual, +1 for a coherent shift, negative for a checkerboard",
          "[filter]") {
  const TriangleSoup grid = test::grid(12, 0.1);  // flat, normals along +z
  const MeshAdjacency adjacency = mesh_adjacency(grid.triangles, grid.positions.size());
  const CsrLists rings = vertex_neighbors(grid.triangles, adjacency);
  auto correlation = [&](const std::vector<Vec3>& input, const std::vector<Vec3>& current) {
    return residual_correlation(input, current, grid.triangles, adjacency.vertex_faces, rings);
  };
  CHECK(correlation(grid.positions, grid.positions).by_sign == 0.0);
  CHECK(correlation(grid.positions, grid.positions).by_value == 0.0);
  // Every vertex lowered: every residual has the same sign (shape removed, not noise).
  std::vector<Vec3> lowered = grid.positions;
  for (Vec3& p : lowered) p.z() -= 0.01;
  CHECK(correlation(grid.positions, lowered).by_sign == 1.0);
  CHECK(correlation(grid.positions, lowered).by_value == Approx(1.0));
  // Independent random residuals: about 0 (12 x 12 vertices, a few hundred edges).
  std::vector<Vec3> noisy = grid.positions;
  std::mt19937 random(7);
  std::normal_distribution<double> gauss(0.0, 0.01);
  for (Vec3& p : noisy) p.z() += gauss(random);
  const ResidualCorrelation white = correlation(noisy, grid.positions);
  CHECK(std::abs(white.by_sign) < 0.15);
  CHECK(std::abs(white.by_value) < 0.15);
  // Alternating rows: most edges join opposite signs.
  std::vector<Vec3> rows = grid.positions;
  for (Vec3& p : rows) p.z() += (static_cast<int>(std::lround(p.y() / 0.1)) % 2 ? 0.01 : -0.01);
  CHECK(correlation(rows, grid.positions).by_sign < -0.3);
  CHECK(correlation(rows, grid.positions).by_value < -0.3);
  CHECK_THROWS(residual_correlation(rows, std::vector<Vec3>(3), grid.triangles, adjacency.vertex_faces, rings));
}

TEST_CASE("residual_correlation: a half-removed spike is negative by value though positive by sign", "[filter]") {
  // Impulsive noise half smoothed: the spike vertex is pulled down, its clean
  // one-ring pulled up a little and the ring beyond less. Most edges join
  // residuals of one sign (the rings), the large ones opposite signs.
  const TriangleSoup grid = test::grid(12, 0.1);
  const MeshAdjacency adjacency = mesh_adjacency(grid.triangles, grid.positions.size());
  const CsrLists rings = vertex_neighbors(grid.triangles, adjacency);
  std::vector<Vec3> input = grid.positions, current = grid.positions;
  std::vector<int> ring_of(grid.positions.size(), -1);
  for (std::size_t spike : {26u, 31u, 86u, 91u}) {  // interior vertices, rings apart
    ring_of[spike] = 0;
    for (const int* w = rings.begin(spike); w != rings.end(spike); ++w)
      if (ring_of[static_cast<std::size_t>(*w)] < 0) ring_of[static_cast<std::size_t>(*w)] = 1;
  }
  for (std::size_t v = 0; v < ring_of.size(); ++v)
    if (ring_of[v] == 1)
      for (const int* w = rings.begin(v); w != rings.end(v); ++w)
        if (ring_of[static_cast<std::size_t>(*w)] < 0) ring_of[static_cast<std::size_t>(*w)] = 2;
  for (std::size_t v = 0; v < ring_of.size(); ++v) {
    if (ring_of[v] == 0) input[v].z() += 0.05, current[v].z() += 0.01;
    if (ring_of[v] == 1) current[v].z() += 0.005;
    if (ring_of[v] == 2) current[v].z() += 0.001;
  }
  const ResidualCorrelation c = residual_correlation(input, current, grid.triangles, adjacency.vertex_faces, rings);
  CHECK(c.by_sign > 0.1);
  CHECK(c.by_value < -0.3);
}

TEST_CASE("auto: the evidence agrees with the adjacency's definitions (boundary, one-ring, edges)", "[filter]") {
  // An open, jittered grid with a hole and a folded-over triangle, and a closed shape.
  TriangleSoup open = test::grid(12);
  test::jitter(open, 0.02, 5);
  open.triangles.erase(open.triangles.begin() + 60, open.triangles.begin() + 64);
  const Triangle fold = open.triangles[10];
  open.triangles.push_back({fold[0], fold[2], fold[1]});  // a third face on two edges of `fold`
  TriangleSoup closed = make_shape(Shape::Fandisk, 3000);
  test::jitter(closed, 0.1 * mean_edge_length(closed.positions, closed.triangles), 3);
  for (const TriangleSoup* mesh : {&open, &closed}) {
    const AutoParameters chosen = choose_parameters(mesh->positions, mesh->triangles);
    // The same quantities from mesh_adjacency, vertex_neighbors, vertex_normals and mean_edge_length.
    const MeshAdjacency adjacency = mesh_adjacency(mesh->triangles, mesh->positions.size());
    const CsrLists rings = vertex_neighbors(mesh->triangles, adjacency);
    const std::vector<Vec3> normal = vertex_normals(mesh->positions, mesh->triangles);
    std::size_t used = 0, boundary = 0;
    std::vector<double> distances;
    for (std::size_t v = 0; v < mesh->positions.size(); ++v) {
      if (rings.count(v) == 0) continue;
      ++used;
      if (adjacency.boundary_vertex[v]) {
        ++boundary;
        continue;
      }
      Vec3 centroid = Vec3::Zero();
      for (const int* w = rings.begin(v); w != rings.end(v); ++w) centroid += mesh->positions[static_cast<std::size_t>(*w)];
      centroid /= static_cast<double>(rings.count(v));
      distances.push_back(std::abs(normal[v].dot(mesh->positions[v] - centroid)));
    }
    std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2),
                     distances.end());
    const double edge = mean_edge_length(mesh->positions, mesh->triangles);
    INFO((mesh == &open ? "open grid" : "closed fandisk"));
    CHECK(chosen.boundary_vertex_fraction == static_cast<double>(boundary) / static_cast<double>(used));
    CHECK(chosen.mean_edge_length == Approx(edge).epsilon(1e-12));
    CHECK(chosen.noise_estimate == Approx(1.4826 * distances[distances.size() / 2] / edge).epsilon(1e-12));
  }
  CHECK(choose_parameters(open.positions, open.triangles).boundary_vertex_fraction > 0.0);
  // Faces with a repeated corner are left out of the evidence.
  TriangleSoup with_degenerate = closed;
  with_degenerate.triangles.push_back({3, 3, 7});
  with_degenerate.triangles.push_back({5, 5, 5});
  const AutoParameters a = choose_parameters(closed.positions, closed.triangles);
  const AutoParameters b = choose_parameters(with_degenerate.positions, with_degenerate.triangles);
  CHECK(b.noise_estimate == a.noise_estimate);
  CHECK(b.mean_edge_length == a.mean_edge_length);
  CHECK(b.boundary_vertex_fraction == a.boundary_vertex_fraction);
}

namespace {
// Mean face-normal angle (degrees) of `mesh` against `truth`, face by face.
double delta_deg(const TriangleSoup& mesh, const TriangleSoup& truth) {
  const std::vector<Vec3> a = face_normals(mesh.positions, mesh.triangles);
  const std::vector<Vec3> b = face_normals(truth.positions, truth.triangles);
  double sum = 0;
  for (std::size_t f = 0; f < a.size(); ++f) sum += angle_between(a[f], b[f]);
  return sum / static_cast<double>(a.size()) * 180.0 / 3.14159265358979323846;
}

TriangleSoup noisy_copy(const TriangleSoup& truth, double level, std::uint64_t seed) {
  TriangleSoup noisy = truth;
  NoiseParams noise;
  noise.level = level;  // along the vertex normals
  noise.seed = seed;
  add_noise(noisy, noise);
  return noisy;
}

// Filters `noisy` with the parameters chosen by `method` (which never sees the truth).
TriangleSoup auto_filtered(const TriangleSoup& noisy, AutoMethod method, AutoParameters* chosen_out = nullptr) {
  AutoRules rules;
  rules.method = method;
  const AutoParameters chosen = choose_parameters(noisy.positions, noisy.triangles, {}, rules);
  TriangleSoup result = noisy;
  guided_filter(result.positions, result.triangles, chosen.params);
  if (chosen_out) *chosen_out = chosen;
  return result;
}
}  // namespace

TEST_CASE("auto (recorrupted): a wide kernel for a smooth sphere, the narrow one and the most iterations for CAD",
          "[filter]") {
  // A coarse sphere at low noise: the whiteness rule's narrow kernel facets
  // it (docs/auto_parameters.md: 6.0 degrees against 0.6), the probes must
  // find a wider one.
  const TriangleSoup sphere = make_shape(Shape::Icosphere, 1280);
  const TriangleSoup noisy_sphere = noisy_copy(sphere, 0.1, 3);
  AutoParameters chosen;
  const TriangleSoup by_probes = auto_filtered(noisy_sphere, AutoMethod::Recorrupted, &chosen);
  const TriangleSoup by_whiteness = auto_filtered(noisy_sphere, AutoMethod::Whiteness);
  CHECK(chosen.method == AutoMethod::Recorrupted);
  CHECK(chosen.params.sigma_r > AutoRules{}.sigma_r_candidates.front());
  CHECK_FALSE(chosen.count_by_whiteness);
  CHECK_FALSE(chosen.params.stop_when_residual_white);
  CHECK(chosen.params.vertex_update == VertexUpdate::NoTurnover);
  const double probed = delta_deg(by_probes, sphere), whitened = delta_deg(by_whiteness, sphere);
  INFO("sphere: probes " << probed << " deg, whiteness " << whitened << " deg, noisy " << delta_deg(noisy_sphere, sphere));
  CHECK(probed < 0.5 * whitened);
  CHECK(probed < 0.5 * delta_deg(noisy_sphere, sphere));

  // CAD shapes: the narrow kernel and the most iterations, no worse than the
  // whiteness rule, which was made for them. The block is the case of the
  // "narrowest kept" rule (docs/auto_parameters.md): its narrowest probe is
  // still falling at the cap, a wider one scores lower there, the widest
  // worse; choosing the lowest score gave 1.85 degrees against 1.47.
  std::vector<AutoParameters> cads;
  for (const Shape shape : {Shape::Block, Shape::Fandisk}) {
    const TriangleSoup truth = make_shape(shape, 6000);
    const TriangleSoup noisy = noisy_copy(truth, 0.3, 5);
    AutoParameters cad;
    const TriangleSoup result = auto_filtered(noisy, AutoMethod::Recorrupted, &cad);
    const double probed_cad = delta_deg(result, truth);
    const double whitened_cad = delta_deg(auto_filtered(noisy, AutoMethod::Whiteness), truth);
    INFO((shape == Shape::Block ? "block" : "fandisk") << ": probes " << probed_cad << " deg (sigma_r "
         << cad.params.sigma_r << "), whiteness " << whitened_cad << " deg");
    CHECK(cad.params.sigma_r == AutoRules{}.sigma_r_candidates.front());
    CHECK_FALSE(cad.count_by_whiteness);
    CHECK_FALSE(cad.params.stop_when_residual_white);
    CHECK(cad.params.normal_iterations == AutoRules{}.max_normal_iterations);
    CHECK(probed_cad < 1.02 * whitened_cad);
    cads.push_back(cad);
  }
  REQUIRE(cads.front().probes.size() >= 2);
  CHECK(cads.front().probes.front().still_falling);

  // The probes' records: ascending sigma_r, each stopped by the patience rule
  // or the cap, its best the lowest of its scores.
  for (const AutoParameters* a : {&chosen, &cads[0], &cads[1]}) {
    REQUIRE_FALSE(a->probes.empty());
    const AutoRules rules;
    // Tried: the narrowest, then ascending, or (narrowest still falling) the widest first.
    std::vector<double> order = rules.sigma_r_candidates;
    if (a->probes.front().still_falling) std::rotate(order.begin() + 1, order.end() - 1, order.end());
    for (std::size_t i = 0; i < a->probes.size(); ++i) {
      const RecorruptionProbe& probe = a->probes[i];
      CHECK(probe.sigma_r == order[i]);
      REQUIRE_FALSE(probe.scores.empty());
      CHECK(probe.best_score == *std::min_element(probe.scores.begin(), probe.scores.end()));
      CHECK(probe.scores[static_cast<std::size_t>(probe.best_iterations - 1)] == probe.best_score);
      const int ran = static_cast<int>(probe.scores.size());
      CHECK((ran == rules.max_probe_iterations || ran == probe.best_iterations + rules.probe_patience));
      CHECK(probe.still_falling == (probe.best_iterations == rules.max_probe_iterations));
      // Expectation 2 + error / s^2: two noises of s^2 each along the normal.
      CHECK(probe.best_score > 1.5);
      CHECK(probe.best_score < 3.0);
    }
    CHECK(a->choose_seconds > 0.0);
  }
  CHECK(chosen.probe_faces == sphere.triangles.size());  // below the sample's size: the whole mesh
}

TEST_CASE("auto (recorrupted): a cap at or below the probes' own, one candidate, no iterations", "[filter]") {
  const TriangleSoup block = make_shape(Shape::Block, 6000);
  const TriangleSoup noisy = noisy_copy(block, 0.3, 5);
  // A cap of 20 (below the probes' 30): the block still keeps the narrow kernel.
  AutoRules capped;
  capped.max_normal_iterations = 20;
  const AutoParameters c = choose_parameters(noisy.positions, noisy.triangles, {}, capped);
  CHECK(c.params.sigma_r == capped.sigma_r_candidates.front());
  CHECK(c.params.normal_iterations == 20);
  for (const RecorruptionProbe& probe : c.probes) CHECK(probe.scores.size() <= 20);
  // One candidate: its probe's count, no whiteness test.
  AutoRules one;
  one.sigma_r_candidates = {0.5};
  const AutoParameters o = choose_parameters(noisy.positions, noisy.triangles, {}, one);
  REQUIRE(o.probes.size() == 1);
  CHECK(o.params.sigma_r == 0.5);
  CHECK_FALSE(o.count_by_whiteness);
  CHECK_FALSE(o.params.stop_when_residual_white);
  CHECK(o.params.normal_iterations == (o.probes[0].still_falling ? one.max_normal_iterations : o.probes[0].best_iterations));
  // No iterations: nothing probed.
  AutoRules none;
  none.max_normal_iterations = 0;
  const AutoParameters z = choose_parameters(noisy.positions, noisy.triangles, {}, none);
  CHECK(z.params.normal_iterations == 0);
  CHECK(z.probes.empty());
  // The caller's convergence stop is kept for the run that follows.
  GuidedFilterParams converging;
  converging.stop_change_deg = 0.05;
  CHECK(choose_parameters(noisy.positions, noisy.triangles, converging, one).params.stop_change_deg == 0.05);
  AutoRules bad;
  bad.sigma_r_candidates = {0.5, 0.2};
  CHECK_THROWS_WITH(choose_parameters(noisy.positions, noisy.triangles, {}, bad), Catch::Matchers::Contains("ascending"));
  AutoRules impatient;
  impatient.probe_patience = 0;  // would end every probe at its first iteration
  CHECK_THROWS_WITH(choose_parameters(noisy.positions, noisy.triangles, {}, impatient),
                    Catch::Matchers::Contains("probe_patience"));
}

TEST_CASE("auto (recorrupted): a sampled probe chooses as the whole mesh does, scored away from the cut", "[filter]") {
  // Two meshes of 20,000 faces probed on 5,000 (two pieces of 2,500): a smooth
  // torus and a CAD block; the choice must be the whole mesh's.
  for (const Shape shape : {Shape::Torus, Shape::Block}) {
    const TriangleSoup noisy = noisy_copy(make_shape(shape, 20000), 0.1, 3);
    AutoRules whole, sampled;
    whole.probe_faces = 0;
    sampled.probe_faces = 5000;
    const AutoParameters w = choose_parameters(noisy.positions, noisy.triangles, {}, whole);
    const AutoParameters s = choose_parameters(noisy.positions, noisy.triangles, {}, sampled);
    INFO((shape == Shape::Torus ? "torus" : "block") << ": whole sigma_r " << w.params.sigma_r << " x "
         << w.params.normal_iterations << ", sampled " << s.params.sigma_r << " x " << s.params.normal_iterations);
    CHECK(w.probe_faces == noisy.triangles.size());
    CHECK(s.probe_faces == 5000);
    CHECK(s.probe_scored_vertices > 1000);
    CHECK(s.probe_scored_vertices < 2500);  // about 2,500 vertices in the sample, some near its cut
    CHECK(s.params.sigma_r == w.params.sigma_r);
    CHECK(s.count_by_whiteness == w.count_by_whiteness);
    CHECK(s.params.normal_iterations == w.params.normal_iterations);
  }
  // A budget below the smallest piece counts as one piece of 2,500 faces.
  const TriangleSoup noisy = noisy_copy(make_shape(Shape::Torus, 20000), 0.1, 3);
  AutoRules tiny;
  tiny.probe_faces = 10;
  CHECK(choose_parameters(noisy.positions, noisy.triangles, {}, tiny).probe_faces == 2500);
}

TEST_CASE("auto (recorrupted): the noise RMS follows the noise added, and the choice is the same for any thread count",
          "[filter]") {
  const TriangleSoup sphere = make_shape(Shape::Icosphere, 20000);
  for (double level : {0.1, 0.3}) {
    const TriangleSoup noisy = noisy_copy(sphere, level, 7);
    AutoRules rules;
    rules.method = AutoMethod::Whiteness;  // the evidence only
    const AutoParameters a = choose_parameters(noisy.positions, noisy.triangles, {}, rules);
    // add_noise's sigma is level x the truth's mean edge length; the RMS is in the noisy mesh's.
    const double sigma = level * mean_edge_length(sphere.positions, sphere.triangles);
    INFO("level " << level);
    CHECK(a.noise_rms * a.mean_edge_length == Approx(sigma).epsilon(0.1));
    CHECK(a.probes.empty());
  }
  const TriangleSoup noisy = noisy_copy(make_shape(Shape::Torus, 3000), 0.2, 9);
  const test::FixedThreads fixed_threads;
  GuidedFilterParams one, two;
  one.threads = 1;
  two.threads = 2;
  const AutoParameters a = choose_parameters(noisy.positions, noisy.triangles, one);
  const AutoParameters b = choose_parameters(noisy.positions, noisy.triangles, two);
  REQUIRE(a.probes.size() == b.probes.size());
  for (std::size_t i = 0; i < a.probes.size(); ++i) CHECK(a.probes[i].scores == b.probes[i].scores);
  CHECK(a.params.sigma_r == b.params.sigma_r);
  CHECK(a.params.normal_iterations == b.params.normal_iterations);
  // Another seed of the recorrupting noise, other scores.
  AutoRules other;
  other.seed = 2;
  CHECK(choose_parameters(noisy.positions, noisy.triangles, one, other).probes.front().scores != a.probes.front().scores);
}

TEST_CASE("auto (recorrupted): the recorrupting noise is not the noise add_noise draws with the same seed",
          "[filter]") {
  // Both draw one normal sample per vertex in vertex order along the vertex
  // normals. With one stream for both, an input made with the probes' seed
  // had y2 = y - z close to the clean mesh: the probes scored against the
  // truth (first score 1.65 against 2.4 with any other seed, on Fandisk0.3's
  // original at noise 0.1). The scores must not depend on that seed.
  const TriangleSoup truth = make_shape(Shape::Fandisk, 3000);
  const std::uint64_t probe_seed = AutoRules{}.seed;
  std::vector<double> first_scores;
  for (const std::uint64_t seed : {probe_seed, probe_seed + 1, probe_seed + 2}) {
    const TriangleSoup noisy = noisy_copy(truth, 0.1, seed);
    const AutoParameters a = choose_parameters(noisy.positions, noisy.triangles);
    REQUIRE_FALSE(a.probes.empty());
    first_scores.push_back(a.probes.front().scores.front());
  }
  INFO("first scores: seed " << probe_seed << " " << first_scores[0] << ", the next seeds " << first_scores[1] << " "
       << first_scores[2]);
  CHECK(first_scores[0] == Approx(first_scores[1]).epsilon(0.05));
  CHECK(first_scores[0] == Approx(first_scores[2]).epsilon(0.05));
}

TEST_CASE("auto: noise that spans several edges is recorrupted alike, a smooth clean surface is not", "[filter]") {
  // A flat grid (no curvature to correlate the residuals), heights white or
  // averaged with the neighbours' eight times (noise a few edges wide).
  TriangleSoup plane = test::grid(60, 1.0);
  const std::size_t n = plane.positions.size();
  std::vector<std::vector<int>> neighbours(n);
  for (const Triangle& t : plane.triangles)
    for (int a : t)
      for (int b : t)
        if (a != b) neighbours[static_cast<std::size_t>(a)].push_back(b);
  std::mt19937 random(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> height(n);
  for (double& h : height) h = normal(random);
  auto with_heights = [&](const std::vector<double>& z, double scale) {
    TriangleSoup m = plane;
    for (std::size_t v = 0; v < n; ++v) m.positions[v].z() = scale * z[v];
    return m;
  };
  auto averaged = [&](int passes) {
    std::vector<double> smooth = height;
    for (int pass = 0; pass < passes; ++pass) {
      std::vector<double> next(n);
      for (std::size_t v = 0; v < n; ++v) {
        double sum = 0.0;
        for (int u : neighbours[v]) sum += smooth[static_cast<std::size_t>(u)];
        next[v] = 0.5 * smooth[v] + 0.5 * sum / static_cast<double>(neighbours[v].size());
      }
      smooth.swap(next);
    }
    return smooth;
  };
  const TriangleSoup white = with_heights(height, 0.1), wide = with_heights(averaged(8), 0.3);
  const AutoRules rules;
  const AutoParameters a = choose_parameters(white.positions, white.triangles, {}, rules);
  const AutoParameters b = choose_parameters(wide.positions, wide.triangles, {}, rules);
  INFO("white " << a.residual_correlation << ", averaged " << b.residual_correlation);
  CHECK(a.residual_correlation < 0.0);
  REQUIRE(a.residual_profile.size() == 6);
  CHECK(a.residual_profile[1] > 0.0);  // white: negative between neighbours, positive two rings apart
  CHECK(a.recorruption_passes == 0);
  CHECK(a.reason.find("spanning") == std::string::npos);  // no test suspected correlated noise
  // Made to suspect it (the first test passed whatever the profile: every
  // correlation above -1, every far correlation below 10 x |the near one|),
  // the matching still keeps white recorrupting noise for white noise.
  AutoRules suspicious = rules;
  suspicious.correlated_residual = -1.0;
  suspicious.decorrelated_fraction = -10.0;
  const AutoParameters a2 = choose_parameters(white.positions, white.triangles, {}, suspicious);
  CHECK(a2.recorruption_passes == 0);
  CHECK(a2.reason.find("matched best") != std::string::npos);
  CHECK(b.residual_correlation > rules.correlated_residual);
  REQUIRE(b.residual_profile.size() == 6);
  CHECK(b.residual_profile[5] < rules.decorrelated_fraction * b.residual_profile[0]);
  CHECK(b.recorruption_passes >= 4);
  CHECK(b.reason.find("averaged with the neighbours") != std::string::npos);
  // Averaged noise recorrupted alike takes more iterations than white
  // recorrupting noise would have (which stops after one or two).
  AutoRules white_only = rules;
  white_only.correlated_residual = 2.0;   // never above,
  white_only.negative_correlation = 2.0;  // never below,
  white_only.below_white_correlation = 2.0;  // never that far below white noise's: z independent per vertex
  const AutoParameters c = choose_parameters(wide.positions, wide.triangles, {}, white_only);
  CHECK(c.recorruption_passes == 0);
  CHECK(b.params.normal_iterations > c.params.normal_iterations);
  // Noise averaged once correlates little between neighbours (below
  // correlated_residual), but its residual turns negative two rings apart:
  // recorrupted alike all the same, it takes more iterations than white
  // recorrupting noise gives it.
  const TriangleSoup once = with_heights(averaged(1), 0.2);
  const AutoParameters e = choose_parameters(once.positions, once.triangles, {}, rules);
  const AutoParameters f = choose_parameters(once.positions, once.triangles, {}, white_only);
  INFO("averaged once " << e.residual_correlation << ", two rings apart " << e.residual_profile.at(1));
  CHECK(e.residual_correlation < rules.correlated_residual);
  CHECK(e.residual_profile.at(1) < -rules.negative_correlation);
  CHECK(e.recorruption_passes >= 1);
  CHECK(e.reason.find("negative") != std::string::npos);
  CHECK(f.recorruption_passes == 0);
  CHECK(e.params.normal_iterations > f.params.normal_iterations);
  // Without the sign test, the comparison with white noise on the same mesh
  // finds it too: two rings apart its correlation is far below white's.
  AutoRules no_sign = rules;
  no_sign.negative_correlation = 2.0;
  const AutoParameters g = choose_parameters(once.positions, once.triangles, {}, no_sign);
  CHECK(g.recorruption_passes >= 1);
  CHECK(g.reason.find("below that of noise independent per vertex") != std::string::npos);
  // A smooth surface without noise correlates its residuals far beyond six
  // rings (curvature): taken for the shape, the recorruption stays white.
  const TriangleSoup sphere = make_shape(Shape::Icosphere, 5000);
  const AutoParameters d = choose_parameters(sphere.positions, sphere.triangles, {}, rules);
  CHECK(d.residual_correlation > 0.9);
  CHECK(d.recorruption_passes == 0);
  CHECK(d.reason.find("taken for the shape") != std::string::npos);
}

TEST_CASE("guided filter: an observer can end the run after an iteration", "[filter]") {
  TriangleSoup mesh = noisy_copy(make_shape(Shape::Fandisk, 2000), 0.3, 1);
  GuidedFilterParams params;
  params.normal_iterations = 10;
  int seen = 0;
  const FilterReport r = guided_filter(mesh.positions, mesh.triangles, params, {}, [&](const IterationState& state) {
    seen = state.iteration;
    REQUIRE(state.stop != nullptr);
    if (state.iteration == 3) *state.stop = true;
  });
  CHECK(seen == 3);
  CHECK(r.normal_iterations_run == 3);
  CHECK(r.stopped_by_observer);
  // The same positions as a run of 3 iterations.
  TriangleSoup three = noisy_copy(make_shape(Shape::Fandisk, 2000), 0.3, 1);
  params.normal_iterations = 3;
  const FilterReport r3 = guided_filter(three.positions, three.triangles, params);
  CHECK(three.positions == mesh.positions);
  CHECK_FALSE(r3.stopped_by_observer);
}

TEST_CASE("auto: choose_parameters measures the input and the filter stops when the residual is white",
          "[filter]") {
  TriangleSoup truth = make_shape(Shape::Fandisk, 4000);
  TriangleSoup noisy = truth;
  test::jitter(noisy, 0.3 * mean_edge_length(truth.positions, truth.triangles), 11);
  AutoRules whiteness;
  whiteness.method = AutoMethod::Whiteness;
  const AutoParameters chosen = choose_parameters(noisy.positions, noisy.triangles, {}, whiteness);
  CHECK(chosen.params.stop_when_residual_white);
  CHECK(chosen.params.normal_iterations == AutoRules{}.max_normal_iterations);
  CHECK(chosen.params.sigma_r == AutoRules{}.sigma_r);
  CHECK(chosen.boundary_vertex_fraction == 0.0);  // closed
  CHECK(chosen.noise_estimate > 0.0);
  CHECK_FALSE(chosen.reason.empty());
  // More noise, a larger estimate.
  TriangleSoup noisier = truth;
  test::jitter(noisier, 0.6 * mean_edge_length(truth.positions, truth.triangles), 11);
  CHECK(choose_parameters(noisier.positions, noisier.triangles).noise_estimate > 1.2 * chosen.noise_estimate);

  TriangleSoup result = noisy;
  const FilterReport r = guided_filter(result.positions, result.triangles, chosen.params);
  REQUIRE(r.residual_correlation.size() == static_cast<std::size_t>(r.normal_iterations_run));
  REQUIRE(r.residual_value_correlation.size() == r.residual_correlation.size());
  if (r.residual_white) {
    CHECK(r.normal_iterations_run < chosen.params.normal_iterations);
    CHECK(r.residual_correlation.back() >= chosen.params.residual_white_threshold);
    CHECK(r.residual_value_correlation.back() >= chosen.params.residual_white_value_threshold);
    for (std::size_t i = 0; i + 1 < r.residual_correlation.size(); ++i)
      CHECK((r.residual_correlation[i] < chosen.params.residual_white_threshold ||
             r.residual_value_correlation[i] < chosen.params.residual_white_value_threshold));
  }
  CHECK(r.residual_correlation.front() < 0.0);  // the first iteration removes part of the noise only
  // Better than the input against the truth (the chooser itself never saw it).
  auto delta = [&](const TriangleSoup& mesh) {
    const std::vector<Vec3> a = face_normals(mesh.positions, mesh.triangles);
    const std::vector<Vec3> b = face_normals(truth.positions, truth.triangles);
    double sum = 0;
    for (std::size_t f = 0; f < a.size(); ++f) sum += angle_between(a[f], b[f]);
    return sum / static_cast<double>(a.size());
  };
  CHECK(delta(result) < 0.5 * delta(noisy));

  CHECK_THROWS_WITH(choose_parameters({}, {}), Catch::Matchers::Contains("no faces"));
}

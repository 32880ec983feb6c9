#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <functional>
#include <numeric>
#include <queue>
#include <set>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/neighbors/point_index.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

#if __has_include("gmnf/filter/guided_filter.hpp")
#include "gmnf/filter/guided_filter.hpp"
#define GMNF_TEST_HAVE_FILTER 1
#endif

using namespace gmnf;

namespace {

/// Points on an n x n grid of the plane z = 0 with a small in-plane jitter
/// (exactly regular grids are co-circular everywhere).
PointCloud sampled_plane(int n, double spacing, unsigned seed = 1, Vec3 offset = Vec3::Zero()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2 * spacing, 0.2 * spacing);
  PointCloud cloud;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      cloud.points.push_back(offset + Vec3(i * spacing + jitter(rng), j * spacing + jitter(rng), 0.0));
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  return cloud;
}

/// Fibonacci points on the sphere of `radius` about the origin: nearly uniform spacing.
PointCloud sampled_sphere(int n, double radius) {
  PointCloud cloud;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    cloud.points.emplace_back(radius * r * std::cos(golden * i), radius * r * std::sin(golden * i), radius * z);
  }
  cloud.width = static_cast<std::uint32_t>(n);
  return cloud;
}

/// Consistent orientation, checked on the plain triangles: no directed edge is used twice.
bool consistently_oriented(const std::vector<Triangle>& triangles) {
  std::set<std::pair<int, int>> directed;
  for (const Triangle& t : triangles)
    for (int c = 0; c < 3; ++c)
      if (!directed.emplace(t[c], t[(c + 1) % 3]).second) return false;
  return true;
}

/// Every triangle of greedy projection is in the mesh or counted.
void check_accounting(const TriangulateReport& r) {
  CHECK(r.faces + r.faces_refused + r.faces_degenerate + r.faces_duplicate + r.faces_removed + r.faces_folded +
            r.hole_faces_replaced ==
        r.triangles + r.hole_faces);
  if (r.components_removed == 0 && r.folds_kept == 0)  // both change loops after the filling
    CHECK(r.boundary_loops_before == r.boundary_loops + r.holes_filled);
  CHECK(r.boundary_loops_before == r.holes_filled + r.holes_too_large + r.holes_refused);
  CHECK(r.points_after_voxel - r.points_duplicate - r.points_without_normal == r.points_used);
}

void check_source_indices(const TriangulateResult& result, const PointCloud& cloud, double tolerance = 0.0) {
  REQUIRE(result.source_indices.size() == result.mesh.n_vertices());
  for (std::size_t v = 0; v < result.source_indices.size(); ++v) {
    const std::size_t s = result.source_indices[v];
    REQUIRE(s < cloud.size());
    REQUIRE(cloud.points[s].allFinite());
    const Vec3 p = to_eigen(result.mesh.point(Mesh::VertexHandle(static_cast<int>(v))));
    REQUIRE((p - cloud.points[s]).norm() <= tolerance);
  }
}

}  // namespace

TEST_CASE("a sampled plane becomes one consistently oriented manifold sheet", "[triangulate]") {
  const PointCloud cloud = sampled_plane(30, 0.01);
  const TriangulateResult result = triangulate(cloud);
  const TriangulateReport& r = result.report;
  check_accounting(r);
  CHECK(r.points_in == 900);
  CHECK(r.points_finite == 900);
  CHECK(r.points_used == 900);
  CHECK(r.normals == "estimated");
  CHECK(r.orientation == "outward");  // no viewpoint in the cloud
  CHECK(r.faces_refused == 0);
  CHECK(r.orientation_conflicts == 0);
  CHECK(r.components == 1);
  CHECK(r.boundary_loops >= 1);
  // A disc with h holes: V - E + F = 1 - h, and h = boundary loops - 1.
  CHECK(r.euler_characteristic == 2 - static_cast<long>(r.boundary_loops));
  // A 30 x 30 grid has 2 * 29 * 29 = 1682 triangles; greedy projection should get most of them.
  CHECK(r.faces > 1500);
  const TriangleSoup soup = to_soup(result.mesh);
  CHECK(consistently_oriented(soup.triangles));
  // Propagation seeds the highest point's normal at +z; every face must follow.
  for (const Vec3& n : face_normals(soup.positions, soup.triangles)) REQUIRE(n.z() > 0.99);
  check_source_indices(result, cloud);
}

TEST_CASE("with a viewpoint, faces face the viewpoint", "[triangulate]") {
  PointCloud cloud = sampled_plane(20, 0.01, 7);
  cloud.has_viewpoint = true;
  cloud.viewpoint.origin = Vec3(0.1, 0.1, -2.0);
  const TriangulateResult result = triangulate(cloud);
  CHECK(result.report.orientation == "viewpoint");
  CHECK(result.report.faces_refused == 0);
  const TriangleSoup soup = to_soup(result.mesh);
  REQUIRE(!soup.triangles.empty());
  for (const Vec3& n : face_normals(soup.positions, soup.triangles)) REQUIRE(n.z() < -0.99);

  TriangulateParams propagate;
  propagate.orientation = NormalOrientation::Propagate;
  CHECK(triangulate(cloud, propagate).report.orientation == "propagated");
}

TEST_CASE("a densely sampled sphere becomes one outward oriented surface with at most five holes", "[triangulate]") {
  const PointCloud cloud = sampled_sphere(4000, 1.0);
  const TriangulateResult result = triangulate(cloud);
  const TriangulateReport& r = result.report;
  check_accounting(r);
  CHECK(r.orientation == "outward");
  CHECK(r.faces_refused == 0);
  CHECK(r.orientation_conflicts == 0);
  CHECK(r.components == 1);
  // Genus 0: V - E + F = 2 minus one per hole; closed when no boundary loop is left.
  CHECK(r.euler_characteristic == 2 - static_cast<long>(r.boundary_loops));
  INFO("boundary loops " << r.boundary_loops << " (" << r.boundary_loops_before << " before, " << r.holes_too_large
                          << " too large, " << r.holes_refused << " refused), faces " << r.faces << ", folded "
                          << r.faces_folded);
  CHECK(r.boundary_loops <= 5);
  const TriangleSoup soup = to_soup(result.mesh);
  CHECK(consistently_oriented(soup.triangles));
  const std::vector<Vec3> normals = face_normals(soup.positions, soup.triangles);
  const std::vector<Vec3> centroids = face_centroids(soup.positions, soup.triangles);
  // Outward as a whole: the enclosed signed volume (divergence theorem) is that
  // of the unit sphere, less the little an inscribed polyhedron misses.
  double volume = 0.0;
  for (const Triangle& t : soup.triangles)
    volume += soup.positions[t[0]].dot(soup.positions[t[1]].cross(soup.positions[t[2]])) / 6.0;
  const double sphere_volume = 4.0 / 3.0 * 3.14159265358979323846;
  // Greedy projection leaves a few folded slivers; on a closed, consistently
  // oriented surface they necessarily point inwards (measured: 21 of 7996).
  std::size_t inward = 0;
  for (std::size_t f = 0; f < normals.size(); ++f)
    if (normals[f].dot(centroids[f]) <= 0.0) ++inward;
  INFO("volume " << volume << ", inward faces " << inward);
  CHECK(volume > 0.97 * sphere_volume);
  CHECK(volume < sphere_volume);
  CHECK(inward * 100 <= normals.size());
}

TEST_CASE("one stray point far from the surface changes neither the search radius nor the mesh much", "[triangulate]") {
  const PointCloud clean = sampled_sphere(4000, 1.0);
  const TriangulateReport alone = triangulate(clean).report;
  // A stray point stretched the bounding box (a float origin at 5e7, where the
  // sphere collapsed) or the mean spacing (the search radius with it).
  for (const double far : {1e3, 1e6, 1e8, 1e12}) {
    INFO("stray point at " << far);
    PointCloud cloud = clean;
    cloud.points.emplace_back(far, far, far);
    cloud.width += 1;
    const TriangulateReport r = triangulate(cloud).report;
    INFO("faces " << r.faces << " (alone " << alone.faces << "), folded " << r.faces_folded << " ("
                  << alone.faces_folded << ")");
    CHECK(r.mean_spacing == Approx(alone.mean_spacing).epsilon(1e-3));
    CHECK(r.search_radius == Approx(alone.search_radius).epsilon(1e-3));
    CHECK(r.orientation == "outward");
    CHECK(r.components == 1);
    // The same triangles from greedy projection; at 1e6 the stray point's
    // normal (PCA of neighbours 1.7e6 away, in float) joins the orientation
    // graph and 194 more faces are removed as folded (measured), 1.4 %.
    CHECK(r.triangles == alone.triangles);
    CHECK(r.faces >= alone.faces * 97 / 100);
    CHECK(r.faces <= alone.faces);
  }
}

TEST_CASE("non-finite points are dropped and the mapping to the input is kept", "[triangulate]") {
  PointCloud cloud = sampled_plane(20, 0.01, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t non_finite = 0;
  for (std::size_t i = 0; i < cloud.size(); i += 7) {
    cloud.points[i].x() = (i % 2) ? nan : std::numeric_limits<double>::infinity();
    ++non_finite;
  }
  const TriangulateResult result = triangulate(cloud);
  const TriangulateReport& r = result.report;
  CHECK(r.points_in == 400);
  CHECK(r.points_finite == 400 - non_finite);
  CHECK(r.faces_refused == 0);
  CHECK(r.faces > 0);
  check_accounting(r);
  check_source_indices(result, cloud);
}

TEST_CASE("exact duplicates are removed and counted", "[triangulate]") {
  PointCloud cloud = sampled_plane(20, 0.01, 4);
  for (std::size_t i = 0; i < 50; ++i) cloud.points.push_back(cloud.points[3 * i]);
  const TriangulateResult result = triangulate(cloud);
  CHECK(result.report.points_duplicate == 50);
  CHECK(result.report.points_used == 400);
  CHECK(result.report.faces_refused == 0);
  check_source_indices(result, cloud);
  // The first occurrence is kept.
  for (std::size_t s : result.source_indices) CHECK(s < 400);
}

TEST_CASE("voxel-grid downsampling keeps one point per occupied voxel", "[triangulate]") {
  const PointCloud cloud = sampled_plane(60, 0.005, 5);
  TriangulateParams params;
  params.voxel_size = 0.02;
  const TriangulateResult result = triangulate(cloud, params);
  const TriangulateReport& r = result.report;
  // The points span [-0.001, 0.296] in x and y: 16 x 16 voxels of 0.02 (those at -0.02 hold a few points).
  std::set<std::pair<long, long>> occupied;
  for (const Vec3& p : cloud.points)
    occupied.emplace(static_cast<long>(std::floor(p.x() / 0.02)), static_cast<long>(std::floor(p.y() / 0.02)));
  CHECK(r.points_after_voxel == occupied.size());
  CHECK(r.faces_refused == 0);
  check_accounting(r);
  // Each vertex is a voxel centroid; its source point lies in the same voxel.
  check_source_indices(result, cloud, 0.02 * std::sqrt(2.0));
}

TEST_CASE("small components are removed by face count", "[triangulate]") {
  PointCloud cloud = sampled_plane(30, 0.01, 6);
  const PointCloud island = sampled_plane(5, 0.01, 8, Vec3(5.0, 5.0, 0.0));
  cloud.points.insert(cloud.points.end(), island.points.begin(), island.points.end());
  const TriangulateResult all = triangulate(cloud);
  CHECK(all.report.components == 2);
  TriangulateParams params;
  params.min_component_faces = 100;
  const TriangulateResult pruned = triangulate(cloud, params);
  CHECK(pruned.report.components == 1);
  CHECK(pruned.report.components_removed == 1);
  CHECK(pruned.report.faces_removed > 0);
  CHECK(pruned.report.faces + pruned.report.faces_removed == all.report.faces);
  check_accounting(pruned.report);
  for (std::size_t s : pruned.source_indices) CHECK(s < 900);  // no vertex of the island is left
}

TEST_CASE("triangulate rejects empty and all-non-finite clouds and bad parameters", "[triangulate]") {
  PointCloud empty;
  CHECK_THROWS_AS(triangulate(empty), Error);
  CHECK_THROWS_WITH(triangulate(empty), Catch::Contains("empty"));

  PointCloud all_nan;
  all_nan.points.assign(10, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  CHECK_THROWS_AS(triangulate(all_nan), Error);
  CHECK_THROWS_WITH(triangulate(all_nan), Catch::Contains("finite"));

  PointCloud two;
  two.points = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  CHECK_THROWS_AS(triangulate(two), Error);

  const PointCloud plane = sampled_plane(10, 0.01);
  TriangulateParams bad;
  bad.mu = 0.0;
  CHECK_THROWS_WITH(triangulate(plane, bad), Catch::Contains("mu"));
  bad = {};
  bad.max_angle = 200.0;
  CHECK_THROWS_WITH(triangulate(plane, bad), Catch::Contains("max_angle"));
  bad = {};
  bad.max_hole_edges = 501;  // hole filling's cost grows as n^3: bounded
  CHECK_THROWS_WITH(triangulate(plane, bad), Catch::Contains("max_hole_edges must be at most 500"));
}

TEST_CASE("a triangulation that leaves no face is an error that says why, not an empty mesh", "[triangulate]") {
  // Three points make one triangle: a component below min_component_faces (20).
  PointCloud three;
  three.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  CHECK_THROWS_WITH(triangulate(three), Catch::Contains("no face is left") && Catch::Contains("the one face") &&
                                            Catch::Contains("min_component_faces"));
  TriangulateParams keep_all;
  keep_all.min_component_faces = 0;
  CHECK(triangulate(three, keep_all).report.faces == 1);

  // A grid of 5 x 5 points a unit apart, searched within 0.5: no triangle.
  PointCloud sparse;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) sparse.points.push_back(Vec3(i, j, 0.01 * ((i * 7 + j * 3) % 5)));
  TriangulateParams small_radius;
  small_radius.search_radius = 0.5;
  CHECK_THROWS_WITH(triangulate(sparse, small_radius),
                    Catch::Contains("greedy projection made no triangle from 25 points") &&
                        Catch::Contains("search radius 0.5"));
  small_radius.search_radius = 3.0;
  small_radius.min_component_faces = 0;
  CHECK(triangulate(sparse, small_radius).report.faces > 0);

  // Components of a few faces each, none of the 20 the default keeps.
  PointCloud patches;
  for (int p = 0; p < 4; ++p)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) patches.points.push_back(Vec3(100.0 * p + i, j, 0.01 * ((i + 2 * j) % 3)));
  TriangulateParams apart;
  apart.search_radius = 1.6;
  const TriangulateResult kept = [&] {
    TriangulateParams all = apart;
    all.min_component_faces = 0;
    return triangulate(patches, all);
  }();
  REQUIRE(kept.report.faces > 1);
  REQUIRE(kept.report.components == 4);
  CHECK_THROWS_WITH(triangulate(patches, apart),
                    Catch::Contains("all " + std::to_string(kept.report.faces) + " faces lie in components") &&
                        Catch::Contains("of the " + std::to_string(kept.report.triangles) + " triangles"));

  // Every triangle removed as folded: the counts say where they went.
  const PointCloud sphere = sampled_sphere(300, 1.0);  // every face's edge neighbours are tilted against it
  TriangulateParams fold_all;
  fold_all.fold_angle = 0.0;
  fold_all.fold_angle_min = 0.0;
  try {
    const TriangulateResult r = triangulate(sphere, fold_all);
    FAIL("expected no face to be left, got " << r.report.faces);
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("no face is left: of the") && Catch::Contains("removed as folded"));
  }
}

TEST_CASE("triangle orientation repair makes a scrambled grid consistent", "[triangulate]") {
  TriangleSoup grid = test::grid(8);
  std::mt19937 rng(11);
  std::size_t scrambled = 0;
  for (Triangle& t : grid.triangles)
    if (rng() % 2) std::swap(t[1], t[2]), ++scrambled;
  REQUIRE(scrambled > 0);
  REQUIRE_FALSE(consistently_oriented(grid.triangles));

  // With point normals at -z, the whole sheet must end up facing -z.
  const std::vector<Vec3> down(grid.positions.size(), Vec3(0, 0, -1));
  const OrientationRepairReport report = repair_triangle_orientation(grid.positions, grid.triangles, &down);
  CHECK(report.components == 1);
  CHECK(report.conflicts == 0);
  CHECK(report.faces_flipped == grid.triangles.size() - scrambled);  // test::grid faces +z
  CHECK(consistently_oriented(grid.triangles));
  for (const Vec3& n : face_normals(grid.positions, grid.triangles)) CHECK(n.z() < -0.99);
}

TEST_CASE("triangle orientation repair leaves an odd cycle open at its fold, not where propagation meets", "[triangulate]") {
  // A flat annulus of 24 quads (48 triangles) in z = 0, closed through one
  // quad with a half twist: a Moebius band whose twist is a single fold (the
  // closing quad's two triangles lie turned over against each other). No
  // choice of orderings is consistent everywhere, so one edge must stay in
  // conflict. The right one is at the fold: then every face of the flat part
  // faces the same way. Propagating breadth first from face 0 meets itself
  // half way round instead and turns over the faces between the twist and
  // that meeting point (a quarter of the band).
  constexpr int kColumns = 24;
  TriangleSoup band;
  for (int i = 0; i < kColumns; ++i) {
    const double angle = 2.0 * 3.14159265358979323846 * i / kColumns;
    band.positions.emplace_back(1.2 * std::cos(angle), 1.2 * std::sin(angle), 0.0);  // outer, 2i
    band.positions.emplace_back(1.0 * std::cos(angle), 1.0 * std::sin(angle), 0.0);  // inner, 2i + 1
  }
  std::mt19937 rng(5);
  std::vector<int> twisted;  // the closing quad's faces
  for (int i = 0; i < kColumns; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    const bool closing = i + 1 == kColumns;
    const int c = closing ? 1 : 2 * (i + 1), d = closing ? 0 : 2 * (i + 1) + 1;  // the twist swaps the last column
    for (Triangle t : {Triangle{a, b, d}, Triangle{a, d, c}}) {
      if (rng() % 2) std::swap(t[1], t[2]);  // scrambled orderings
      if (closing) twisted.push_back(static_cast<int>(band.triangles.size()));
      band.triangles.push_back(t);
    }
  }
  const OrientationRepairReport report = repair_triangle_orientation(band.positions, band.triangles, nullptr);
  CHECK(report.components == 1);
  CHECK(report.conflicts == 1);
  const std::vector<Vec3> normals = face_normals(band.positions, band.triangles);
  std::size_t up = 0, down = 0;
  for (std::size_t f = 0; f < normals.size(); ++f) {
    if (std::find(twisted.begin(), twisted.end(), static_cast<int>(f)) != twisted.end()) continue;
    REQUIRE(std::abs(normals[f].z()) > 0.99);
    (normals[f].z() > 0.0 ? up : down) += 1;
  }
  INFO(up << " flat faces up, " << down << " down");
  CHECK(std::min(up, down) == 0);
}

TEST_CASE("normal propagation orients sphere normals outwards", "[triangulate]") {
  const PointCloud sphere = sampled_sphere(2000, 2.0);
  std::vector<Vec3> normals;
  std::mt19937 rng(12);
  for (const Vec3& p : sphere.points) normals.push_back((rng() % 2 ? 1.0 : -1.0) * p.normalized());
  CHECK(orient_normals_by_propagation(sphere.points, normals, 10) == 1);
  for (std::size_t i = 0; i < normals.size(); ++i) REQUIRE(normals[i].dot(sphere.points[i]) > 0.0);
}

namespace {

// Prim's propagation as it was written first, a lazy queue of (weight, from,
// to) tuples over the same symmetric k-NN graph: the reference the indexed
// heap of orient_normals_by_propagation must follow, ties included.
std::vector<Vec3> propagated_by_lazy_queue(const std::vector<Vec3>& points, std::vector<Vec3> normals, int k,
                                           std::vector<int>& component) {
  const std::size_t n = points.size();
  const PointIndex index(points);
  std::vector<int> found;
  std::vector<double> squared;
  std::vector<std::vector<int>> knn(n);
  for (std::size_t i = 0; i < n; ++i) {
    index.nearest(points[i], k + 1, found, squared);
    for (int j : found)
      if (j != static_cast<int>(i) && static_cast<int>(knn[i].size()) < k) knn[i].push_back(j);
  }
  // The library's CSR fills both ends of each k-NN pair in this order.
  std::vector<std::vector<int>> csr(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int j : knn[i]) csr[i].push_back(j), csr[static_cast<std::size_t>(j)].push_back(static_cast<int>(i));
  std::vector<int> by_height(n);
  std::iota(by_height.begin(), by_height.end(), 0);
  std::sort(by_height.begin(), by_height.end(), [&](int a, int b) {
    return points[a].z() != points[b].z() ? points[a].z() > points[b].z() : a < b;
  });
  using Entry = std::tuple<double, int, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  std::vector<char> done(n, 0);
  component.assign(n, -1);
  int components = 0;
  for (int seed : by_height) {
    if (done[seed]) continue;
    ++components;
    if (normals[seed].z() < 0.0) normals[seed] = -normals[seed];
    queue.emplace(0.0, seed, seed);
    while (!queue.empty()) {
      const auto [weight, from, to] = queue.top();
      (void)weight;
      queue.pop();
      if (done[to]) continue;
      done[to] = 1;
      component[to] = components - 1;
      if (normals[from].dot(normals[to]) < 0.0) normals[to] = -normals[to];
      for (int next : csr[static_cast<std::size_t>(to)])
        if (!done[next]) {
          const Vec3 d = (points[static_cast<std::size_t>(next)] - points[static_cast<std::size_t>(to)]).normalized();
          queue.emplace(1.0 - std::abs(normals[to].dot(normals[next])) +
                            std::abs(normals[to].dot(d)) * std::abs(normals[next].dot(d)),
                        to, next);
        }
    }
  }
  return normals;
}

}  // namespace

TEST_CASE("normal propagation follows the lazy Prim queue exactly, ties included", "[triangulate]") {
  // Two clouds: a wavy sheet in two pieces whose normals are drawn from five
  // fixed directions, unrelated to the surface, with random signs (many equal
  // weights, exact zeros among them, and cycles whose signs disagree, so the
  // result depends on which tree is taken); and a noisy sphere, random signs.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::array<Vec3, 5> directions = {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0.6, 0, 0.8), Vec3(0, 0.8, 0.6),
                                          Vec3(0.48, 0.6, 0.64)};
  std::vector<Vec3> sheet, sheet_normals;
  for (int piece = 0; piece < 2; ++piece)
    for (int i = 0; i < 900; ++i) {
      const double x = unit(rng) * 3.0 + 5.0 * piece, y = unit(rng) * 3.0;
      sheet.emplace_back(x, y, 0.2 * std::sin(2.0 * x));
      sheet_normals.push_back((rng() % 2 ? 1.0 : -1.0) * directions[rng() % directions.size()]);
    }
  const PointCloud sphere = sampled_sphere(1500, 1.0);
  std::vector<Vec3> sphere_normals;
  for (const Vec3& p : sphere.points)
    sphere_normals.push_back((rng() % 2 ? 1.0 : -1.0) * (p + 0.05 * Vec3(unit(rng), unit(rng), unit(rng))).normalized());
  for (const auto& [points, normals] : {std::make_pair(sheet, sheet_normals), std::make_pair(sphere.points, sphere_normals)}) {
    for (int k : {4, 10}) {
      std::vector<int> expected_component, component;
      const std::vector<Vec3> expected = propagated_by_lazy_queue(points, normals, k, expected_component);
      std::vector<Vec3> oriented = normals;
      orient_normals_by_propagation(points, oriented, k, 2, &component);
      INFO("points " << points.size() << ", k " << k);
      CHECK(component == expected_component);
      std::size_t differing = 0;
      for (std::size_t i = 0; i < points.size(); ++i) differing += oriented[i] != expected[i];
      CHECK(differing == 0);
    }
  }
  std::vector<Vec3> bad = sheet_normals;
  bad[7] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 1);
  CHECK_THROWS_WITH(orient_normals_by_propagation(sheet, bad, 10), Catch::Contains("point 7"));
}

TEST_CASE("boundary loops of a grid and a tetrahedron", "[triangulate]") {
  CHECK(count_boundary_loops(make_mesh(test::grid(3))) == 1);
  CHECK(count_boundary_loops(make_mesh(test::tetrahedron())) == 0);
}

TEST_CASE("gmnf triangulate writes a mesh and a JSON report", "[triangulate][cli]") {
  test::TempDir dir;
  const PointCloud cloud = sampled_plane(20, 0.01, 9);
  write_cloud(cloud, dir / "plane.xyz");
  std::string output;
  const std::string command = test::gmnf_binary() + " triangulate " + (dir / "plane.xyz").string() + " " +
                              (dir / "plane.ply").string() + " --json --min-angle 5 --max-angle 150";
  REQUIRE(test::run_command(command, &output) == 0);
  const auto j = nlohmann::json::parse(output.substr(output.find('{')));
  for (const char* key : {"points_in", "points_finite", "points_used", "triangles", "faces", "faces_refused",
                          "faces_degenerate", "components", "boundary_loops", "orientation", "timings"})
    CHECK(j.contains(key));
  CHECK(j["points_in"] == 400);
  CHECK(j["faces_refused"] == 0);
  CHECK(j["orientation"] == "outward");
  CHECK(j["timings"].contains("greedy_projection"));
  // A noise-free plane: its faces barely deviate, so the fold angle is at its minimum.
  CHECK(j["fold_angle_used"].get<double>() == Approx(60.0));
  CHECK(j["face_deviation_p90"].get<double>() < 5.0);
  CHECK(j["point_fold_angle_used"].get<double>() == Approx(60.0));  // never above the fold angle
  const MeshReadResult read = read_mesh(dir / "plane.ply");
  CHECK(read.mesh.n_faces() == j["faces"].get<std::size_t>());
  CHECK(read.faces.faces_refused == 0);
  // --point-fold-angle below the fold angle is the one used; 180 turns the repair off.
  const std::string again = test::gmnf_binary() + " triangulate " + (dir / "plane.xyz").string() + " " +
                            (dir / "again.ply").string() + " --json --min-angle 5 --max-angle 150";
  REQUIRE(test::run_command(again + " --point-fold-angle 45", &output) == 0);
  CHECK(nlohmann::json::parse(output.substr(output.find('{')))["point_fold_angle_used"].get<double>() == 45.0);
  REQUIRE(test::run_command(again + " --fold-angle 180", &output) == 0);
  CHECK(nlohmann::json::parse(output.substr(output.find('{')))["point_fold_angle_used"].get<double>() == 180.0);
  CHECK(test::run_command(again + " --point-fold-angle 200") == 2);

  // Usage errors exit 2, bad input 1.
  CHECK(test::run_command(test::gmnf_binary() + " triangulate " + (dir / "plane.xyz").string() + " " +
                          (dir / "b.ply").string() + " --search-radius nope") == 2);
  CHECK(test::run_command(test::gmnf_binary() + " triangulate " + (dir / "plane.xyz").string() + " " +
                          (dir / "b.ply").string() + " --normal-k 10 --normal-radius 0.1") == 2);
  CHECK(test::run_command(test::gmnf_binary() + " triangulate " + (dir / "missing.xyz").string() + " " +
                          (dir / "b.ply").string()) == 1);
}

TEST_CASE("the shared scans triangulate into meshes that load with every face accepted", "[triangulate][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  test::TempDir dir;
  for (const char* name : {"bunny.pcd", "milk.pcd", "table_scene_mug_stereo_textured.pcd"}) {
    INFO(name);
    const PointCloud cloud = read_cloud(test::shared_data() / "scans" / name);
    const TriangulateResult result = triangulate(cloud);
    const TriangulateReport& r = result.report;
    check_accounting(r);
    CHECK(r.faces > 0);
    // Greedy projection emits a few faces on edges shared by three triangles or in
    // Moebius-like strips; they are refused and counted (measured: at most 0.05 %).
    CHECK(r.faces_refused + r.faces_duplicate <= r.triangles / 500);
    check_source_indices(result, cloud, 1e-6);  // float coordinates of the file, read as double

    const std::filesystem::path path = dir / (std::string(name) + ".ply");
    write_mesh(result.mesh, path);
    MeshReadResult read = read_mesh(path);
    CHECK(read.faces.faces_refused == 0);
    CHECK(read.faces.faces_lost() == 0);
    CHECK(read.mesh.n_faces() == r.faces);
    CHECK(read.mesh.n_vertices() == r.vertices);

#ifdef GMNF_TEST_HAVE_FILTER
    // The triangulated scan is what the guided filter works on.
    GuidedFilterParams filter;
    filter.normal_iterations = 5;
    filter.vertex_iterations = 5;
    guided_filter(read.mesh, filter);
    CHECK(read.mesh.n_faces() == r.faces);
    CHECK(all_finite(positions(read.mesh)));
#endif
  }
}

// --- estimate_normals ------------------------------------------------------------

namespace {
/// A plane sample rotated so that its normal is `axis` (not a coordinate axis).
PointCloud tilted_plane(const Vec3& axis, int n = 25, double spacing = 0.01) {
  PointCloud cloud = sampled_plane(n, spacing, 11, Vec3(-0.12, -0.12, 0.0));
  const Eigen::Quaterniond rotation = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis);
  for (Vec3& p : cloud.points) p = rotation * p + Vec3(0.3, -0.2, 0.5);
  return cloud;
}
}  // namespace

TEST_CASE("estimate_normals: unit normals perpendicular to a sampled plane, towards the viewpoint", "[triangulate]") {
  const Vec3 axis = Vec3(1.0, 2.0, 2.0).normalized();
  const double cos_limit = std::cos(2.0 * 3.14159265358979323846 / 180.0);
  for (const double side : {1.0, -1.0}) {
    PointCloud cloud = tilted_plane(axis);
    cloud.has_viewpoint = true;
    cloud.viewpoint.origin = Vec3(0.3, -0.2, 0.5) + side * 3.0 * axis + Vec3(0.05, 0.0, 0.0);
    const std::vector<Vec3> points_before = cloud.points;
    const NormalsReport r = estimate_normals(cloud);
    CHECK(r.orientation == "viewpoint");
    CHECK(r.points_in == cloud.size());
    CHECK(r.points_with_normal == cloud.size());
    CHECK(r.points_non_finite == 0);
    CHECK(r.points_without_normal == 0);
    REQUIRE(cloud.normals.size() == cloud.size());
    CHECK(cloud.points == points_before);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3& n = cloud.normals[i];
      REQUIRE(std::abs(n.norm() - 1.0) < 1e-6);
      REQUIRE(side * n.dot(axis) > cos_limit);
      REQUIRE(n.dot(cloud.viewpoint.origin - cloud.points[i]) > 0.0);
    }
  }
}

TEST_CASE("estimate_normals: without a viewpoint the signs agree by propagation", "[triangulate]") {
  const Vec3 axis = Vec3(-1.0, 0.5, 2.0).normalized();
  PointCloud cloud = tilted_plane(axis);
  NormalParams p;
  p.normal_k = 12;
  const NormalsReport r = estimate_normals(cloud, p);
  CHECK(r.orientation == "outward");
  CHECK(r.orientation_components == 1);
  // Propagation seeds at the highest point towards +z; axis.z() > 0, so all point along +axis.
  for (const Vec3& n : cloud.normals) REQUIRE(n.dot(axis) > 0.999);

  // A stated viewpoint is ignored when propagation is asked for.
  cloud.has_viewpoint = true;
  cloud.viewpoint.origin = Vec3(0.3, -0.2, 0.5) - 3.0 * axis;
  p.orientation = NormalOrientation::Propagate;
  CHECK(estimate_normals(cloud, p).orientation == "propagated");
  for (const Vec3& n : cloud.normals) REQUIRE(n.dot(axis) > 0.999);
  p.orientation = NormalOrientation::Auto;
  CHECK(estimate_normals(cloud, p).orientation == "viewpoint");
  for (const Vec3& n : cloud.normals) REQUIRE(n.dot(axis) < -0.999);

  p.normal_radius = 0.025;  // about 20 neighbours at spacing 0.01
  CHECK(estimate_normals(cloud, p).points_with_normal == cloud.size());
  for (const Vec3& n : cloud.normals) REQUIRE(n.dot(axis) < -0.999);
}

TEST_CASE("estimate_normals: non-finite points keep their place and get NaN normals", "[triangulate]") {
  PointCloud cloud = sampled_plane(20, 0.01, 5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t non_finite = 0;
  for (std::size_t i = 0; i < cloud.size(); i += 9) {
    cloud.points[i].y() = (i % 2) ? nan : -std::numeric_limits<double>::infinity();
    ++non_finite;
  }
  // A far outlier: with a radius search it has no neighbour, so no normal.
  cloud.points.emplace_back(10.0, 10.0, 10.0);
  const std::vector<Vec3> points_before = cloud.points;
  NormalParams p;
  p.normal_radius = 0.03;
  cloud.has_viewpoint = true;
  cloud.viewpoint.origin = Vec3(0.1, 0.1, 1.0);
  const NormalsReport r = estimate_normals(cloud, p);
  CHECK(r.points_in == 401);
  CHECK(r.points_non_finite == non_finite);
  CHECK(r.points_without_normal == 1);
  CHECK(r.points_with_normal == 401 - non_finite - 1);
  REQUIRE(cloud.size() == 401);
  REQUIRE(cloud.normals.size() == 401);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    INFO("point " << i);
    REQUIRE((cloud.points[i].allFinite() == points_before[i].allFinite()));
    if (points_before[i].allFinite()) REQUIRE(cloud.points[i] == points_before[i]);
    const bool expect_normal = points_before[i].allFinite() && i != 400;
    REQUIRE(cloud.normals[i].allFinite() == expect_normal);
    if (!expect_normal) REQUIRE(std::isnan(cloud.normals[i].x()));
    else REQUIRE(cloud.normals[i].z() > 0.999);
  }
}

TEST_CASE("estimate_normals rejects bad parameters and clouds with fewer than three finite points",
          "[triangulate]") {
  PointCloud plane = sampled_plane(5, 0.01);
  NormalParams p;
  p.normal_k = 2;
  CHECK_THROWS_AS(estimate_normals(plane, p), Error);
  p = {};
  p.normal_radius = -1.0;
  CHECK_THROWS_AS(estimate_normals(plane, p), Error);
  p = {};
  p.threads = -1;
  CHECK_THROWS_AS(estimate_normals(plane, p), Error);
  PointCloud two;
  two.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3::Constant(std::numeric_limits<double>::quiet_NaN())};
  CHECK_THROWS_AS(estimate_normals(two), Error);
  CHECK(two.normals.empty());
}

TEST_CASE("triangulate uses the cloud's normals and drops points without one", "[triangulate]") {
  PointCloud cloud = sampled_plane(20, 0.01, 9);
  cloud.has_viewpoint = true;
  cloud.viewpoint.origin = Vec3(0.1, 0.1, -2.0);
  estimate_normals(cloud);
  cloud.normals[17].setConstant(std::numeric_limits<double>::quiet_NaN());
  const TriangulateResult result = triangulate(cloud);
  const TriangulateReport& r = result.report;
  CHECK(r.normals == "cloud");
  CHECK(r.points_without_normal == 1);
  CHECK(r.points_used == 399);
  check_accounting(r);
  for (std::size_t s : result.source_indices) REQUIRE(s != 17);
  const TriangleSoup soup = to_soup(result.mesh);
  REQUIRE(!soup.triangles.empty());
  for (const Vec3& n : face_normals(soup.positions, soup.triangles)) REQUIRE(n.z() < -0.99);

  TriangulateParams own;
  own.use_cloud_normals = false;
  CHECK(triangulate(cloud, own).report.normals == "estimated");
  for (Vec3& n : cloud.normals) n.setConstant(std::numeric_limits<double>::quiet_NaN());
  CHECK(triangulate(cloud).report.normals == "estimated");
}

TEST_CASE("estimate_normals then triangulate gives the mesh triangulate makes alone", "[triangulate]") {
  PointCloud cloud = sampled_sphere(2000, 1.0);
  const TriangulateResult alone = triangulate(cloud);
  REQUIRE(alone.report.normals == "estimated");
  CHECK(estimate_normals(cloud).orientation == "outward");
  const TriangulateResult after = triangulate(cloud);
  REQUIRE(after.report.normals == "cloud");
  const TriangleSoup a = to_soup(alone.mesh);
  const TriangleSoup b = to_soup(after.mesh);
  REQUIRE(a.triangles.size() > 3000);
  CHECK(a.positions == b.positions);
  CHECK(a.triangles == b.triangles);
}

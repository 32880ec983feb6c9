#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <array>
#include <random>
#include <set>

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/neighbors/face_neighborhoods.hpp"
#include "gmnf/neighbors/mesh_adjacency.hpp"
#include "gmnf/neighbors/point_index.hpp"
#include "gmnf/neighbors/spatial_order.hpp"
#include "test_meshes.hpp"

using namespace gmnf;

namespace {

/// A grid with jittered vertices: irregular centroid spacing, still manifold.
TriangleSoup random_mesh(int n, std::uint64_t seed) {
  TriangleSoup s = test::grid(n, 1.0);
  test::jitter(s, 0.2, seed);
  return s;
}

std::vector<int> list(const CsrLists& lists, std::size_t i) { return {lists.begin(i), lists.end(i)}; }

}  // namespace

TEST_CASE("PointIndex radius search equals brute force, inclusive and uncapped", "[neighbors]") {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<Vec3> points(3000);
  for (Vec3& p : points) p = Vec3(uniform(engine), uniform(engine), uniform(engine));
  points.push_back(points[10]);  // a duplicate point
  const PointIndex index(points);
  std::vector<int> found;
  for (int q = 0; q < 200; ++q) {
    const Vec3 query = points[static_cast<std::size_t>(q * 13)];
    const double radius = 0.05 + 0.5 * (q % 5);  // up to 2.05: thousands of results, no cap
    index.radius_search(query, radius, found);
    std::sort(found.begin(), found.end());
    std::vector<int> expected;
    for (std::size_t i = 0; i < points.size(); ++i)
      if ((points[i] - query).squaredNorm() <= radius * radius) expected.push_back(static_cast<int>(i));
    REQUIRE(found == expected);
  }
  // A point exactly at the radius is inside.
  const std::vector<Vec3> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  PointIndex(line).radius_search(Vec3(0, 0, 0), 1.0, found);
  std::sort(found.begin(), found.end());
  CHECK(found == std::vector<int>{0, 1});
}

TEST_CASE("mesh adjacency agrees with OpenMesh's own traversal", "[neighbors]") {
  const TriangleSoup soup = random_mesh(12, 3);
  const Mesh mesh = make_mesh(soup);
  const MeshAdjacency a = mesh_adjacency(soup.triangles, soup.positions.size());
  for (const auto fh : mesh.faces()) {
    // Eq. 5: faces sharing at least one vertex, by OpenMesh's vertex-face circulators.
    std::set<int> ring;
    for (const auto vh : mesh.fv_range(fh))
      for (const auto gh : mesh.vf_range(vh))
        if (gh != fh) ring.insert(gh.idx());
    CHECK(list(a.face_ring, static_cast<std::size_t>(fh.idx())) == std::vector<int>(ring.begin(), ring.end()));
    std::set<int> across;
    for (const auto gh : mesh.ff_range(fh)) across.insert(gh.idx());
    std::set<int> ours;
    for (int g : a.edge_neighbors[static_cast<std::size_t>(fh.idx())])
      if (g >= 0) ours.insert(g);
    CHECK(ours == across);
  }
  std::size_t interior = 0;
  for (const auto eh : mesh.edges())
    if (!mesh.is_boundary(eh)) ++interior;
  CHECK(a.interior_edges.size() == interior);
  for (const auto vh : mesh.vertices()) CHECK(bool(a.boundary_vertex[static_cast<std::size_t>(vh.idx())]) == mesh.is_boundary(vh));
  // Vertex neighbours by OpenMesh's vertex-vertex circulator.
  const CsrLists neighbors = vertex_neighbors(soup.triangles, a);
  for (const auto vh : mesh.vertices()) {
    const std::size_t v = static_cast<std::size_t>(vh.idx());
    std::set<int> around;
    for (const auto uh : mesh.vv_range(vh)) around.insert(uh.idx());
    CHECK(list(neighbors, v) == std::vector<int>(around.begin(), around.end()));
  }
}

TEST_CASE("mesh adjacency equals brute force on a mesh with fins, repeated corners and duplicates", "[neighbors]") {
  TriangleSoup s = random_mesh(7, 5);
  const int apex = static_cast<int>(s.positions.size());
  s.positions.emplace_back(3.0, 3.0, 1.0);
  const Triangle first = s.triangles[10];
  s.triangles.push_back({first[0], first[1], apex});                           // fin: a third face on an edge
  s.triangles.push_back(s.triangles[20]);                                      // exact duplicate
  s.triangles.push_back({s.triangles[30][0], s.triangles[30][0], s.triangles[30][1]});  // repeated corner
  s.triangles.push_back({s.triangles[50][1], s.triangles[50][2], s.triangles[50][1]});  // repeated corner, other slot
  s.triangles.push_back({apex, apex, apex});                                   // all three corners the same
  s.triangles.push_back({s.triangles[0][0], s.triangles[0][0], s.triangles[0][1]});  // on a boundary edge, repeating one end
  s.triangles.push_back({s.triangles[60][2], s.triangles[60][1], apex});        // a second face on an edge, reversed
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::size_t n = s.triangles.size();
  auto holds = [&](std::size_t g, int v) {
    const Triangle& u = s.triangles[g];
    return int(u[0] == v) + int(u[1] == v) + int(u[2] == v);
  };
  for (std::size_t f = 0; f < n; ++f) {
    const Triangle& t = s.triangles[f];
    std::vector<int> ring;
    for (std::size_t g = 0; g < n; ++g)
      if (g != f && (holds(g, t[0]) || holds(g, t[1]) || holds(g, t[2]))) ring.push_back(static_cast<int>(g));
    INFO("face " << f);
    CHECK(list(a.face_ring, f) == ring);
    for (int k = 0; k < 3; ++k) {
      // The header's rule: the one other face holding both ends, a face that
      // repeats the first end counting twice; kept only when that face agrees.
      const int va = t[k], vb = t[(k + 1) % 3];
      int found = -1, matches = 0;
      for (std::size_t g = 0; g < n; ++g)
        if (g != f && holds(g, vb)) {
          matches += holds(g, va);
          if (holds(g, va)) found = static_cast<int>(g);
        }
      int expected = matches == 1 ? found : -1;
      if (expected >= 0) {
        bool agrees = false;
        const Triangle& u = s.triangles[static_cast<std::size_t>(expected)];
        for (int j = 0; j < 3; ++j) {
          const int ua = u[j], ub = u[(j + 1) % 3];
          if (!((ua == va && ub == vb) || (ua == vb && ub == va))) continue;
          int back = -1, back_matches = 0;
          for (std::size_t g = 0; g < n; ++g)
            if (g != static_cast<std::size_t>(expected) && holds(g, ub)) {
              back_matches += holds(g, ua);
              if (holds(g, ua)) back = static_cast<int>(g);
            }
          agrees |= back_matches == 1 && back == static_cast<int>(f);
        }
        if (!agrees) expected = -1;
      }
      INFO("edge " << k);
      CHECK(a.edge_neighbors[f][k] == expected);
    }
  }
}

TEST_CASE("face rings beyond the 32-bit lists are refused before they are built and name the vertex", "[neighbors]") {
  // A fan of n faces around vertex 0: every ring holds the other n - 1 faces.
  auto fan = [](int n) {
    std::vector<Triangle> triangles;
    for (int i = 0; i < n; ++i) triangles.push_back({0, 1 + i, 1 + (i + 1) % n});
    return triangles;
  };
  // 46,342 x 46,341 entries is past 2^31 - 1; 46,341 x 46,340 is not, and is
  // not built here (8.6 GB).
  const std::vector<Triangle> too_many = fan(46342);
  try {
    mesh_adjacency(too_many, 46343);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.element() == "vertex 0");
    CHECK_THAT(e.reason(), Catch::Contains("2147534622 entries") && Catch::Contains("corner of 46342 faces"));
  }
  // A face with a repeated corner is one face at that corner, not two.
  std::vector<Triangle> repeated = too_many;
  for (int i = 0; i < 10; ++i) repeated.push_back({0, 0, 1 + i});
  try {
    mesh_adjacency(repeated, 46343);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(e.reason(), Catch::Contains("corner of 46352 faces"));
  }
  const MeshAdjacency fine = mesh_adjacency(fan(2000), 2001);
  CHECK(fine.face_ring.count(0) == 1999);
}

TEST_CASE("topological neighbourhoods are the ring plus the face itself (Eq. 5)", "[neighbors]") {
  const TriangleSoup soup = random_mesh(6, 4);
  const MeshAdjacency a = mesh_adjacency(soup.triangles, soup.positions.size());
  const CsrLists n = topological_neighborhoods(a);
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    std::vector<int> expected;
    for (std::size_t g = 0; g < soup.triangles.size(); ++g) {
      bool shares = false;
      for (int u : soup.triangles[f])
        for (int v : soup.triangles[g]) shares |= u == v;
      if (shares) expected.push_back(static_cast<int>(g));
    }
    CHECK(list(n, f) == expected);
  }
}

TEST_CASE("geometric neighbourhoods equal a brute-force computation", "[neighbors]") {
  // Faces in row order, and in Morton order (where consecutive faces are close,
  // so that they are searched in groups), near the origin and far from it.
  const TriangleSoup rows = random_mesh(25, 11);
  TriangleSoup morton = rows;
  morton.triangles = locality_order(rows.triangles, rows.positions.size(), face_centroids(rows.positions, rows.triangles)).triangles;
  TriangleSoup far = morton;
  for (Vec3& p : far.positions) p += Vec3(1e6, -2e6, 3e5);
  for (const TriangleSoup* mesh : std::array<const TriangleSoup*, 3>{&rows, &morton, &far}) {
  const TriangleSoup& soup = *mesh;
  const MeshAdjacency a = mesh_adjacency(soup.triangles, soup.positions.size());
  const std::vector<Vec3> centroids = face_centroids(soup.positions, soup.triangles);
  const std::size_t n = centroids.size();
  for (double radius : {0.3, 1.1, 2.5, 6.0}) {
    const CsrLists geometric = geometric_neighborhoods(centroids, soup.triangles, a, radius);
    for (std::size_t f = 0; f < n; f += (radius > 3.0 ? 13 : 3)) {
      // Brute force: grow from f over faces sharing a vertex, keeping those within the radius.
      std::vector<char> inside(n), seen(n);
      for (std::size_t g = 0; g < n; ++g) inside[g] = (centroids[g] - centroids[f]).norm() <= radius;
      std::vector<int> queue{static_cast<int>(f)};
      seen[f] = 1;
      for (std::size_t head = 0; head < queue.size(); ++head)
        for (std::size_t g = 0; g < n; ++g) {
          if (seen[g] || !inside[g]) continue;
          bool shares = false;
          for (int u : soup.triangles[static_cast<std::size_t>(queue[head])])
            for (int v : soup.triangles[g]) shares |= u == v;
          if (shares) {
            seen[g] = 1;
            queue.push_back(static_cast<int>(g));
          }
        }
      std::sort(queue.begin(), queue.end());
      INFO("radius " << radius << ", face " << f);
      REQUIRE(list(geometric, f) == queue);
    }
  }
  }
}

TEST_CASE("geometric neighbourhoods name a face whose centroid is not finite", "[neighbors]") {
  const TriangleSoup soup = test::grid(3);
  const MeshAdjacency a = mesh_adjacency(soup.triangles, soup.positions.size());
  std::vector<Vec3> centroids = face_centroids(soup.positions, soup.triangles);
  centroids[5].y() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(geometric_neighborhoods(centroids, soup.triangles, a, 1.0), Catch::Matchers::Contains("face 5"));
}

TEST_CASE("geometric neighbourhoods do not jump between components", "[neighbors]") {
  TriangleSoup soup = test::grid(4);
  const std::size_t offset = soup.positions.size();
  const TriangleSoup other = test::grid(4);
  for (const Vec3& p : other.positions) soup.positions.push_back(p + Vec3(0, 0, 0.01));  // 0.01 above
  for (const Triangle& t : other.triangles)
    soup.triangles.push_back({t[0] + int(offset), t[1] + int(offset), t[2] + int(offset)});
  const MeshAdjacency a = mesh_adjacency(soup.triangles, soup.positions.size());
  const CsrLists geometric = geometric_neighborhoods(face_centroids(soup.positions, soup.triangles), soup.triangles, a, 3.0);
  const std::size_t half = soup.triangles.size() / 2;
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (const int* g = geometric.begin(f); g != geometric.end(f); ++g) CHECK((f < half) == (std::size_t(*g) < half));
}

TEST_CASE("mean nearest-neighbour spacing: the same on any thread count", "[neighbors]") {
  // 20,000 scattered points: several groups of its ordered sum (4096 points each).
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> points(20000);
  for (Vec3& p : points) p = Vec3(unit(random), unit(random), 0.1 * unit(random));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const double one = mean_nearest_neighbor_spacing(points);
  omp_set_num_threads(2);
  const double two = mean_nearest_neighbor_spacing(points);
  omp_set_num_threads(threads);
  CHECK(one > 0.0);
  CHECK(one == two);  // bit for bit
}

TEST_CASE("mean nearest-neighbour spacing of a regular lattice", "[neighbors]") {
  std::vector<Vec3> points;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) points.emplace_back(0.5 * i, 0.5 * j, 0.0);
  points.emplace_back(std::nan(""), 0.0, 0.0);  // ignored
  CHECK(mean_nearest_neighbor_spacing(points) == Approx(0.5));
  // Isolated points (nearest neighbour beyond 10 x the median) are left out;
  // at 10 x the median exactly, a point still counts.
  std::vector<Vec3> strays = points;
  strays.emplace_back(1000.0, 0.0, 0.0);
  strays.emplace_back(-1000.0, 0.0, 0.0);
  CHECK(mean_nearest_neighbor_spacing(strays) == Approx(0.5));
  std::vector<Vec3> edge = points;
  edge.emplace_back(4.5 + 5.0, 0.0, 0.0);  // 5.0 = 10 x 0.5 from (4.5, 0)
  CHECK(mean_nearest_neighbor_spacing(edge) == Approx((100 * 0.5 + 5.0) / 101));
  // Mostly coincident points: a median of 0 leaves nothing out.
  const std::vector<Vec3> coincident = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {3, 0, 0}};
  CHECK(mean_nearest_neighbor_spacing(coincident) == Approx(0.75));
}

TEST_CASE("Morton order is a permutation that follows the Z curve", "[neighbors]") {
  // Eight cell corners of the unit cube: the Z curve visits them in binary x + 2y + 4z order.
  std::vector<Vec3> corners;
  for (int i = 7; i >= 0; --i) corners.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  corners.emplace_back(NAN, 0.0, 0.0);
  const std::vector<int> order = morton_order(corners);
  REQUIRE(order == std::vector<int>{7, 6, 5, 4, 3, 2, 1, 0, 8});  // non-finite last
  CHECK(morton_order({}).empty());
  CHECK(morton_order({Vec3(1, 2, 3), Vec3(1, 2, 3)}) == std::vector<int>{0, 1});  // ties keep their order
  // Boxes wider than DBL_MAX and narrower than 1e-300 still order along the curve.
  CHECK(morton_order({Vec3(1.7e308, 0, 0), Vec3(-1.7e308, 0, 0)}) == std::vector<int>{1, 0});
  CHECK(morton_order({Vec3(3e-305, 0, 0), Vec3(1e-305, 0, 0), Vec3(2e-305, 0, 0)}) == std::vector<int>{1, 2, 0});
}

TEST_CASE("locality order renumbers faces and vertices consistently", "[neighbors]") {
  TriangleSoup s = random_mesh(12, 3);
  s.positions.emplace_back(5.0, 5.0, 5.0);  // an unused vertex goes last
  std::vector<Vec3> centroids;
  for (const Triangle& t : s.triangles)
    centroids.push_back((s.positions[t[0]] + s.positions[t[1]] + s.positions[t[2]]) / 3.0);
  const LocalityOrder order = locality_order(s.triangles, s.positions.size(), centroids);
  REQUIRE(order.face_of.size() == s.triangles.size());
  REQUIRE(order.vertex_of.size() == s.positions.size());
  CHECK(std::set<int>(order.face_of.begin(), order.face_of.end()).size() == s.triangles.size());
  CHECK(std::set<int>(order.vertex_of.begin(), order.vertex_of.end()).size() == s.positions.size());
  CHECK(order.vertex_of.back() == static_cast<int>(s.positions.size()) - 1);
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      CHECK(order.vertex_of[static_cast<std::size_t>(order.triangles[f][k])] ==
            s.triangles[static_cast<std::size_t>(order.face_of[f])][k]);
}

TEST_CASE("adjacency and neighbourhoods are identical for 1 and 2 threads", "[neighbors]") {
  TriangleSoup s = random_mesh(40, 11);
  s.triangles.push_back({0, 1, 2});  // an edge shared by three faces: treated as boundary
  const int before = omp_get_max_threads();
  auto build = [&](int threads) {
    omp_set_num_threads(threads);
    MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
    const std::vector<Vec3> centroids = face_centroids(s.positions, s.triangles);
    CsrLists geometric = geometric_neighborhoods(centroids, s.triangles, a, 2.0 * mean_adjacent_centroid_distance(centroids, a));
    return std::make_pair(std::move(a), std::move(geometric));
  };
  const auto one = build(1);
  const auto two = build(2);
  omp_set_num_threads(before);
  CHECK(one.first.vertex_faces.indices == two.first.vertex_faces.indices);
  CHECK(one.first.face_ring.offsets == two.first.face_ring.offsets);
  CHECK(one.first.face_ring.indices == two.first.face_ring.indices);
  CHECK(one.first.edge_neighbors == two.first.edge_neighbors);
  CHECK(one.first.edge_ids == two.first.edge_ids);
  CHECK(one.first.interior_edges == two.first.interior_edges);
  CHECK(one.first.boundary_vertex == two.first.boundary_vertex);
  CHECK(one.second.offsets == two.second.offsets);
  CHECK(one.second.indices == two.second.indices);
  CHECK(std::count(one.first.boundary_vertex.begin(), one.first.boundary_vertex.end(), 1) > 0);
}

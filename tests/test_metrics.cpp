#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/generate/shapes.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/metrics/closest_point.hpp"
#include "gmnf/metrics/evaluate.hpp"
#include "gmnf/metrics/triangle_bvh.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {

/// Independent of the region method: the plane projection when it falls inside
/// (same-side tests against the three edges), else the nearest of the three segments.
double reference_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  auto segment = [&p](const Vec3& s, const Vec3& t) {
    const Vec3 d = t - s;
    const double l2 = d.squaredNorm();
    const double u = l2 > 0 ? std::clamp((p - s).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (s + u * d - p).norm();
  };
  double best = std::min({segment(a, b), segment(b, c), segment(c, a)});
  const Vec3 n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) {
    const Vec3 q = p - ((p - a).dot(n) / n.squaredNorm()) * n;
    if ((b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0)
      best = std::min(best, (p - q).norm());
  }
  return best;
}

double brute_force(const TriangleSoup& s, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Triangle& t : s.triangles)
    best = std::min(best, reference_distance(p, s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]));
  return best;
}

/// Random triangles (a soup, some of them long and thin, one degenerate) and query points.
TriangleSoup random_soup(std::mt19937_64& engine, int faces) {
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  TriangleSoup s;
  for (int f = 0; f < faces; ++f) {
    const Vec3 centre(coordinate(engine), coordinate(engine), coordinate(engine));
    for (int k = 0; k < 3; ++k)
      s.positions.push_back(centre + 0.3 * Vec3(coordinate(engine), coordinate(engine), coordinate(engine)));
    s.triangles.push_back({3 * f, 3 * f + 1, 3 * f + 2});
  }
  // A zero-area triangle: three collinear corners.
  const int base = static_cast<int>(s.positions.size());
  s.positions.insert(s.positions.end(), {{0.1, 0.2, 0.3}, {0.5, 0.6, 0.7}, {0.3, 0.4, 0.5}});
  s.triangles.push_back({base, base + 1, base + 2});
  return s;
}

TriangleSoup rotated_about_x(TriangleSoup s, double radians) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(radians, Vec3::UnitX()).toRotationMatrix();
  for (Vec3& p : s.positions) p = r * p;
  return s;
}

}  // namespace

TEST_CASE("BVH closest distances equal brute force, also on vertices and edges", "[metrics]") {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0), coordinate(-1.5, 1.5);
  for (int trial = 0; trial < 3; ++trial) {
    const TriangleSoup soup = random_soup(engine, 200 + 150 * trial);
    const TriangleBVH bvh(soup);
    REQUIRE(bvh.size() == soup.triangles.size());
    std::vector<Vec3> queries;
    for (int i = 0; i < 300; ++i) queries.emplace_back(coordinate(engine), coordinate(engine), coordinate(engine));
    for (int i = 0; i < 100; ++i) {
      const Triangle& t = soup.triangles[engine() % soup.triangles.size()];
      const Vec3 &a = soup.positions[t[0]], &b = soup.positions[t[1]], &c = soup.positions[t[2]];
      queries.push_back(a);                               // exactly a vertex
      queries.push_back(0.5 * (a + b));                   // an edge midpoint (exact in binary)
      queries.push_back(b + unit(engine) * (c - b));      // on an edge, up to rounding
      const double u = unit(engine), v = unit(engine) * (1 - u);
      queries.push_back(a + u * (b - a) + v * (c - a));   // inside a face
      queries.push_back(a + 0.01 * (a - c));              // just outside a corner
    }
    for (const Vec3& q : queries) {
      const ClosestHit hit = bvh.closest(q);
      const double expected = brute_force(soup, q);
      REQUIRE(std::abs(std::sqrt(hit.squared_distance) - expected) <= 1e-12);
      // The reported point is on the reported face and at the reported distance.
      const Triangle& t = soup.triangles[hit.face];
      CHECK(reference_distance(hit.point, soup.positions[t[0]], soup.positions[t[1]], soup.positions[t[2]]) <= 1e-12);
      CHECK(std::abs((hit.point - q).norm() - std::sqrt(hit.squared_distance)) <= 1e-12);
    }
  }
}

TEST_CASE("closest point on a triangle: vertex, edge and interior regions", "[metrics]") {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  CHECK((closest_point_on_triangle(Vec3(-1, -1, 3), a, b, c) - a).norm() == 0.0);
  CHECK((closest_point_on_triangle(Vec3(3, -1, 0), a, b, c) - b).norm() == 0.0);
  CHECK((closest_point_on_triangle(Vec3(1, -5, 1), a, b, c) - Vec3(1, 0, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(2, 2, 0), a, b, c) - Vec3(1, 1, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(0.5, 0.5, -4), a, b, c) - Vec3(0.5, 0.5, 0)).norm() < 1e-15);
  // Degenerate: all three corners on a line.
  const Vec3 q = closest_point_on_triangle(Vec3(1, 1, 0), a, b, Vec3(1, 0, 0));
  CHECK((q - Vec3(1, 0, 0)).norm() < 1e-15);
}

TEST_CASE("BVH ray casting finds the first hit", "[metrics]") {
  TriangleSoup two = test::grid(2);  // z = 0, [0, 2]^2
  const int base = static_cast<int>(two.positions.size());
  for (int k = 0; k < base; ++k) two.positions.push_back(two.positions[k] + Vec3(0, 0, 1));
  const std::size_t lower_faces = two.triangles.size();
  for (std::size_t f = 0; f < lower_faces; ++f) {
    const Triangle t = two.triangles[f];
    two.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  const TriangleBVH bvh(two);
  const RayHit down = bvh.first_hit(Vec3(0.7, 1.3, 5), Vec3(0, 0, -1), 0.0, 100.0);
  REQUIRE(down.face >= 0);
  CHECK(down.t == Approx(4.0));
  CHECK(static_cast<std::size_t>(down.face) >= lower_faces);
  CHECK(bvh.first_hit(Vec3(0.7, 1.3, 0.5), Vec3(0, 0, -1), 0.0, 100.0).t == Approx(0.5));
  CHECK(bvh.first_hit(Vec3(5, 5, 5), Vec3(0, 0, -1), 0.0, 100.0).face == -1);
  CHECK(bvh.first_hit(Vec3(0.7, 1.3, 5), Vec3(0, 0, -1), 0.0, 3.9).face == -1);  // stops short
}

TEST_CASE("identical meshes have zero error", "[metrics]") {
  const TriangleSoup mesh = test::grid(6, 0.5);
  const EvaluationReport r = evaluate(mesh, mesh);
  CHECK(r.correspondence == Correspondence::Index);
  CHECK(r.mean_angle_deg == 0.0);
  CHECK(r.d_mean == 0.0);
  CHECK(r.d_max == 0.0);
  CHECK(r.flipped_faces == 0);
  CHECK(r.degenerate_faces == 0);
  CHECK(r.compared_faces == mesh.triangles.size());
  CHECK(r.faces == mesh.triangles.size());
  CHECK(r.vertices == mesh.positions.size());
  const EvaluationReport closest = evaluate(mesh, mesh, {Correspondence::Closest});
  CHECK(closest.correspondence == Correspondence::Closest);
  CHECK(closest.mean_angle_deg == 0.0);
}

TEST_CASE("a rigidly rotated plane has the rotation angle as delta and known distances", "[metrics]") {
  const int n = 8;
  const TriangleSoup truth = test::grid(n);
  const double degrees = 12.5;
  const double radians = degrees * M_PI / 180.0;
  const TriangleSoup result = rotated_about_x(truth, radians);  // about the grid's edge y = 0
  for (Correspondence c : {Correspondence::Index, Correspondence::Closest}) {
    const EvaluationReport r = evaluate(result, truth, {c});
    CHECK(r.correspondence == c);
    CHECK(r.mean_angle_deg == Approx(degrees).epsilon(1e-12));
    CHECK(r.flipped_faces == 0);
    // Vertex (x, y, 0) goes to (x, y cos a, y sin a), straight above the truth: distance y sin a.
    CHECK(r.d_max == Approx(n * std::sin(radians)).epsilon(1e-12));
    CHECK(r.d_mean == Approx(0.5 * n * std::sin(radians)).epsilon(1e-12));
    CHECK(r.d_max_rel == Approx(r.d_max / (n * std::sqrt(2.0))).epsilon(1e-12));
    CHECK(r.d_mean_rel == Approx(r.d_mean / (n * std::sqrt(2.0))).epsilon(1e-12));
  }
}

TEST_CASE("flipped and degenerate faces are counted", "[metrics]") {
  const TriangleSoup truth = test::grid(3);
  TriangleSoup flipped = truth;
  for (Triangle& t : flipped.triangles) std::swap(t[1], t[2]);
  const EvaluationReport r = evaluate(flipped, truth);
  CHECK(r.correspondence == Correspondence::Closest);  // the triangles differ
  CHECK(r.flipped_faces == truth.triangles.size());
  CHECK(r.mean_angle_deg == Approx(180.0));

  TriangleSoup with_sliver = truth;
  with_sliver.positions.push_back({0.5, 0.0, 0.0});  // on the edge from vertex 0 to vertex 1
  with_sliver.triangles.push_back({0, 1, static_cast<int>(with_sliver.positions.size()) - 1});
  with_sliver.triangles.push_back({2, 2, 3});
  const EvaluationReport d = evaluate(with_sliver, truth);
  CHECK(d.degenerate_faces == 2);
  CHECK(d.compared_faces == truth.triangles.size());
  CHECK(std::isnan(d.face_angle_deg.back()));
  CHECK(d.mean_angle_deg == 0.0);
}

TEST_CASE("closest correspondence on a sphere equals a brute-force matcher: matches, delta and flips", "[metrics]") {
  // Truth: an icosphere (1280 faces). Result: the cube grid pushed onto a
  // slightly smaller sphere and jittered (another triangulation, normals in
  // every direction), every seventh face turned over. The centroids lie inside
  // the convex truth, so each one's nearest truth point is on the nearest
  // face's plane and the nearest face is unique (checked below).
  const TriangleSoup truth = make_shape(Shape::Icosphere, 1280);
  TriangleSoup result = test::cube(6);
  for (Vec3& p : result.positions) p = 0.96 * (p - Vec3(0.5, 0.5, 0.5)).normalized();
  test::jitter(result, 0.004, 12);
  for (std::size_t f = 0; f < result.triangles.size(); f += 7)
    std::swap(result.triangles[f][1], result.triangles[f][2]);

  const std::size_t faces = result.triangles.size();
  std::vector<int> expected_match(faces);
  double angle_sum = 0.0;
  std::size_t flips = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    const Triangle& t = result.triangles[f];
    const Vec3 a = result.positions[t[0]], b = result.positions[t[1]], c = result.positions[t[2]];
    const Vec3 centroid = (a + b + c) / 3.0;
    double best = std::numeric_limits<double>::infinity(), second = best;
    for (std::size_t g = 0; g < truth.triangles.size(); ++g) {
      const Triangle& u = truth.triangles[g];
      const double d =
          reference_distance(centroid, truth.positions[u[0]], truth.positions[u[1]], truth.positions[u[2]]);
      if (d < best) {
        second = best;
        best = d;
        expected_match[f] = static_cast<int>(g);
      } else {
        second = std::min(second, d);
      }
    }
    REQUIRE(second - best > 1e-9);  // a unique nearest face
    const Triangle& u = truth.triangles[static_cast<std::size_t>(expected_match[f])];
    const Vec3 m = (truth.positions[u[1]] - truth.positions[u[0]])
                       .cross(truth.positions[u[2]] - truth.positions[u[0]])
                       .normalized();
    const Vec3 n = (b - a).cross(c - a).normalized();
    angle_sum += std::acos(std::clamp(n.dot(m), -1.0, 1.0)) * 180.0 / M_PI;
    flips += n.dot(m) < 0.0;
  }
  for (Correspondence c : {Correspondence::Closest, Correspondence::Automatic}) {
    const EvaluationReport r = evaluate(result, truth, {c});
    CHECK(r.correspondence == Correspondence::Closest);
    CHECK(r.face_match == expected_match);
    CHECK(r.compared_faces == faces);
    CHECK(r.mean_angle_deg == Approx(angle_sum / double(faces)).epsilon(1e-9));
    CHECK(r.flipped_faces == flips);
  }
  CHECK(flips == (faces + 6) / 7);  // exactly the turned faces point against their match
}

TEST_CASE("per-element errors and the colour ramp", "[metrics]") {
  const TriangleSoup truth = test::grid(4);
  TriangleSoup result = truth;
  result.positions[12].z() = 0.5;  // the middle vertex of the 5 x 5 grid
  const EvaluationReport r = evaluate(result, truth);
  REQUIRE(r.vertex_distance.size() == result.positions.size());
  REQUIRE(r.face_angle_deg.size() == result.triangles.size());
  CHECK(r.vertex_distance[12] == Approx(0.5));
  CHECK(r.d_max == Approx(0.5));
  CHECK(r.d_mean == Approx(0.5 / 25));
  CHECK(r.vertex_angle_deg[0] == 0.0);
  CHECK(r.vertex_angle_deg[12] > 0.0);
  using C = std::array<std::uint8_t, 3>;
  CHECK(error_color(0.0, 2.0) == C{0, 0, 255});
  CHECK(error_color(2.0, 2.0) == C{255, 0, 0});
  CHECK(error_color(5.0, 2.0) == C{255, 0, 0});
  CHECK(error_color(1.0, 2.0) == C{0, 255, 0});
  CHECK(error_color(std::nan(""), 2.0) == C{128, 128, 128});
  int previous_red = -1;
  for (int i = 0; i <= 100; ++i) {
    const C c = error_color(i / 100.0, 1.0);
    CHECK(int(c[0]) >= previous_red);
    previous_red = c[0];
  }
}

TEST_CASE("evaluation errors name their reason", "[metrics]") {
  const TriangleSoup mesh = test::grid(2);
  TriangleSoup empty;
  empty.positions = mesh.positions;
  CHECK_THROWS_WITH(evaluate(mesh, empty), Catch::Contains("no faces"));
  CHECK_THROWS_WITH(evaluate(test::tetrahedron(), mesh, {Correspondence::Index}), Catch::Contains("index"));
  TriangleSoup bad = mesh;
  bad.positions[1].x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(evaluate(bad, mesh), Error);
}

TEST_CASE("gmnf evaluate --json prints exactly the documented keys and writes a coloured mesh", "[metrics][cli]") {
  test::TempDir dir;
  const TriangleSoup truth = test::grid(5);
  TriangleSoup result = truth;
  result.positions[7].z() = 0.25;
  write_mesh(truth, dir / "truth.ply");
  write_mesh(result, dir / "result.obj");
  std::string output;
  const std::string colored = (dir / "colored.ply").string();
  const int status = test::run_command(test::gmnf_binary() + " evaluate " + (dir / "result.obj").string() +
                                           " --truth " + (dir / "truth.ply").string() + " --json --colored " + colored,
                                       &output);
  INFO(output);
  REQUIRE(status == 0);
  const nlohmann::json j = nlohmann::json::parse(output.substr(output.find('{')));
  std::set<std::string> keys;
  for (const auto& item : j.items()) keys.insert(item.key());
  CHECK(keys == std::set<std::string>{"faces", "vertices", "correspondence", "mean_angle_deg", "d_mean", "d_max",
                                      "d_mean_rel", "d_max_rel", "flipped_faces", "degenerate_faces"});
  CHECK(j["correspondence"] == "index");
  CHECK(j["faces"] == truth.triangles.size());
  CHECK(j["d_max"].get<double>() == Approx(0.25));
  const MeshFileData written = read_mesh_file(colored);
  REQUIRE(written.vertex_colors.size() == result.positions.size());
  CHECK(written.vertex_colors[7] == Color{255, 0, 0});
  CHECK(written.vertex_colors[0] == Color{0, 0, 255});

  // Bad truth: exit status 1 and a message naming the file.
  std::ofstream(dir / "broken.obj") << "v 0 0 0\n";
  CHECK(test::run_command(test::gmnf_binary() + " evaluate " + (dir / "result.obj").string() + " --truth " +
                              (dir / "broken.obj").string(),
                          &output) == 1);
  CHECK_THAT(output, Catch::Contains("broken.obj") && Catch::Contains("no faces"));
}

TEST_CASE("delta of the paper's noisy meshes agrees with a direct computation", "[metrics][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  for (const char* model : {"Fandisk0.3", "Block0.4", "Twelve0.5Impulsive", "Bunny0.2"}) {
    const auto folder = test::shared_data() / "meshes" / model;
    const TriangleSoup noisy = read_mesh_file(folder / "Noisy.obj").soup;
    const TriangleSoup original = read_mesh_file(folder / "Original.obj").soup;
    const EvaluationReport r = evaluate(noisy, original);
    REQUIRE(r.correspondence == Correspondence::Index);
    const std::vector<Vec3> n = face_normals(noisy.positions, noisy.triangles);
    const std::vector<Vec3> m = face_normals(original.positions, original.triangles);
    double sum = 0.0;
    for (std::size_t f = 0; f < n.size(); ++f) sum += std::acos(std::clamp(n[f].dot(m[f]), -1.0, 1.0));
    const double direct = sum / double(n.size()) * 180.0 / M_PI;
    INFO(model << ": delta " << r.mean_angle_deg << " deg, D_mean_rel " << r.d_mean_rel);
    CHECK(r.mean_angle_deg == Approx(direct).epsilon(1e-6));
    CHECK(r.mean_angle_deg > 1.0);  // visibly noisy, well short of random normals (90 deg)
    CHECK(r.mean_angle_deg < 60.0);
    CHECK(r.d_mean > 0.0);
  }
}

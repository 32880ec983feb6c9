// The comparison denoisers (issue 7) and their registry: identity on a plane,
// lower normal error on noisy generated shapes, errors for bad parameters.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/bilateral_mesh_denoise.hpp"
#include "gmnf/filter/bilateral_normal_global.hpp"
#include "gmnf/filter/denoise.hpp"
#include "gmnf/filter/l0_denoise.hpp"
#include "gmnf/filter/robust_mollified_smoothing.hpp"
#include "gmnf/filter/thresholded_normal_filter.hpp"
#include "gmnf/filter/vertex_update.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {

/// Icosahedron subdivided `levels` times (each triangle into four), projected onto the unit sphere.
TriangleSoup icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleSoup s;
  s.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  s.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& p : s.positions) p.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      s.positions.push_back((s.positions[a] + s.positions[b]).normalized());
      const int id = static_cast<int>(s.positions.size()) - 1;
      midpoints.emplace(key, id);
      return id;
    };
    std::vector<Triangle> next;
    for (const Triangle& f : s.triangles) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    s.triangles = std::move(next);
  }
  return s;
}

/// The cube [-1, 1]^3, each side an n x n grid of squares split into two triangles, outward, welded.
TriangleSoup subdivided_cube(int n) {
  TriangleSoup s;
  std::map<std::array<long, 3>, int> ids;
  auto vertex = [&](const Vec3& p) {
    const std::array<long, 3> key{std::lround(p.x() * n), std::lround(p.y() * n), std::lround(p.z() * n)};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    s.positions.push_back(p);
    ids.emplace(key, static_cast<int>(s.positions.size()) - 1);
    return static_cast<int>(s.positions.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      Vec3 normal = Vec3::Zero();
      normal[axis] = sign;
      Vec3 u = Vec3::Zero(), v = Vec3::Zero();
      u[(axis + 1) % 3] = 1.0;
      v[(axis + 2) % 3] = 1.0;
      if (sign < 0) std::swap(u, v);  // keep u x v = outward normal
      auto at = [&](int i, int j) { return vertex(normal + u * (2.0 * i / n - 1.0) + v * (2.0 * j / n - 1.0)); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
          s.triangles.push_back({a, b, c});
          s.triangles.push_back({a, c, d});
        }
    }
  return s;
}

/// Gaussian displacement of every vertex, sigma = `level` x the mean edge length.
TriangleSoup with_noise(const TriangleSoup& clean, double level, std::uint64_t seed) {
  TriangleSoup noisy = clean;
  std::mt19937_64 random(seed);
  std::normal_distribution<double> gauss(0.0, level * mean_edge_length(clean.positions, clean.triangles));
  for (Vec3& p : noisy.positions) p += Vec3(gauss(random), gauss(random), gauss(random));
  return noisy;
}

/// Mean angle in degrees between the normals of face i in `a` and face i in `b`.
double mean_normal_angle(const TriangleSoup& a, const TriangleSoup& b) {
  double sum = 0.0;
  for (std::size_t f = 0; f < a.triangles.size(); ++f) {
    const Triangle& t = a.triangles[f];
    const Vec3 na = (a.positions[t[1]] - a.positions[t[0]]).cross(a.positions[t[2]] - a.positions[t[0]]).normalized();
    const Vec3 nb = (b.positions[t[1]] - b.positions[t[0]]).cross(b.positions[t[2]] - b.positions[t[0]]).normalized();
    sum += std::acos(std::clamp(na.dot(nb), -1.0, 1.0));
  }
  return sum / static_cast<double>(a.triangles.size()) * 180.0 / M_PI;
}

/// A 20 x 20 grid plane, tilted so that no coordinate is trivially zero.
TriangleSoup tilted_plane() {
  TriangleSoup s = test::grid(20, 0.1);
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(0.3, Vec3::UnitX()) * Eigen::AngleAxisd(-0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  for (Vec3& p : s.positions) p = rotation * p + Vec3(0.25, -1.5, 2.0);
  return s;
}

}  // namespace

TEST_CASE("the registry lists every comparison method with its parameters", "[denoisers]") {
  const std::vector<std::string> expected{"guided",
                                          "bilateral-normal",
                                          "bilateral-normal-global",
                                          "bilateral-normal-global-zheng",
                                          "sun07",
                                          "fleishman03",
                                          "jones03",
                                          "l0"};
  std::vector<std::string> names = denoise_method_names();
  for (const std::string& name : expected) CHECK(std::find(names.begin(), names.end(), name) != names.end());
  for (const DenoiseMethod& m : denoise_methods()) {
    INFO(m.name);
    CHECK_FALSE(m.parameters.empty());
    const auto threads = std::find_if(m.parameters.begin(), m.parameters.end(),
                                      [](const MethodParameter& p) { return p.name == "threads"; });
    CHECK(threads != m.parameters.end());
    // resolve() with no values gives the documented defaults.
    const ParameterValues resolved = m.resolve({});
    REQUIRE(resolved.size() == m.parameters.size());
    for (std::size_t k = 0; k < resolved.size(); ++k) CHECK(resolved[k].second == m.parameters[k].default_value);
    for (const ParameterValues& set : expand_sweep(m.sweep)) CHECK_NOTHROW(m.check(set));
  }
  CHECK(denoise_method("sun07").resolve({{"threshold", "0.7"}})[0].second == "0.7");
  CHECK(expand_sweep({{"a", {"1", "2", "3"}}, {"b", {"x", "y"}}}).size() == 6);
  CHECK(expand_sweep({}).size() == 1);
  CHECK(parse_parameter_assignment("sigma_s=1.5") == std::make_pair(std::string("sigma_s"), std::string("1.5")));
  CHECK_THROWS_AS(parse_parameter_assignment("sigma_s"), Error);
  CHECK_THROWS_AS(denoise_method("median"), Error);
}

TEST_CASE("run_counts: iteration k of one long run is the k-iteration run, bit for bit", "[denoisers]") {
  const TriangleSoup noisy = with_noise(subdivided_cube(6), 0.2, 99);
  std::size_t with_counts = 0;
  for (const DenoiseMethod& m : denoise_methods()) {
    if (!m.run_counts) continue;
    INFO(m.name);
    ++with_counts;
    const ParameterValues values{{"sigma_r", "0.3"}, {"threads", "2"}};
    std::map<int, std::vector<Vec3>> seen;
    m.run_counts(noisy.positions, noisy.triangles, values, {0, 2, 7},
                 [&](int count, const std::vector<Vec3>& positions) { seen[count] = positions; });
    REQUIRE(seen.size() == 3);
    CHECK(seen[0] == noisy.positions);
    for (int count : {2, 7}) {
      std::vector<Vec3> alone = noisy.positions;
      ParameterValues with = values;
      with.emplace_back("normal_iterations", std::to_string(count));
      m.run(alone, noisy.triangles, with);
      CHECK(seen[count] == alone);
    }
  }
  CHECK(with_counts == 2);  // guided and bilateral-normal
  CHECK_FALSE(denoise_method("guided-auto").run_counts);  // its count is its own choice
}

TEST_CASE("every method leaves a noise-free plane in place", "[denoisers]") {
  const TriangleSoup plane = tilted_plane();
  const double diagonal = bounding_box(plane.positions).diagonal();
  for (const DenoiseMethod& m : denoise_methods()) {
    INFO(m.name);
    std::vector<Vec3> positions = plane.positions;
    const DenoiseReport report = m.run(positions, plane.triangles, {});
    CHECK(report.faces == plane.triangles.size());
    double moved = 0.0;
    for (std::size_t v = 0; v < positions.size(); ++v) moved = std::max(moved, (positions[v] - plane.positions[v]).norm());
    // Round-off only. The guided filter's local scheme (guided, guided-auto,
    // bilateral-normal) sums Eq. 4 in single precision: its filtered normals
    // are within about 1e-7 of the plane's (measured 9e-9 of the diagonal).
    const bool single_precision_sums = m.name == "guided" || m.name == "guided-auto" || m.name == "bilateral-normal";
    CHECK(moved < (single_precision_sums ? 1e-7 : 1e-9) * diagonal);
  }
}

TEST_CASE("every method lowers the normal error of a noisy sphere and a noisy cube to its measured value",
          "[denoisers]") {
  // Mean normal angle (degrees) after each method at its defaults, measured
  // with this code (from 21.62 on the sphere, 23.59 on the cube). The runs are
  // deterministic (fixed seed; results do not depend on the thread count), so
  // only libm and compiler round-off can move them, by far less than the 1 %
  // allowed here; a real change of a method moves its value by more and must
  // update this table on purpose.
  const std::map<std::string, std::pair<double, double>> measured = {{"guided", {2.6928, 2.5724}},
                                                                     {"bilateral-normal", {2.0029, 3.1858}},
                                                                     {"bilateral-normal-global", {5.2215, 6.6682}},
                                                                     {"bilateral-normal-global-zheng", {1.7404, 2.5858}},
                                                                     {"sun07", {2.2849, 3.1452}},
                                                                     {"fleishman03", {5.3334, 12.4608}},
                                                                     {"jones03", {5.1103, 11.6004}},
                                                                     {"l0", {7.3091, 1.6581}},
                                                                     // auto's probes choose a wide sigma_r for the
                                                                     // sphere (the whiteness rule alone, sigma_r 0.2,
                                                                     // faceted it: 9.9567) and keep 0.2 for the cube;
                                                                     // 1.8728 and 1.9404 before the flip-safe update
                                                                     // unfolded faces the noise turned over, 1.5898
                                                                     // and 1.8006 with flip-safe instead of
                                                                     // no-turnover (until 2026-12-25)
                                                                     {"guided-auto", {1.5898, 1.2281}}};
  struct Shape {
    const char* name;
    TriangleSoup clean;
  };
  const std::vector<Shape> shapes{{"icosphere", icosphere(3)}, {"cube", subdivided_cube(10)}};
  for (const Shape& shape : shapes) {
    const TriangleSoup noisy = with_noise(shape.clean, 0.2, 20260717);
    const double before = mean_normal_angle(noisy, shape.clean);
    for (const DenoiseMethod& m : denoise_methods()) {
      TriangleSoup result = noisy;
      m.run(result.positions, result.triangles, {});
      const double after = mean_normal_angle(result, shape.clean);
      INFO(shape.name << ", " << m.name << ": " << before << " -> " << after << " degrees");
      REQUIRE(measured.count(m.name));
      const double expected =
          shape.name == std::string("icosphere") ? measured.at(m.name).first : measured.at(m.name).second;
      CHECK(after == Approx(expected).epsilon(0.01));
      for (const Vec3& p : result.positions) REQUIRE(p.allFinite());
    }
  }
}

TEST_CASE("invalid parameters give gmnf::Error", "[denoisers]") {
  const TriangleSoup plane = tilted_plane();
  std::vector<Vec3> positions = plane.positions;
  SECTION("parameter structs") {
    BilateralNormalGlobalParams global;
    global.smoothness = 0.0;
    CHECK_THROWS_WITH(bilateral_normal_global(positions, plane.triangles, global), Catch::Contains("smoothness"));
    global = {};
    global.sigma_s = 0.0;
    CHECK_THROWS_WITH(bilateral_normal_global(positions, plane.triangles, global), Catch::Contains("sigma_s"));
    BilateralNormalZhengParams zheng;
    zheng.lambda = 1.0;
    CHECK_THROWS_AS(bilateral_normal_global_zheng(positions, plane.triangles, zheng), Error);
    zheng = {};
    zheng.sigma_s = 0.0;
    CHECK_THROWS_AS(bilateral_normal_global_zheng(positions, plane.triangles, zheng), Error);
    ThresholdedNormalParams sun;
    sun.threshold = 1.0;
    CHECK_THROWS_AS(thresholded_normal_filter(positions, plane.triangles, sun), Error);
    sun = {};
    sun.normal_iterations = -1;
    CHECK_THROWS_AS(thresholded_normal_filter(positions, plane.triangles, sun), Error);
    BilateralMeshParams fleishman;
    fleishman.sigma_c_scale = -1.0;
    CHECK_THROWS_AS(bilateral_mesh_denoise(positions, plane.triangles, fleishman), Error);
    RobustMollifiedParams jones;
    jones.sigma_g_scale = std::nan("");
    CHECK_THROWS_AS(robust_mollified_smoothing(positions, plane.triangles, jones), Error);
    L0DenoiseParams l0;
    l0.kappa = 1.0;
    CHECK_THROWS_AS(l0_denoise(positions, plane.triangles, l0), Error);
    l0 = {};
    l0.beta_max = 1e-6;
    CHECK_THROWS_AS(l0_denoise(positions, plane.triangles, l0), Error);
    CHECK(positions == plane.positions);  // nothing ran
  }
  SECTION("registry values") {
    for (const DenoiseMethod& m : denoise_methods()) {
      INFO(m.name);
      CHECK_THROWS_AS(m.run(positions, plane.triangles, {{"no_such_parameter", "1"}}), Error);
      CHECK_THROWS_AS(m.run(positions, plane.triangles, {{"threads", "two"}}), Error);
      CHECK_THROWS_AS(m.run(positions, plane.triangles, {{"threads", "-1"}}), Error);
      CHECK_THROWS_AS(m.check({{m.parameters.front().name, "-5"}}), Error);
    }
    CHECK_THROWS_AS(denoise_method("sun07").check({{"ring", "diagonal"}}), Error);
  }
  SECTION("meshes") {
    for (const DenoiseMethod& m : denoise_methods()) {
      INFO(m.name);
      std::vector<Vec3> none;
      CHECK_THROWS_AS(m.run(none, {}, {}), Error);
      std::vector<Vec3> bad = plane.positions;
      bad[3].x() = std::nan("");
      CHECK_THROWS_AS(m.run(bad, plane.triangles, {}), Error);
    }
  }
}

TEST_CASE("bilateral-normal-global: one solve of the reference's system, then Eq. 6 with the boundary fixed",
          "[denoisers]") {
  // A bumpy open grid (200 faces, with a boundary): small enough for a dense solve.
  TriangleSoup s = test::grid(10, 0.1);
  for (Vec3& p : s.positions) p.z() = 0.05 * std::sin(13.0 * p.x()) * std::cos(7.0 * p.y());
  test::jitter(s, 0.02, 29);
  const std::vector<Vec3> n = face_normals(s.positions, s.triangles);
  const std::vector<double> area = face_areas(s.positions, s.triangles);
  const std::vector<Vec3> c = face_centroids(s.positions, s.triangles);
  const MeshAdjacency a = mesh_adjacency(s.triangles, s.positions.size());
  const std::size_t faces = s.triangles.size();
  const double sigma_c = mean_adjacent_centroid_distance(c, a), sigma_s = 0.35, lambda = 0.01;
  for (FaceRing ring : {FaceRing::Vertex, FaceRing::Edge}) {
    auto neighbours = [&](std::size_t i, std::size_t j) {
      if (i == j) return false;  // f_i itself is not in N(i)
      int shared = 0;
      for (int u : s.triangles[i])
        for (int v : s.triangles[j]) shared += u == v;
      return ring == FaceRing::Vertex ? shared > 0 : shared == 2;
    };
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(faces, faces);
    for (std::size_t i = 0; i < faces; ++i)
      for (std::size_t j = 0; j < faces; ++j)
        if (neighbours(i, j))
          w(i, j) = area[j] * std::exp(-(c[i] - c[j]).squaredNorm() / (2 * sigma_c * sigma_c)) *
                    std::exp(-(n[i] - n[j]).squaredNorm() / (2 * sigma_s * sigma_s));
    const Eigen::MatrixXd m =
        Eigen::MatrixXd::Identity(faces, faces) - w.rowwise().sum().cwiseInverse().asDiagonal() * w;
    Eigen::MatrixXd rhs(faces, 3);
    for (std::size_t i = 0; i < faces; ++i) rhs.row(i) = lambda * n[i].transpose();
    const Eigen::MatrixXd x =
        ((1 - lambda) * m.transpose() * m + lambda * Eigen::MatrixXd::Identity(faces, faces)).ldlt().solve(rhs);
    std::vector<Vec3> filtered(faces);
    for (std::size_t i = 0; i < faces; ++i) filtered[i] = x.row(i).transpose().normalized();
    std::vector<Vec3> expected = s.positions;
    update_vertices(expected, s.triangles, a, filtered, {10, true, 0});
    for (GlobalSolver solver : {GlobalSolver::ConjugateGradient, GlobalSolver::Cholesky}) {
      std::vector<Vec3> positions = s.positions;
      BilateralNormalGlobalParams params;
      params.neighborhood = ring;
      params.solver = solver;
      const DenoiseReport report = bilateral_normal_global(positions, s.triangles, params);
      double worst = 0.0, moved = 0.0;
      for (std::size_t v = 0; v < positions.size(); ++v) {
        worst = std::max(worst, (positions[v] - expected[v]).norm());
        moved = std::max(moved, (positions[v] - s.positions[v]).norm());
        if (a.boundary_vertex[v]) CHECK(positions[v] == s.positions[v]);
      }
      INFO(to_string(ring) << ", " << to_string(solver));
      CHECK(worst < (solver == GlobalSolver::Cholesky ? 1e-10 : 1e-6));  // CG: relative residual 1e-6
      CHECK(moved > 1e-3);
      CHECK(report.iterations == 1);
    }
  }
}

TEST_CASE("fidelity: bilateral-normal-global gives the reference's Global numbers on the shared meshes",
          "[denoisers][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  // The reference implementation's bilateral normal filter, Denoise Type Global, at its
  // defaults, from ../shared/data/README.md; the registry's defaults within 0.05 degrees.
  const struct {
    const char* model;
    double reference;
  } cases[] = {{"Fandisk0.3", 11.192}, {"Block0.4", 18.177}, {"Twelve0.5Impulsive", 14.567}, {"Bunny0.2", 6.503}};
  for (const auto& c : cases) {
    const auto folder = test::shared_data() / "meshes" / c.model;
    TriangleSoup noisy = read_mesh_file(folder / "Noisy.obj").soup;
    const TriangleSoup original = read_mesh_file(folder / "Original.obj").soup;
    denoise_method("bilateral-normal-global").run(noisy.positions, noisy.triangles, {});
    const double delta = mean_normal_angle(noisy, original);
    INFO(c.model << ": delta " << delta << " (reference " << c.reference << ")");
    CHECK(std::abs(delta - c.reference) < 0.05);
  }
}

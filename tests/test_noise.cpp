#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/noise/noise.hpp"
#include "gmnf/noise/random.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {
std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("Gaussian noise along normals of a plane moves only z, with the requested sigma", "[noise]") {
  const TriangleSoup clean = test::grid(100, 0.01);
  TriangleSoup noisy = clean;
  NoiseParams params;
  params.level = 0.5;
  params.seed = 42;
  const NoiseReport report = add_noise(noisy, params);
  CHECK(report.mean_edge_length == Approx(mean_edge_length(clean.positions, clean.triangles)));
  CHECK(report.sigma == Approx(0.5 * report.mean_edge_length));
  CHECK(report.vertices_moved == clean.positions.size());
  double sum2 = 0.0;
  for (std::size_t v = 0; v < clean.positions.size(); ++v) {
    CHECK(noisy.positions[v].x() == clean.positions[v].x());
    CHECK(noisy.positions[v].y() == clean.positions[v].y());
    sum2 += noisy.positions[v].z() * noisy.positions[v].z();
  }
  // 10201 samples: the sample deviation is within a few percent of sigma.
  CHECK(std::sqrt(sum2 / double(clean.positions.size())) == Approx(report.sigma).epsilon(0.05));
  CHECK(noisy.triangles == clean.triangles);
}

TEST_CASE("spread noise keeps its RMS and correlates neighbours, which noise without spread does not", "[noise]") {
  const TriangleSoup clean = test::grid(100, 0.01);
  // The mean over edges of z_a z_b over the mean of z^2: the offsets' correlation between neighbours.
  auto neighbour_correlation = [&](const TriangleSoup& m) {
    double cross = 0.0, square = 0.0;
    std::size_t pairs = 0;
    for (const Triangle& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        cross += m.positions[t[k]].z() * m.positions[t[(k + 1) % 3]].z();
        ++pairs;
      }
    for (const Vec3& p : m.positions) square += p.z() * p.z();
    return (cross / double(pairs)) / (square / double(m.positions.size()));
  };
  auto rms = [&](const TriangleSoup& m) {
    double square = 0.0;
    for (const Vec3& p : m.positions) square += p.z() * p.z();
    return std::sqrt(square / double(m.positions.size()));
  };
  NoiseParams params;
  params.level = 0.5;
  params.seed = 42;
  TriangleSoup independent = clean, spread = clean;
  add_noise(independent, params);
  params.spread = 4;
  const NoiseReport report = add_noise(spread, params);
  CHECK(report.vertices_moved == clean.positions.size());
  CHECK(rms(spread) == Approx(rms(independent)).epsilon(1e-9));  // scaled back to the RMS before the passes
  CHECK(std::abs(neighbour_correlation(independent)) < 0.05);
  CHECK(neighbour_correlation(spread) > 0.6);
  for (std::size_t v = 0; v < clean.positions.size(); ++v) {
    CHECK(spread.positions[v].x() == clean.positions[v].x());  // still along the normals
    CHECK(spread.positions[v].y() == clean.positions[v].y());
  }
  TriangleSoup again = clean;
  add_noise(again, params);
  CHECK(again.positions == spread.positions);  // reproducible
}

TEST_CASE("random-direction noise moves every vertex by |N(0, sigma^2)| in all directions", "[noise]") {
  const TriangleSoup clean = test::grid(60, 0.02);
  TriangleSoup noisy = clean;
  NoiseParams params;
  params.direction = NoiseDirection::Random;
  params.level = 0.2;
  params.seed = 3;
  const NoiseReport report = add_noise(noisy, params);
  CHECK(report.vertices_moved == clean.positions.size());
  Vec3 sum_squares = Vec3::Zero();
  for (std::size_t v = 0; v < clean.positions.size(); ++v) {
    const Vec3 d = noisy.positions[v] - clean.positions[v];
    CHECK(d.norm() > 0.0);
    sum_squares += d.cwiseProduct(d);
  }
  const double n = double(clean.positions.size());
  // Each axis carries a third of the variance.
  for (int k = 0; k < 3; ++k) CHECK(std::sqrt(sum_squares[k] / n) == Approx(report.sigma / std::sqrt(3.0)).epsilon(0.1));
}

TEST_CASE("impulsive noise moves exactly the requested fraction of distinct vertices", "[noise]") {
  const TriangleSoup clean = test::grid(30);
  for (double fraction : {0.0, 0.1, 0.37, 1.0}) {
    TriangleSoup noisy = clean;
    NoiseParams params;
    params.kind = NoiseKind::Impulsive;
    params.fraction = fraction;
    params.level = 1.0;
    params.seed = 11;
    const NoiseReport report = add_noise(noisy, params);
    const auto expected = static_cast<std::size_t>(std::llround(fraction * double(clean.positions.size())));
    std::size_t moved = 0;
    for (std::size_t v = 0; v < clean.positions.size(); ++v) moved += noisy.positions[v] != clean.positions[v];
    CHECK(report.vertices_moved == expected);
    CHECK(moved == expected);
  }
}

TEST_CASE("noise level 0 leaves the mesh as it was", "[noise]") {
  const TriangleSoup clean = test::tetrahedron();
  TriangleSoup noisy = clean;
  NoiseParams params;
  params.level = 0.0;
  add_noise(noisy, params);
  CHECK(noisy.positions == clean.positions);
}

TEST_CASE("noise parameters are validated", "[noise]") {
  TriangleSoup mesh = test::tetrahedron();
  NoiseParams params;
  params.level = -0.1;
  CHECK_THROWS_WITH(add_noise(mesh, params), Catch::Contains("level"));
  params.level = 0.3;
  params.fraction = 1.5;
  CHECK_THROWS_WITH(add_noise(mesh, params), Catch::Contains("fraction"));
  params.fraction = -0.01;
  CHECK_THROWS_WITH(add_noise(mesh, params), Catch::Contains("fraction"));
  params.fraction = 0.1;
  params.spread = -1;
  CHECK_THROWS_WITH(add_noise(mesh, params), Catch::Contains("spread"));
  params.spread = 0;
  TriangleSoup points_only;
  points_only.positions = mesh.positions;
  CHECK_THROWS_WITH(add_noise(points_only, params), Catch::Contains("no edges"));
  TriangleSoup collapsed = mesh;
  for (Vec3& p : collapsed.positions) p = Vec3(1, 2, 3);
  CHECK_THROWS_WITH(add_noise(collapsed, params), Catch::Contains("zero"));
  CHECK(mesh.positions == test::tetrahedron().positions);  // untouched by the failed calls
}

TEST_CASE("the random stream stays in range and is reproducible", "[noise]") {
  RandomStream a(123), b(123), c(124);
  bool differs = false;
  for (int i = 0; i < 10000; ++i) {
    const double u = a.uniform();
    CHECK((u >= 0.0 && u < 1.0));
    CHECK(u == b.uniform());
    differs |= u != c.uniform();
    const std::uint64_t k = a.below(7);
    CHECK(k < 7);
    CHECK(k == b.below(7));
    CHECK(a.unit_vector().norm() == Approx(1.0));
    b.unit_vector();
  }
  CHECK(differs);
}

TEST_CASE("gmnf noise: the same seed gives a byte-identical file", "[noise][cli]") {
  test::TempDir dir;
  write_mesh(test::grid(12), dir / "clean.ply");
  const std::string bin = test::gmnf_binary() + " noise " + (dir / "clean.ply").string() + " ";
  std::string output;
  for (const char* kind : {"gaussian", "impulsive"}) {
    const std::string args = std::string(" --kind ") + kind + " --level 0.4 --fraction 0.2 --direction random";
    REQUIRE(test::run_command(bin + (dir / "a.ply").string() + args + " --seed 18446744073709551615", &output) == 0);
    REQUIRE(test::run_command(bin + (dir / "b.ply").string() + args + " --seed 18446744073709551615", &output) == 0);
    REQUIRE(test::run_command(bin + (dir / "c.ply").string() + args + " --seed 5", &output) == 0);
    const std::string a = file_bytes(dir / "a.ply");
    CHECK(!a.empty());
    CHECK(a == file_bytes(dir / "b.ply"));
    CHECK(a != file_bytes(dir / "c.ply"));
  }
  const MeshFileData noisy = read_mesh_file(dir / "a.ply");
  CHECK(noisy.soup.triangles == test::grid(12).triangles);  // vertex and face order kept

  // Validation errors exit with status 1 and name the reason; usage errors with 2.
  CHECK(test::run_command(bin + (dir / "d.ply").string() + " --level -1", &output) == 1);
  CHECK_THAT(output, Catch::Contains("level"));
  CHECK(test::run_command(bin + (dir / "d.ply").string() + " --kind impulsive --fraction 2", &output) == 1);
  CHECK_THAT(output, Catch::Contains("fraction"));
  CHECK(test::run_command(bin + (dir / "d.ply").string() + " --kind shaky", &output) == 2);
  CHECK(!std::filesystem::exists(dir / "d.ply"));
  // Never over its input.
  CHECK(test::run_command(bin + (dir / "clean.ply").string(), &output) == 1);
}

// modules/pcl: PCL types in and out, the guided filter on a pcl::PolygonMesh,
// and the tutorial-style example (greedy projection, then gmnf) on a generated scan.
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>

#include <catch2/catch.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/pcl/pcl.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {

TriangleSoup noisy_cube() {
  TriangleSoup soup = test::cube(6);
  test::jitter(soup, 0.02, 7);
  // Float-exact positions, so that PCL's single precision loses nothing
  // afterwards: one pass through pcl::PolygonMesh rounds them.
  const TriangleSoup rounded = to_soup(to_polygon_mesh(soup));
  REQUIRE(rounded.positions.size() == soup.positions.size());
  for (std::size_t i = 0; i < soup.positions.size(); ++i)
    REQUIRE((rounded.positions[i] - soup.positions[i]).norm() <= 1e-7 * soup.positions[i].norm());
  return rounded;
}

}  // namespace

TEST_CASE("pcl: a mesh survives the round trip through pcl::PolygonMesh", "[pcl]") {
  const TriangleSoup soup = noisy_cube();
  const pcl::PolygonMesh pm = to_polygon_mesh(make_mesh(soup));
  REQUIRE(pm.polygons.size() == soup.triangles.size());
  REQUIRE(static_cast<std::size_t>(pm.cloud.width) * pm.cloud.height == soup.positions.size());
  const TriangleSoup back = to_soup(pm);
  REQUIRE(back.positions.size() == soup.positions.size());
  for (std::size_t i = 0; i < soup.positions.size(); ++i) {
    INFO("vertex " << i << ": " << (back.positions[i] - soup.positions[i]).transpose());
    CHECK(back.positions[i] == soup.positions[i]);
  }
  CHECK(back.triangles == soup.triangles);
  FaceInsertionReport report;
  const Mesh mesh = to_mesh(pm, &report);
  CHECK(mesh.n_faces() == soup.triangles.size());
  CHECK(report.faces_lost() == 0);
}

TEST_CASE("pcl: double-precision vertex clouds are read as they are", "[pcl]") {
  pcl::PointCloud<pcl::PointXYZ> xyz;  // only for the layout; then rewritten as float64 fields
  pcl::PolygonMesh pm;
  pm.cloud.width = 3;
  pm.cloud.height = 1;
  pm.cloud.point_step = 24;
  pm.cloud.row_step = 72;
  for (int axis = 0; axis < 3; ++axis) {
    pcl::PCLPointField f;
    f.name = std::string(1, "xyz"[axis]);
    f.offset = 8 * axis;
    f.datatype = pcl::PCLPointField::FLOAT64;
    f.count = 1;
    pm.cloud.fields.push_back(f);
  }
  const double values[9] = {0.1, 0.2, 0.3, 1.1, 0.2, 0.3, 0.1, 1.2, 0.3};
  pm.cloud.data.resize(sizeof values);
  std::memcpy(pm.cloud.data.data(), values, sizeof values);
  pcl::Vertices t;
  t.vertices = {0, 1, 2};
  pm.polygons.push_back(t);
  const TriangleSoup soup = to_soup(pm);
  REQUIRE(soup.positions.size() == 3);
  CHECK(soup.positions[1] == Vec3(1.1, 0.2, 0.3));  // not rounded to float
}

TEST_CASE("pcl: bad PCL meshes give gmnf::Error naming the problem", "[pcl]") {
  pcl::PolygonMesh pm = to_polygon_mesh(test::tetrahedron());
  SECTION("a quad") {
    pm.polygons[2].vertices.push_back(3);
    CHECK_THROWS_WITH(to_soup(pm), Catch::Contains("polygon 2 has 4 vertices"));
  }
  SECTION("an index out of range") {
    pm.polygons[1].vertices[2] = 9;
    CHECK_THROWS_WITH(to_soup(pm), Catch::Contains("polygon 1 refers to vertex 9 of 4"));
  }
  SECTION("a negative index") {
    pm.polygons[0].vertices[0] = -1;
    CHECK_THROWS_AS(to_mesh(pm), Error);
  }
  SECTION("no z field") {
    pm.cloud.fields.pop_back();
    CHECK_THROWS_WITH(to_soup(pm), Catch::Contains("no 'z' field"));
  }
  SECTION("data shorter than the header says") {
    pm.cloud.data.resize(pm.cloud.data.size() - 1);
    CHECK_THROWS_WITH(to_soup(pm), Catch::Contains("shorter"));
  }
}

TEST_CASE("pcl: clouds in and out keep points, normals, organization and viewpoint", "[pcl]") {
  pcl::PointCloud<pcl::PointNormal> in;
  in.width = 3;
  in.height = 2;
  for (int i = 0; i < 6; ++i) {
    pcl::PointNormal p;
    p.x = 0.5f * i;
    p.y = 1.0f - i;
    p.z = 2.0f;
    p.normal_x = 0;
    p.normal_y = 0;
    p.normal_z = (i % 2) ? 1.0f : -1.0f;
    in.push_back(p);
  }
  in.width = 3;
  in.height = 2;
  in.sensor_origin_ = Eigen::Vector4f(1, 2, 3, 0);
  const PointCloud cloud = to_point_cloud(in);
  REQUIRE(cloud.size() == 6);
  CHECK(cloud.organized());
  CHECK(cloud.width == 3);
  CHECK(cloud.has_viewpoint);
  CHECK(cloud.viewpoint.origin == Vec3(1, 2, 3));
  REQUIRE(cloud.has_normals());
  CHECK(cloud.normals[3] == Vec3(0, 0, 1));
  CHECK(cloud.points[4] == Vec3(2.0, -3.0, 2.0));

  const pcl::PointCloud<pcl::PointNormal> out = to_pcl_point_normal(cloud);
  REQUIRE(out.size() == 6);
  CHECK(out.height == 2);
  CHECK(out.sensor_origin_.head<3>() == Eigen::Vector3f(1, 2, 3));
  CHECK(out[5].normal_z == 1.0f);
  CHECK(out[5].x == in[5].x);

  const pcl::PointCloud<pcl::PointXYZ> xyz = to_pcl_xyz(cloud);
  CHECK(to_point_cloud(xyz).points == cloud.points);
  CHECK_FALSE(to_point_cloud(pcl::PointCloud<pcl::PointXYZ>()).has_viewpoint);  // PCL's default pose

  PointCloud no_normals = cloud;
  no_normals.normals.clear();
  CHECK_THROWS_WITH(to_pcl_point_normal(no_normals), Catch::Contains("0 normals for 6 points"));
}

TEST_CASE("pcl: guided_filter on a PolygonMesh equals the filter on plain arrays, other fields kept", "[pcl]") {
  const TriangleSoup soup = noisy_cube();
  // A vertex cloud with colours: x y z, then rgb, as pcl::PointXYZRGB.
  pcl::PointCloud<pcl::PointXYZRGB> coloured;
  for (std::size_t i = 0; i < soup.positions.size(); ++i) {
    pcl::PointXYZRGB p;
    p.x = static_cast<float>(soup.positions[i].x());
    p.y = static_cast<float>(soup.positions[i].y());
    p.z = static_cast<float>(soup.positions[i].z());
    p.r = static_cast<std::uint8_t>(i % 256);
    p.g = 7;
    p.b = 200;
    coloured.push_back(p);
  }
  pcl::PolygonMesh pm = to_polygon_mesh(soup);
  pcl::toPCLPointCloud2(coloured, pm.cloud);

  GuidedFilterParams params;
  params.normal_iterations = 5;
  params.threads = 1;
  std::vector<Vec3> expected = soup.positions;
  guided_filter(expected, soup.triangles, params);
  const FilterReport report = guided_filter(pm, params);
  CHECK(report.normal_iterations_run == 5);

  pcl::PointCloud<pcl::PointXYZRGB> result;
  pcl::fromPCLPointCloud2(pm.cloud, result);
  REQUIRE(result.size() == soup.positions.size());
  double moved = 0;
  for (std::size_t i = 0; i < result.size(); ++i) {
    const Vec3 got(result[i].x, result[i].y, result[i].z);
    CHECK((got - expected[i]).norm() <= 1e-6 * (1 + expected[i].norm()));  // float rounding only
    moved = std::max(moved, (got - soup.positions[i]).norm());
    CHECK(int(result[i].r) == int(i % 256));
    CHECK(int(result[i].b) == 200);
  }
  CHECK(moved > 1e-3);  // it did filter
  CHECK(pm.polygons.size() == soup.triangles.size());
}

TEST_CASE("pcl: a failing filter leaves the PolygonMesh unchanged", "[pcl]") {
  pcl::PolygonMesh pm = to_polygon_mesh(noisy_cube());
  const std::vector<std::uint8_t> before = pm.cloud.data;
  GuidedFilterParams params;
  params.sigma_r = -1;
  CHECK_THROWS_AS(guided_filter(pm, params), Error);
  CHECK(pm.cloud.data == before);
}

TEST_CASE("pcl: the greedy projection example runs on a generated scan", "[pcl][example]") {
  test::TempDir dir;
  const std::string scan = (dir / "scan.pcd").string(), out = (dir / "denoised.ply").string();
  std::string output;
  REQUIRE(test::run_command(test::gmnf_binary() + " generate fandisk " + scan +
                                " --faces 2000 --scan viewpoint --points 3000 --noise 0.002 --seed 3",
                            &output) == 0);
  const std::string example = std::string(GMNF_BINARY_DIR) + "/examples/gmnf_pcl_example";
  REQUIRE(test::run_command(example + " " + scan + " " + out, &output) == 0);
  INFO(output);
  CHECK_THAT(output, Catch::Contains("points 3000, triangles"));
  CHECK_THAT(output, Catch::Contains("10 iterations"));
  const MeshReadResult mesh = read_mesh(out);
  CHECK(mesh.mesh.n_faces() > 2000);
}

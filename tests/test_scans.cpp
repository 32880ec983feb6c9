// Scans done right: viewpoint semantics, outward orientation, folds, holes,
// and the metrics scans need (closest correspondence, undefined values).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/filter/boundary_drift.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/generate/scan.hpp"
#include "gmnf/generate/shapes.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/mesh_soup_io.hpp"
#include "gmnf/metrics/evaluate.hpp"
#include "gmnf/triangulate/mesh_repair.hpp"
#include "gmnf/triangulate/outward_orientation.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ascii_pcd(const std::string& viewpoint_line, int width = 3, int height = 1) {
  std::string text = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                     std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\n" + viewpoint_line +
                     "POINTS " + std::to_string(width * height) + "\nDATA ascii\n";
  for (int i = 0; i < width * height; ++i) text += std::to_string(i) + " " + std::to_string(i % 2) + " 1\n";
  return text;
}

/// Faces of `mesh` whose normal points against the truth face closest to their centroid.
std::size_t inward_faces(const TriangleSoup& mesh, const TriangleSoup& truth) {
  EvaluationParams p;
  p.correspondence = Correspondence::Closest;
  return evaluate(mesh, truth, p).flipped_faces;
}

/// One label per face: all faces in component 0.
std::vector<int> one_component(const TriangleSoup& soup) { return std::vector<int>(soup.triangles.size(), 0); }

void reverse_all(TriangleSoup& soup) {
  for (Triangle& t : soup.triangles) std::swap(t[1], t[2]);
}

/// Two components in one soup: `first` (label 0), then `second` (label 1) moved by `offset`.
struct TwoParts {
  TriangleSoup soup;
  std::vector<int> labels;
  int second_base = 0;          // index of the second part's first vertex
  std::size_t first_faces = 0;  // the second part's faces follow these
};
TwoParts two_parts(const TriangleSoup& first, const TriangleSoup& second, const Vec3& offset) {
  TwoParts parts{first, {}, static_cast<int>(first.positions.size()), first.triangles.size()};
  for (const Vec3& p : second.positions) parts.soup.positions.push_back(p + offset);
  for (const Triangle& t : second.triangles)
    parts.soup.triangles.push_back({t[0] + parts.second_base, t[1] + parts.second_base, t[2] + parts.second_base});
  parts.labels.assign(parts.soup.triangles.size(), 0);
  for (std::size_t f = parts.first_faces; f < parts.labels.size(); ++f) parts.labels[f] = 1;
  return parts;
}

}  // namespace

TEST_CASE("PCL's default VIEWPOINT line is read as no viewpoint, a real one as stated", "[scans][io]") {
  test::TempDir dir;
  write_text(dir / "default.pcd", ascii_pcd("VIEWPOINT 0 0 0 1 0 0 0\n"));
  write_text(dir / "real.pcd", ascii_pcd("VIEWPOINT 0.5 -2 3 1 0 0 0\n"));
  write_text(dir / "rotated.pcd", ascii_pcd("VIEWPOINT 0 0 0 0 1 0 0\n"));
  write_text(dir / "none.pcd", ascii_pcd(""));
  const PointCloud by_default = read_cloud(dir / "default.pcd");
  CHECK_FALSE(by_default.has_viewpoint);
  CHECK(by_default.default_viewpoint_line);
  CHECK_FALSE(sensor_position(by_default).has_value());
  const PointCloud real = read_cloud(dir / "real.pcd");
  CHECK(real.has_viewpoint);
  CHECK_FALSE(real.default_viewpoint_line);
  REQUIRE(sensor_position(real).has_value());
  CHECK(sensor_position(real)->isApprox(Vec3(0.5, -2, 3)));
  CHECK(read_cloud(dir / "rotated.pcd").has_viewpoint);  // a rotation alone is stated too
  const PointCloud none = read_cloud(dir / "none.pcd");
  CHECK_FALSE(none.has_viewpoint);
  CHECK_FALSE(none.default_viewpoint_line);

  std::string out;
  REQUIRE(test::run_command(test::gmnf_binary() + " info " + (dir / "default.pcd").string(), &out) == 0);
  CHECK(out.find("viewpoint          default (not used)") != std::string::npos);
  REQUIRE(test::run_command(test::gmnf_binary() + " info --json " + (dir / "real.pcd").string(), &out) == 0);
  CHECK(nlohmann::json::parse(out)["viewpoint"] == "stated");
}

TEST_CASE("binary PCD data that starts with a carriage-return byte is data, not a header line", "[scans][io]") {
  // 0x0d 0x5d 0x5a 0x3f is the float 0.8530... (little-endian); our own
  // writer produced such files, and the reader refused them.
  test::TempDir dir;
  std::string bytes = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n";
  bytes += std::string("\x0d\x5d\x5a\x3f", 4) + std::string(8, '\0');
  write_text(dir / "cr.pcd", bytes);
  const PointCloud cloud = read_cloud(dir / "cr.pcd");
  REQUIRE(cloud.size() == 1);
  CHECK(cloud.points[0].x() == Approx(0.853).epsilon(1e-3));
  // Blanks then a keyword still read as a header line PCL would parse.
  write_text(dir / "kw.pcd", bytes.substr(0, bytes.size() - 12) + "\r\tFIELDS a\n" + std::string(12, '\0'));
  CHECK_THROWS_WITH(read_cloud(dir / "kw.pcd"), Catch::Contains("starts like a header line"));
}

TEST_CASE("an organized cloud's sensor is at its origin, also after non-finite points are dropped", "[scans]") {
  PointCloud grid;
  grid.width = 2;
  grid.height = 2;
  grid.points = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1), Vec3::Constant(NAN)};
  REQUIRE(sensor_position(grid).has_value());
  CHECK(*sensor_position(grid) == Vec3::Zero());
  const PointCloud kept = select_points(grid, {1, 1, 1, 0});
  CHECK(kept.size() == 3);
  CHECK_FALSE(kept.organized());
  CHECK(kept.has_viewpoint);
  CHECK(kept.viewpoint.origin == Vec3::Zero());
  PointCloud loose = grid;
  loose.height = 1;
  loose.width = 4;
  CHECK_FALSE(sensor_position(loose).has_value());
  CHECK_FALSE(select_points(loose, {1, 1, 1, 0}).has_viewpoint);
}

TEST_CASE("a uniform scan of a closed shape saved as PCD comes out facing outwards", "[scans][triangulate]") {
  // The PCD writer emits the default VIEWPOINT line, as PCL's does: it must not
  // turn every normal towards the origin inside the shape.
  for (const Shape shape : {Shape::Fandisk, Shape::Block}) {
    const TriangleSoup truth = make_shape(shape, 20000);
    ScanParams sp;
    sp.points = 8000;
    sp.seed = 3;
    sp.noise = 0.001;
    test::TempDir dir;
    write_cloud(simulate_scan(truth, sp), dir / "scan.pcd");
    const PointCloud cloud = read_cloud(dir / "scan.pcd");
    REQUIRE(cloud.default_viewpoint_line);
    const TriangulateResult result = triangulate(cloud);
    CHECK(result.report.orientation == "outward");
    const TriangleSoup mesh = to_soup(result.mesh);
    const std::size_t inward = inward_faces(mesh, truth);
    INFO(shape_name(shape) << ": " << inward << " of " << mesh.triangles.size() << " faces inward");
    CHECK(static_cast<double>(inward) <= 0.01 * static_cast<double>(mesh.triangles.size()));
  }
}

TEST_CASE("a noise-free scan of a plate three spacings thick comes out with both sides facing out", "[scans][triangulate]") {
  // A 2 x 2 x 0.08 box, 8,000 points (mean spacing about 0.03). Neighbours
  // across the plate have parallel normals, so propagation by 1 - |n_i . n_j|
  // alone carried one side's sign to the other (848 to 1,782 faces inwards of
  // 7,500 to 7,800 for these seeds), and greedy projection, not trusting the
  // signs, bridged the two sides.
  TriangleSoup plate = make_shape(Shape::Cube, 5000);
  for (Vec3& p : plate.positions) p.z() *= 0.04;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    ScanParams sp;
    sp.points = 8000;
    sp.seed = seed;
    const TriangleSoup mesh = to_soup(triangulate(simulate_scan(plate, sp)).mesh);
    const std::size_t inward = inward_faces(mesh, plate);
    INFO("seed " << seed << ": " << inward << " of " << mesh.triangles.size() << " faces inward");
    CHECK(static_cast<double>(inward) <= 0.01 * static_cast<double>(mesh.triangles.size()));
    CHECK(mesh.triangles.size() >= 10000);  // 2 x 8,000 for a closed surface, less the holes
  }
}

TEST_CASE("orient_components_outward: each rule turns an inverted component outwards", "[scans][triangulate]") {
  SECTION("closed: the signed volume") {
    TriangleSoup cube = test::cube(4);
    reverse_all(cube);
    const OutwardOrientationReport r = orient_components_outward(cube.positions, cube.triangles, one_component(cube));
    CHECK(r.by_signed_volume == 1);
    CHECK(r.components_reversed == 1);
    CHECK(r.faces_reversed == cube.triangles.size());
    CHECK(inward_faces(cube, test::cube(4)) == 0);
  }
  SECTION("open inside a closed surface: ray parity") {
    // A cube with one face of its grid missing is open, but encloses its inside.
    TriangleSoup cube = test::cube(4);
    const TriangleSoup truth = cube;
    cube.triangles.pop_back();
    reverse_all(cube);
    const OutwardOrientationReport r = orient_components_outward(cube.positions, cube.triangles, one_component(cube));
    CHECK(r.by_ray_parity == 1);
    CHECK(r.components_reversed == 1);
    CHECK(inward_faces(cube, truth) == 0);
  }
  SECTION("an open cap that nothing encloses: away from its centroid") {
    TriangleSoup cap = test::grid(8, 0.25);
    for (Vec3& p : cap.positions) p.z() = -0.3 * ((p.x() - 1.0) * (p.x() - 1.0) + (p.y() - 1.0) * (p.y() - 1.0));
    // The grid's faces point to +z, the outside of this cap (it bulges up).
    const TriangleSoup truth = cap;
    reverse_all(cap);
    const OutwardOrientationReport r = orient_components_outward(cap.positions, cap.triangles, one_component(cap));
    CHECK(r.by_centroid == 1);
    CHECK(inward_faces(cap, truth) == 0);
  }
  SECTION("in an open view, a sliver's rays do not decide the sheet they cross") {
    // The cap above (a view of a convex object: the rays from it cross
    // nothing) and, over it, a 128-face sliver facing down at it: its rays
    // along its normal cross the cap once, a parity majority for "inward"
    // that says nothing, since nothing encloses. Before the group's share of
    // decisive rays was asked for, that majority reversed the sliver and,
    // through the group, the cap (all 128 faces of it).
    TriangleSoup cap_truth = test::grid(8, 0.25);
    for (Vec3& p : cap_truth.positions) p.z() = -0.3 * ((p.x() - 1.0) * (p.x() - 1.0) + (p.y() - 1.0) * (p.y() - 1.0));
    TriangleSoup sliver = test::grid(8, 0.05);
    reverse_all(sliver);  // facing -z, down at the cap
    TwoParts scene = two_parts(cap_truth, sliver, Vec3(0.8, 0.8, 0.5));
    const OutwardOrientationReport r = orient_components_outward(scene.soup.positions, scene.soup.triangles, scene.labels);
    CHECK(r.by_ray_parity == 0);
    CHECK(r.by_centroid == 1);
    CHECK(r.components_reversed == 0);
    TriangleSoup cap = scene.soup;
    cap.triangles.resize(scene.first_faces);
    cap.positions.resize(cap_truth.positions.size());
    CHECK(inward_faces(cap, cap_truth) == 0);
  }
  SECTION("a large open patch follows its group only when the decided area is at least its own") {
    // One group: a closed cube of area 96 (decided by its volume, kept) and,
    // far from it, an inverted cap of area about 256 that no ray decides.
    // The cube's sign says nothing about the cap's: the centroid rule turns
    // the cap outwards. Following the group kept it inverted.
    TriangleSoup cap = test::grid(16, 1.0);
    for (Vec3& p : cap.positions) p.z() = -0.02 * ((p.x() - 8) * (p.x() - 8) + (p.y() - 8) * (p.y() - 8));
    const TriangleSoup cap_truth = cap;  // facing +z, the outside of the bulge
    reverse_all(cap);
    TwoParts scene = two_parts(test::cube(4), cap, Vec3(20, 0, 0));
    const OutwardOrientationReport r = orient_components_outward(scene.soup.positions, scene.soup.triangles, scene.labels);
    CHECK(r.by_signed_volume == 1);
    CHECK(r.by_centroid == 1);
    CHECK(r.components_reversed == 1);
    TriangleSoup cap_result;
    for (std::size_t v = static_cast<std::size_t>(scene.second_base); v < scene.soup.positions.size(); ++v)
      cap_result.positions.push_back(scene.soup.positions[v] - Vec3(20, 0, 0));
    for (std::size_t f = scene.first_faces; f < scene.soup.triangles.size(); ++f) {
      const Triangle& t = scene.soup.triangles[f];
      cap_result.triangles.push_back({t[0] - scene.second_base, t[1] - scene.second_base, t[2] - scene.second_base});
    }
    CHECK(inward_faces(cap_result, cap_truth) == 0);
  }
  SECTION("small components follow the decided ones of their group") {
    TriangleSoup cube = test::cube(4);
    const std::size_t main_faces = cube.triangles.size();
    // A 2-face flake beside the cube, given as inverted as the cube.
    const int base = static_cast<int>(cube.positions.size());
    for (const Vec3& p : {Vec3(5, 0, 0), Vec3(6, 0, 0), Vec3(6, 1, 0), Vec3(5, 1, 0)}) cube.positions.push_back(p);
    cube.triangles.push_back({base, base + 1, base + 2});
    cube.triangles.push_back({base, base + 2, base + 3});
    reverse_all(cube);
    std::vector<int> labels(cube.triangles.size(), 0);
    labels[main_faces] = labels[main_faces + 1] = 1;
    const OutwardOrientationReport r = orient_components_outward(cube.positions, cube.triangles, labels);
    CHECK(r.by_signed_volume == 1);
    CHECK(r.by_group == 1);
    CHECK(r.components_reversed == 2);
    CHECK(triangle_normal(cube.positions[cube.triangles.back()[0]], cube.positions[cube.triangles.back()[1]],
                          cube.positions[cube.triangles.back()[2]])
              .z() > 0.99);
  }
}

TEST_CASE("find_folded_faces marks a face turned over and its partner, nothing on a clean surface", "[scans]") {
  TriangleSoup grid = test::grid(6, 1.0);
  const std::vector<int> labels = one_component(grid);
  std::vector<Vec3> up(grid.positions.size(), Vec3::UnitZ());
  for (char f : find_folded_faces(grid.positions, grid.triangles, up, labels)) REQUIRE(f == 0);

  // Move one interior vertex far across its neighbours: its faces fold over.
  const int moved = 2 * 7 + 2;  // vertex (2, 2) of the 7 x 7
  grid.positions[moved] += Vec3(2.6, 2.6, 0.0);
  const std::vector<char> folded = find_folded_faces(grid.positions, grid.triangles, up, labels);
  std::size_t count = 0, partners = 0;
  for (std::size_t f = 0; f < folded.size(); ++f) {
    const Vec3 n = triangle_normal(grid.positions[grid.triangles[f][0]], grid.positions[grid.triangles[f][1]],
                                   grid.positions[grid.triangles[f][2]]);
    if (n.z() < 0.0) CHECK((folded[f] & kFoldedAgainstPoints));  // every turned-over face is found
    count += folded[f] != 0;
    partners += folded[f] == kFoldPartner;
  }
  CHECK(partners > 0);  // faces in line with the grid that a folded one lies over
  CHECK(count > 0);
  CHECK(count < 16);  // the fold and its partners, not the whole grid
  CHECK_THROWS_AS(find_folded_faces(grid.positions, grid.triangles, up, labels, 200.0), Error);
}

TEST_CASE("find_folded_faces: the test against the point normals has its own, lower angle", "[scans]") {
  // A flat grid whose faces all agree with their neighbours; the point
  // normals of one face's three corners lean 85 degrees away. Only that face
  // is more than 80 degrees from its corners' mean normal (a neighbour shares
  // at most two of them: about 60 degrees).
  const TriangleSoup grid = test::grid(6, 1.0);
  const std::vector<int> labels = one_component(grid);
  std::vector<Vec3> normals(grid.positions.size(), Vec3::UnitZ());
  const std::size_t leaning = 12;
  const double tilt = 85.0 * 3.14159265358979323846 / 180.0;
  for (int v : grid.triangles[leaning]) normals[static_cast<std::size_t>(v)] = Vec3(std::sin(tilt), 0.0, std::cos(tilt));
  auto marked = [&](const std::vector<char>& folded) {
    std::vector<std::size_t> faces;
    for (std::size_t f = 0; f < folded.size(); ++f)
      if (folded[f]) faces.push_back(f);
    return faces;
  };
  CHECK(marked(find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0, 90.0)).empty());
  CHECK(marked(find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0)) ==
        std::vector<std::size_t>{leaning});  // the default point fold angle, 80
  // Capped at the fold angle, as the rule caps it; outside [0, 180]: an error.
  CHECK(find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0, 170.0) ==
        find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0, 90.0));
  CHECK_THROWS_AS(find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0, -1.0), Error);
  CHECK_THROWS_AS(find_folded_faces(grid.positions, grid.triangles, normals, labels, 90.0, 181.0), Error);
  // Through the rule, as triangulate() calls it: the fold angle fixed at 90,
  // the point normals' test at the default 80, or at 90 when asked.
  FoldAngleRule rule;
  rule.fold_angle_min = 90.0;
  FoldAngleChoice choice;
  const std::vector<char> by_rule = find_folded_faces(grid.positions, grid.triangles, normals, labels, rule, &choice);
  CHECK(choice.fold_angle_used == 90.0);
  CHECK(choice.point_fold_angle_used == 80.0);
  CHECK(marked(by_rule) == std::vector<std::size_t>{leaning});
  CHECK(by_rule[leaning] == kFoldedAgainstPoints);
  rule.point_fold_angle = 90.0;
  CHECK(marked(find_folded_faces(grid.positions, grid.triangles, normals, labels, rule)).empty());
  // Never above the fold angle: on a clean surface the rule's angle is 60.
  CHECK(choose_fold_angle(grid.positions, grid.triangles).point_fold_angle_used == 60.0);
  for (const double bad : {200.0, -1.0}) {
    rule.point_fold_angle = bad;
    CHECK_THROWS_AS(choose_fold_angle(grid.positions, grid.triangles, rule), Error);
  }
}

TEST_CASE("fill_holes closes small holes in the orientation of their neighbours and leaves the rest", "[scans]") {
  TriangleSoup grid = test::grid(8, 1.0);
  // Two holes: one interior face, and a 4 x 4 vertex patch (18 faces, 12 edges around it).
  std::set<std::size_t> removed = {18};  // a face of the cell (1, 1)
  const std::size_t faces_before = grid.triangles.size();
  for (std::size_t f = 0; f < grid.triangles.size(); ++f) {
    const Vec3 c = (grid.positions[grid.triangles[f][0]] + grid.positions[grid.triangles[f][1]] +
                    grid.positions[grid.triangles[f][2]]) /
                   3.0;
    if (c.x() > 3.0 && c.x() < 6.0 && c.y() > 3.0 && c.y() < 6.0) removed.insert(f);
  }
  TriangleSoup holed = grid;
  holed.triangles.clear();
  for (std::size_t f = 0; f < grid.triangles.size(); ++f)
    if (!removed.count(f)) holed.triangles.push_back(grid.triangles[f]);
  Mesh mesh = make_mesh(holed);
  REQUIRE(count_boundary_loops(mesh) == 3);  // the outer boundary and two holes

  SECTION("up to 12 edges: both holes") {
    const HoleFillReport r = fill_holes(mesh, 12);
    CHECK(r.boundary_loops == 3);
    CHECK(r.holes_filled == 2);
    CHECK(r.holes_too_large == 1);  // the outer boundary (32 edges)
    CHECK(count_boundary_loops(mesh) == 1);
    // A hole of b edges and no vertex inside takes b - 2 triangles: 1 and 10 here, for 1 and 18 removed.
    CHECK(mesh.n_faces() == faces_before - 19 + 1 + 10);
    for (const Vec3& n : face_normals(positions(mesh), to_soup(mesh).triangles)) REQUIRE(n.z() > 0.99);
  }
  SECTION("up to 11 edges: only the single face") {
    const HoleFillReport r = fill_holes(mesh, 11);
    CHECK(r.holes_filled == 1);
    CHECK(r.faces_added == 1);
    CHECK(count_boundary_loops(mesh) == 2);
  }
  SECTION("0: none") {
    CHECK(fill_holes(mesh, 0).holes_filled == 0);
    CHECK(count_boundary_loops(mesh) == 3);
  }
}

TEST_CASE("fill_holes follows a ridge across a hole: least largest dihedral angle, not the loop's mean plane", "[scans]") {
  // A roof: two planes meeting at 53 degrees along the ridge y = 0
  // (z = 1 - |y| / 2), a 9 x 9 vertex grid over [-4, 4]^2. The hole is the
  // 2 x 4 cells around the ridge's middle (16 faces; the three vertices on
  // x = 0 inside it lose their faces): 12 loop edges whose corners lie on
  // both planes. Only the triangulation that draws the ridge through the
  // loop's two ridge corners keeps every angle at the ridge's; any face
  // across it is bent against its neighbours on both sides.
  TriangleSoup roof;
  const int n = 9;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i - 4.0, y = j - 4.0;
      roof.positions.emplace_back(x, y, 1.0 - 0.5 * std::abs(y));
    }
  auto id = [&](int i, int j) { return j * n + i; };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const double cx = i + 0.5 - 4.0, cy = j + 0.5 - 4.0;
      if (std::abs(cx) < 1.0 && std::abs(cy) < 2.0) continue;  // the hole
      roof.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      roof.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  Mesh mesh = make_mesh(roof);  // the hole's centre vertex (0, 0, 1) has no face and is left out
  REQUIRE(count_boundary_loops(mesh) == 2);
  const HoleFillReport r = fill_holes(mesh, 12);
  CHECK(r.holes_filled == 1);
  CHECK(count_boundary_loops(mesh) == 1);
  const TriangleSoup filled = to_soup(mesh);
  const Vec3 below = Vec3(0, -0.5, 1).normalized(), above = Vec3(0, 0.5, 1).normalized();  // y < 0 and y > 0
  for (const Vec3& normal : face_normals(filled.positions, filled.triangles)) {
    INFO(normal.transpose());
    CHECK(std::max(normal.dot(below), normal.dot(above)) > 1.0 - 1e-9);
  }
}

TEST_CASE("fill_holes closes a loop longer than the exact filler's across a ridge (Liepa's cubic recursion)", "[scans]") {
  // A roof z = 1 - |y| / 2 (two planes meeting at 53 degrees along y = 0) on
  // a grid over [-w, w] x [-h, h], and a hole of 36 loop edges, more than the
  // 30 of the exact filler: 16 x 2 cells along the ridge, or 2 x 16 across it.
  // The best weight keeps every dihedral angle within the ridge's, and no
  // face turns over (along the ridge the exact filler too leaves a few faces
  // across it, where they have less area than faces in the planes).
  auto check = [](int w, int h, double half_x, double half_y) {
    TriangleSoup roof;
    const int nx = 2 * w + 1, ny = 2 * h + 1;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        roof.positions.emplace_back(i - double(w), j - double(h), 1.0 - 0.5 * std::abs(j - double(h)));
    auto id = [&](int i, int j) { return j * nx + i; };
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const double cx = i + 0.5 - w, cy = j + 0.5 - h;
        if (std::abs(cx) < half_x && std::abs(cy) < half_y) continue;  // the hole
        roof.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        roof.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    Mesh mesh = make_mesh(roof);  // the vertices inside the hole have no face and are left out
    REQUIRE(count_boundary_loops(mesh) == 2);
    const std::size_t faces_before = mesh.n_faces();
    CHECK(fill_holes(mesh, 35).holes_too_large == 2);  // 36 edges: too many
    const HoleFillReport r = fill_holes(mesh, 36);
    CHECK(r.holes_filled == 1);
    CHECK(count_boundary_loops(mesh) == 1);
    CHECK(mesh.n_faces() == faces_before + 34);  // 36 loop edges, no vertex inside: 34 triangles
    const TriangleSoup filled = to_soup(mesh);
    const std::vector<Vec3> normals = face_normals(filled.positions, filled.triangles);
    const double ridge_cos = Vec3(0, -0.5, 1).normalized().dot(Vec3(0, 0.5, 1).normalized());
    std::map<std::pair<int, int>, std::vector<std::size_t>> faces_of_edge;
    for (std::size_t f = 0; f < filled.triangles.size(); ++f) {
      REQUIRE(normals[f].z() > 0.0);  // nothing turned over
      for (int c = 0; c < 3; ++c) {
        const int a = filled.triangles[f][c], b = filled.triangles[f][(c + 1) % 3];
        faces_of_edge[{std::min(a, b), std::max(a, b)}].push_back(f);
      }
    }
    double smallest_cos = 1.0;
    for (const auto& [edge, faces] : faces_of_edge)
      if (faces.size() == 2) smallest_cos = std::min(smallest_cos, normals[faces[0]].dot(normals[faces[1]]));
    CHECK(smallest_cos >= ridge_cos - 1e-9);
  };
  SECTION("along the ridge") { check(10, 4, 8.0, 1.0); }
  SECTION("across the ridge") { check(4, 10, 1.0, 8.0); }
}

TEST_CASE("fill_holes closes a long saddle-shaped loop smoothly (the cubic recursion counts the angles between new faces)", "[scans]") {
  // An annulus of 36 x 3 quads around a hole of 36 loop edges, everything on
  // the saddle z = 0.3 r^2 cos(2 theta) / r_hole (r_hole = 6): a loop that no
  // plane holds, longer than the exact filler's 30. Least area alone would
  // take any triangulation across the saddle's two dips; counting the angles
  // between new faces keeps them small.
  TriangleSoup ring;
  const int around = 36, rings = 4;
  const double r_hole = 6.0;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      const double t = 2.0 * M_PI * i / around, r = r_hole + j;
      ring.positions.emplace_back(r * std::cos(t), r * std::sin(t), 0.3 * r * r * std::cos(2.0 * t) / r_hole);
    }
  auto id = [&](int i, int j) { return j * around + (i % around); };
  for (int j = 0; j + 1 < rings; ++j)
    for (int i = 0; i < around; ++i) {
      ring.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      ring.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  Mesh mesh = make_mesh(ring);
  REQUIRE(count_boundary_loops(mesh) == 2);
  // The outer loop has 36 edges too; it runs the other way round than the
  // faces along it and is refused.
  const HoleFillReport r = fill_holes(mesh, 36);
  REQUIRE(r.holes_filled == 1);
  REQUIRE(r.holes_refused == 1);
  const TriangleSoup filled = to_soup(mesh);
  const std::vector<Vec3> normals = face_normals(filled.positions, filled.triangles);
  std::map<std::pair<int, int>, std::vector<std::size_t>> faces_of_edge;
  for (std::size_t f = ring.triangles.size(); f < filled.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = filled.triangles[f][c], b = filled.triangles[f][(c + 1) % 3];
      faces_of_edge[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  double smallest_cos = 1.0;  // between two new faces
  for (const auto& [edge, faces] : faces_of_edge)
    if (faces.size() == 2) smallest_cos = std::min(smallest_cos, normals[faces[0]].dot(normals[faces[1]]));
  // Measured: 30.5 degrees at most (cos 0.862); 60.9 (cos 0.487) without
  // the angles between new faces; the exact filler, allowed this loop: 25.5.
  CHECK(smallest_cos > std::cos(40.0 * M_PI / 180.0));
}

namespace {
// 1 - cos of the angle between two area normals: the cost fill_holes minimises.
double bend(const Vec3& a, const Vec3& b) { return 1.0 - a.normalized().dot(b.normalized()); }

// Brute force over every triangulation of the polygon first..last (loop
// indices): the smallest largest bend, given the normal on the far side of
// the polygon's closing edge (first, last). `outside[i]` is the normal of the
// face across loop edge (i, i + 1).
double best_largest_bend(const std::vector<Vec3>& loop, const std::vector<Vec3>& outside, int first, int last,
                         const Vec3& beyond) {
  if (last - first < 2) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (int m = first + 1; m < last; ++m) {
    const Vec3 normal = (loop[m] - loop[first]).cross(loop[last] - loop[first]);
    const Vec3 left = m == first + 1 ? outside[first] : normal;  // what lies across (first, m) ...
    const Vec3 right = m == last - 1 ? outside[m] : normal;      // ... and across (m, last), seen from here
    double worst = bend(normal, beyond);
    if (m == first + 1) worst = std::max(worst, bend(normal, left));
    if (m == last - 1) worst = std::max(worst, bend(normal, right));
    worst = std::max({worst, best_largest_bend(loop, outside, first, m, normal),
                      best_largest_bend(loop, outside, m, last, normal)});
    best = std::min(best, worst);
  }
  return best;
}
}  // namespace

TEST_CASE("fill_holes takes the triangulation whose largest dihedral angle is smallest (checked by brute force)", "[scans]") {
  // A bumpy grid (heights from a fixed generator) with a 2 x 2-cell hole: an
  // 8-edge loop that is far from planar, whose 132 triangulations are all
  // enumerated here and compared with what fill_holes chose.
  for (std::uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    TriangleSoup bumpy = test::grid(6, 1.0);
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> height(-0.6, 0.6);
    for (Vec3& p : bumpy.positions) p.z() = height(random);
    TriangleSoup holed = bumpy;
    holed.triangles.clear();
    for (const Triangle& t : bumpy.triangles) {
      const Vec3 c = (bumpy.positions[t[0]] + bumpy.positions[t[1]] + bumpy.positions[t[2]]) / 3.0;
      if (!(c.x() > 2.0 && c.x() < 4.0 && c.y() > 2.0 && c.y() < 4.0)) holed.triangles.push_back(t);
    }
    Mesh mesh = make_mesh(holed);
    const std::size_t old_faces = mesh.n_faces();
    // The hole's loop, corners in the order of its boundary halfedges, and the
    // normal of the face across each loop edge, before filling.
    std::vector<Vec3> loop, outside;
    for (const auto h : mesh.halfedges()) {
      if (!mesh.is_boundary(h)) continue;
      const Vec3 from = to_eigen(mesh.point(mesh.from_vertex_handle(h)));
      if (from.x() < 2.0 || from.x() > 4.0 || from.y() < 2.0 || from.y() > 4.0) continue;  // the outer boundary
      auto at = h;
      do {
        loop.push_back(to_eigen(mesh.point(mesh.from_vertex_handle(at))));
        auto across = mesh.cfv_iter(mesh.face_handle(mesh.opposite_halfedge_handle(at)));
        const Vec3 a = to_eigen(mesh.point(*across++)), b = to_eigen(mesh.point(*across++)), c = to_eigen(mesh.point(*across));
        outside.push_back((b - a).cross(c - a));
        at = mesh.next_halfedge_handle(at);
      } while (at != h);
      break;
    }
    REQUIRE(loop.size() == 8);
    const double optimum = best_largest_bend(loop, outside, 0, 7, outside[7]);

    const HoleFillReport r = fill_holes(mesh, 8);
    REQUIRE(r.holes_filled == 1);
    REQUIRE(mesh.n_faces() == old_faces + 6);
    // The largest bend of the chosen faces, against every edge neighbour.
    double chosen = 0.0;
    for (const auto f : mesh.faces()) {
      if (static_cast<std::size_t>(f.idx()) < old_faces) continue;
      for (const auto h : mesh.fh_range(f)) {
        const auto g = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        chosen = std::max(chosen, bend(to_eigen(mesh.calc_face_normal(f)), to_eigen(mesh.calc_face_normal(g))));
      }
    }
    INFO("seed " << seed);
    CHECK(chosen == Approx(optimum).margin(1e-12));
  }
}

TEST_CASE("a noisy scan: holes beside folds are widened and closed, vertices stay the scan's points", "[scans][triangulate]") {
  const TriangleSoup truth = make_shape(Shape::Torus, 20000);
  ScanParams sp;
  sp.points = 20000;
  sp.noise = 0.002;
  sp.seed = 1;
  const PointCloud cloud = simulate_scan(truth, sp);
  const TriangulateResult result = triangulate(cloud);
  const TriangulateReport& r = result.report;
  INFO(r.holes_filled << " holes filled, " << r.holes_widened << " of them widened, " << r.holes_refused << " refused");
  CHECK(r.holes_widened > 0);
  CHECK(r.hole_faces_replaced >= r.holes_widened);
  CHECK(r.faces + r.faces_refused + r.faces_degenerate + r.faces_duplicate + r.faces_removed + r.faces_folded +
            r.hole_faces_replaced ==
        r.triangles + r.hole_faces);
  // Widening deletes faces only: every vertex is still the point it came from.
  REQUIRE(result.source_indices.size() == result.mesh.n_vertices());
  for (std::size_t v = 0; v < result.source_indices.size(); ++v)
    REQUIRE(to_eigen(result.mesh.point(Mesh::VertexHandle(static_cast<int>(v)))) == cloud.points[result.source_indices[v]]);
  const TriangleSoup mesh = to_soup(result.mesh);
  CHECK(static_cast<double>(inward_faces(mesh, truth)) <= 0.01 * static_cast<double>(mesh.triangles.size()));
}

TEST_CASE("fill_holes leaves a pocket open: the back of a lone face is no hole", "[scans]") {
  TriangleSoup one;
  one.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  one.triangles = {{0, 1, 2}};
  Mesh mesh = make_mesh(one);
  const HoleFillReport r = fill_holes(mesh, 30);
  CHECK(r.holes_filled == 0);
  CHECK(r.holes_refused == 1);
  CHECK(mesh.n_faces() == 1);
}

TEST_CASE("noise-free scans of generated shapes triangulate with few faces against the surface", "[scans][triangulate]") {
  // At most 50 per 100,000 faces against the original (closest
  // correspondence), at the density of the 40,000-point scans the target is
  // set for (faces across sharp edges, whose share grows as the sampling gets
  // coarser, are most of what is left), on shapes with sharp convex and
  // concave edges and a smooth one.
  for (const Shape shape : {Shape::Fandisk, Shape::Block, Shape::Torus})
    for (std::uint64_t seed : {1u}) {
      const TriangleSoup truth = make_shape(shape, 40000);
      ScanParams sp;
      sp.points = 40000;
      sp.seed = seed;
      const TriangulateResult result = triangulate(simulate_scan(truth, sp));
      const TriangleSoup mesh = to_soup(result.mesh);
      const std::size_t inward = inward_faces(mesh, truth);
      INFO(shape_name(shape) << " seed " << seed << ": " << inward << " of " << mesh.triangles.size()
                             << " faces against the surface, " << result.report.faces_folded << " folded removed, "
                             << result.report.holes_filled << " holes filled");
      CHECK(static_cast<double>(inward) <= 50e-5 * static_cast<double>(mesh.triangles.size()));
      // Noise-free: the fold angle drops to its minimum.
      CHECK(result.report.fold_angle_used == Approx(TriangulateParams{}.fold_angle_min));
      CHECK(result.report.face_deviation_p90 < 15.0);
    }
}

TEST_CASE("noise-free scans with the fold angle chosen from the noise have fewer faces against the surface than at "
          "90 degrees",
          "[scans][triangulate][shared]") {
  // On a CAD shape the folds that greedy projection leaves at its sharp edges
  // are turned over by less than 90 degrees too; a threshold fixed at 90
  // keeps them (fold_angle_min = fold_angle is that threshold). Measured on
  // the shared Fandisk with 40,000 points: 17 seeds at 90 degrees gave up to
  // 49 per 100,000 faces, the chosen angle at most 18; seeds 5 and 100 are
  // two of the worst at 90 (43 and 49).
  GMNF_REQUIRE_SHARED_DATA();
  const TriangleSoup truth = read_mesh_soup(test::shared_data() / "meshes" / "Fandisk0.3" / "Original.obj").soup;
  std::size_t total_90 = 0, total_chosen = 0;
  for (std::uint64_t seed : {5u, 100u}) {
    ScanParams sp;
    sp.points = 40000;
    sp.seed = seed;
    const PointCloud cloud = simulate_scan(truth, sp);
    TriangulateParams fixed;
    fixed.fold_angle_min = fixed.fold_angle;
    fixed.point_fold_angle = fixed.fold_angle;  // both tests at 90, as the figures above were measured
    const TriangulateResult at_90 = triangulate(cloud, fixed);
    const TriangulateResult chosen = triangulate(cloud);
    CHECK(at_90.report.fold_angle_used == 90.0);
    CHECK(chosen.report.fold_angle_used == Approx(60.0));
    const std::size_t inward_90 = inward_faces(to_soup(at_90.mesh), truth);
    const std::size_t inward_chosen = inward_faces(to_soup(chosen.mesh), truth);
    INFO("seed " << seed << ", against the surface: " << inward_90 << " at 90 degrees, " << inward_chosen
                 << " chosen");
    CHECK(inward_chosen < inward_90);
    // and few faces lost: the holes the folds leave are closed again
    CHECK(static_cast<double>(chosen.report.faces) > 0.98 * static_cast<double>(at_90.report.faces));
    total_90 += inward_90;
    total_chosen += inward_chosen;
  }
  CHECK(2 * total_chosen < total_90);
}

TEST_CASE("choose_fold_angle: its minimum on a clean surface, the fold angle on a noisy one", "[scans]") {
  TriangleSoup grid = test::grid(20, 1.0);
  const FoldAngleRule rule;  // 60 to 90 degrees, twice the 90th percentile
  const FoldAngleChoice clean = choose_fold_angle(grid.positions, grid.triangles, rule);
  CHECK(clean.face_deviation_p90 == Approx(0.0).margin(1e-9));
  CHECK(clean.fold_angle_used == 60.0);
  FoldAngleRule fixed;
  fixed.fold_angle_min = 120.0;  // above fold_angle: fold_angle, fixed
  CHECK(choose_fold_angle(grid.positions, grid.triangles, fixed).fold_angle_used == 90.0);

  // z noise of one spacing: the 90th percentile measured 67 degrees (libstdc++'s normal
  // distribution, seed 3), far above the 45 at which the angle reaches 90.
  std::mt19937_64 random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Vec3& p : grid.positions) p.z() += normal(random);
  const FoldAngleChoice noisy = choose_fold_angle(grid.positions, grid.triangles, rule);
  INFO("noisy p90 " << noisy.face_deviation_p90);
  CHECK(noisy.face_deviation_p90 > 45.0);
  CHECK(noisy.fold_angle_used == 90.0);

  // In between: factor x the quantile, which is the nearest rank.
  TriangleSoup mild = test::grid(20, 1.0);
  std::normal_distribution<double> small(0.0, 0.1);
  for (Vec3& p : mild.positions) p.z() += small(random);
  FoldAngleRule free = rule;
  free.fold_angle_min = 0.0;
  const FoldAngleChoice between = choose_fold_angle(mild.positions, mild.triangles, free);
  INFO("mild p90 " << between.face_deviation_p90);
  CHECK(between.fold_angle_used == Approx(2.0 * between.face_deviation_p90));
  CHECK(between.fold_angle_used < 90.0);
  FoldAngleRule highest = free;
  highest.quantile = 1.0;
  highest.factor = 1.0;
  CHECK(choose_fold_angle(mild.positions, mild.triangles, highest).face_deviation_p90 >
        between.face_deviation_p90);

  // The overload that chooses and finds at once gives what the two calls give.
  {
    TriangleSoup folded_grid = test::grid(8, 1.0);
    folded_grid.positions[2 * 9 + 2] += Vec3(2.6, 2.6, 0.0);  // an interior vertex moved across its neighbours
    const std::vector<int> labels(folded_grid.triangles.size(), 0);
    const std::vector<Vec3> up(folded_grid.positions.size(), Vec3::UnitZ());
    FoldAngleChoice once;
    const std::vector<char> together =
        find_folded_faces(folded_grid.positions, folded_grid.triangles, up, labels, rule, &once);
    const FoldAngleChoice apart = choose_fold_angle(folded_grid.positions, folded_grid.triangles, rule);
    CHECK(once.fold_angle_used == apart.fold_angle_used);
    CHECK(once.point_fold_angle_used == apart.point_fold_angle_used);
    CHECK(once.face_deviation_p90 == apart.face_deviation_p90);
    CHECK(together == find_folded_faces(folded_grid.positions, folded_grid.triangles, up, labels,
                                        apart.fold_angle_used, apart.point_fold_angle_used));
    CHECK(std::count_if(together.begin(), together.end(), [](char f) { return f != 0; }) > 0);
  }

  // No face with a neighbour: nothing measured, the fold angle as given.
  const std::vector<Vec3> one = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const FoldAngleChoice lone = choose_fold_angle(one, {Triangle{0, 1, 2}}, rule);
  CHECK(std::isnan(lone.face_deviation_p90));
  CHECK(lone.fold_angle_used == 90.0);
  CHECK(lone.point_fold_angle_used == rule.point_fold_angle);
  for (auto bad : {+[](FoldAngleRule& r) { r.fold_angle_min = -1.0; }, +[](FoldAngleRule& r) { r.fold_angle = 200.0; },
                   +[](FoldAngleRule& r) { r.quantile = 0.0; }, +[](FoldAngleRule& r) { r.factor = -1.0; }}) {
    FoldAngleRule r;
    bad(r);
    CHECK_THROWS_AS(choose_fold_angle(grid.positions, grid.triangles, r), Error);
  }
}

TEST_CASE("an undefined delta is NaN in the report and null in the summary", "[scans][metrics]") {
  TriangleSoup sliver;
  sliver.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  sliver.triangles = {{0, 1, 2}};
  const EvaluationReport r = evaluate(sliver, test::grid(3));
  CHECK(r.compared_faces == 0);
  CHECK(std::isnan(r.mean_angle_deg));
  for (const auto& [key, value] : summary_fields(r))
    if (key == "mean_angle_deg") CHECK(std::holds_alternative<std::nullptr_t>(value));
}

TEST_CASE("gmnf compare measures a scan against its original by closest correspondence", "[scans][cli]") {
  test::TempDir dir;
  const TriangleSoup truth = make_shape(Shape::Fandisk, 4000);
  write_mesh(truth, dir / "truth.ply");
  ScanParams sp;
  sp.points = 3000;
  sp.noise = 0.002;
  sp.seed = 5;
  const TriangulateResult scan = triangulate(simulate_scan(truth, sp));
  write_mesh(scan.mesh, dir / "scan.ply");
  const std::string pair = " --pair " + (dir / "scan.ply").string() + " " + (dir / "truth.ply").string();
  std::string out;
  CHECK(test::run_command(test::gmnf_binary() + " compare --quiet --methods guided --correspondence index" + pair,
                          &out) != 0);
  CHECK(out.find("--correspondence closest") != std::string::npos);
  REQUIRE(test::run_command(test::gmnf_binary() + " compare --quiet --methods guided --csv " +
                                (dir / "c.csv").string() + pair,
                            &out) == 0);
  // The row's delta is that of the filtered scan against the truth, closest face by face.
  std::ifstream csv(dir / "c.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  const double delta = std::stod(row.substr(row.find("guided,") + 7));
  REQUIRE(test::run_command(test::gmnf_binary() + " denoise " + (dir / "scan.ply").string() + " " +
                                (dir / "den.ply").string(),
                            &out) == 0);
  EvaluationParams p;
  p.correspondence = Correspondence::Closest;
  const double expected = evaluate(read_mesh_file(dir / "den.ply").soup, truth, p).mean_angle_deg;
  CHECK(delta == Approx(expected).epsilon(1e-6));
}

TEST_CASE("auto on low-noise CAD scans: the narrow kernel's most iterations, where the whiteness test stopped early",
          "[scans][filter]") {
  // The rule until 2026-12-25 let the whiteness test set the narrow kernel's
  // count; on scans of CAD shapes at low noise it stopped after 8 to 21
  // iterations, 0.2 to 0.9 degrees worse than 75 (docs/auto_parameters.md).
  for (const Shape shape : {Shape::Block, Shape::Cube}) {
    const TriangleSoup truth = make_shape(shape, 10000);
    ScanParams sp;
    sp.points = 8000;
    sp.noise = 0.0005;
    sp.seed = 1;
    const TriangleSoup scan = to_soup(triangulate(simulate_scan(truth, sp)).mesh);
    EvaluationParams closest;
    closest.correspondence = Correspondence::Closest;
    auto filtered_delta = [&](const GuidedFilterParams& p, FilterReport* report) {
      std::vector<Vec3> x = scan.positions;
      *report = guided_filter(x, scan.triangles, p);
      return evaluate(TriangleSoup{x, scan.triangles}, truth, closest).mean_angle_deg;
    };
    const AutoParameters chosen = choose_parameters(scan.positions, scan.triangles);
    AutoRules whiteness_rules;
    whiteness_rules.method = AutoMethod::Whiteness;
    const AutoParameters whiteness = choose_parameters(scan.positions, scan.triangles, {}, whiteness_rules);
    FilterReport by_probes, by_whiteness;
    const double probed = filtered_delta(chosen.params, &by_probes);
    const double whitened = filtered_delta(whiteness.params, &by_whiteness);
    INFO((shape == Shape::Block ? "block" : "cube") << ": auto " << probed << " deg after "
         << by_probes.normal_iterations_run << ", whiteness " << whitened << " deg after "
         << by_whiteness.normal_iterations_run);
    CHECK(chosen.params.sigma_r == AutoRules{}.sigma_r_candidates.front());
    CHECK_FALSE(chosen.count_by_whiteness);
    CHECK_FALSE(chosen.params.stop_when_residual_white);
    CHECK(by_probes.normal_iterations_run == AutoRules{}.max_normal_iterations);
    CHECK(by_whiteness.normal_iterations_run < 40);
    CHECK(probed < 0.9 * whitened);
  }
}

TEST_CASE("limit_boundary_drift scales boundary displacements back to the interior's quantile", "[scans][filter]") {
  const TriangleSoup grid = test::grid(4);  // 25 vertices, 16 on the boundary, 9 inside
  std::vector<std::uint8_t> boundary(grid.positions.size(), 0);
  for (std::size_t v = 0; v < grid.positions.size(); ++v) {
    const Vec3& p = grid.positions[v];
    boundary[v] = p.x() == 0.0 || p.y() == 0.0 || p.x() == 4.0 || p.y() == 4.0;
  }
  std::vector<Vec3> moved = grid.positions;
  // Interior displacements 0.1, 0.2, ..., 0.9 along z; boundary ones 0.05 and 5.
  int k = 0;
  for (std::size_t v = 0; v < moved.size(); ++v)
    moved[v].z() += boundary[v] ? (v % 2 ? 5.0 : 0.05) : 0.1 * ++k;
  std::vector<Vec3> limited = moved;
  const std::size_t count = limit_boundary_drift(limited, grid.positions, boundary, 0.5);
  for (std::size_t v = 0; v < moved.size(); ++v) {
    if (!boundary[v]) CHECK(limited[v] == moved[v]);                     // the interior is untouched
    else if (v % 2) CHECK(limited[v].z() == Approx(0.5).epsilon(1e-12));  // the median of 0.1 .. 0.9
    else CHECK(limited[v] == moved[v]);                                   // within the bound
  }
  std::size_t odd_boundary = 0;
  for (std::size_t v = 0; v < moved.size(); ++v) odd_boundary += boundary[v] && v % 2;
  CHECK(count == odd_boundary);
  const std::vector<std::uint8_t> closed(grid.positions.size(), 0);
  std::vector<Vec3> untouched = moved;
  CHECK(limit_boundary_drift(untouched, grid.positions, closed) == 0);
  CHECK(untouched == moved);
  CHECK_THROWS_AS(limit_boundary_drift(untouched, grid.positions, closed, 1.5), Error);
}

TEST_CASE("the boundary limit changes nothing on a closed mesh and holds the boundary of an open one",
          "[scans][filter]") {
  TriangleSoup cube = test::cube(6);
  test::jitter(cube, 0.01, 3);
  GuidedFilterParams limited;
  limited.limit_boundary_drift = true;
  std::vector<Vec3> a = cube.positions, b = cube.positions;
  guided_filter(a, cube.triangles);
  guided_filter(b, cube.triangles, limited);
  CHECK(a == b);

  // An open patch: no boundary vertex ends further from its start than 90 %
  // of the interior vertices do.
  TriangleSoup sheet = test::grid(16, 0.1);
  test::jitter(sheet, 0.02, 5);
  const Mesh mesh = make_mesh(sheet);
  std::vector<Vec3> filtered = sheet.positions;
  const FilterReport r = guided_filter(filtered, sheet.triangles, limited);
  std::vector<double> interior;
  double boundary_max = 0.0;
  for (const auto vh : mesh.vertices()) {
    const double moved = (filtered[vh.idx()] - sheet.positions[vh.idx()]).norm();
    if (mesh.is_boundary(vh)) boundary_max = std::max(boundary_max, moved);
    else interior.push_back(moved);
  }
  std::sort(interior.begin(), interior.end());
  CHECK(boundary_max <= interior[static_cast<std::size_t>(0.9 * (interior.size() - 1))] + 1e-12);
  CHECK(r.boundary_vertices_limited > 0);
}

TEST_CASE("an organized cloud without a stated viewpoint is oriented towards its sensor", "[scans][triangulate]") {
  // A range image: a 30 x 30 grid of points on the plane z = 2, sensor at the origin.
  PointCloud cloud;
  cloud.width = 30;
  cloud.height = 30;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 30; ++i) cloud.points.emplace_back(0.05 * i + 0.01 * ((i * 7 + j * 3) % 5), 0.05 * j, 2.0);
  const TriangulateResult result = triangulate(cloud);
  CHECK(result.report.orientation == "viewpoint");
  const TriangleSoup soup = to_soup(result.mesh);
  REQUIRE(!soup.triangles.empty());
  for (const Vec3& n : face_normals(soup.positions, soup.triangles)) REQUIRE(n.z() < -0.99);  // towards z = 0
}

TEST_CASE("the scan benchmark pipeline validates from the project root", "[scans][pipeline][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  std::string out;
  const int status = test::run_command("cd " + std::string(GMNF_SOURCE_DIR) + " && " + test::gmnf_binary() +
                                           " run --validate pipelines/scan_benchmark.yaml",
                                       &out);
  INFO(out);
  CHECK(status == 0);
}

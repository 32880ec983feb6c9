// The software renderer: camera fit, z-buffer, shading, error colours, PNG, `gmnf render`.
#include <Eigen/Geometry>  // cross()
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <set>

#include "gmnf/core/error.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/metrics/evaluate.hpp"
#include "gmnf/render/image.hpp"
#include "gmnf/render/rasterizer.hpp"
#include "gmnf/render/text.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& path) {
  return "'" + path.string() + "'";
}

/// The cube [0, 1]^3 stretched to [0, sx] x [0, sy] x [0, sz].
TriangleSoup box(double sx, double sy, double sz, int n = 2) {
  TriangleSoup s = test::cube(n);
  for (Vec3& p : s.positions) p = Vec3(p.x() * sx, p.y() * sy, p.z() * sz);
  return s;
}

struct Rect {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  ///< covered pixels: [x0, x1) x [y0, y1)
};
Rect silhouette(const Image& image, Rgb background) {
  Rect r;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y) != background) {
        r.x0 = std::min(r.x0, x);
        r.y0 = std::min(r.y0, y);
        r.x1 = std::max(r.x1, x + 1);
        r.y1 = std::max(r.y1, y + 1);
      }
  return r;
}

}  // namespace

TEST_CASE("render: a box seen from the front fills its projected rectangle within a pixel", "[render]") {
  const TriangleSoup s = box(2.0, 1.0, 0.5);
  RenderParams p;
  p.width = 200;
  p.height = 150;
  p.margin = 0.1;
  p.shading = Shading::None;
  p.surface = {0, 0, 0};
  const Image image = render_mesh(s.positions, s.triangles, p);
  // Worked out by hand: usable 80 % of 200 x 150 -> 80 pixels per unit (width
  // limits), the 2 x 1 face centred: x 20..180, y 35..115.
  const Rect r = silhouette(image, p.background);
  CHECK(std::abs(r.x0 - 20) <= 1);
  CHECK(std::abs(r.x1 - 180) <= 1);
  CHECK(std::abs(r.y0 - 35) <= 1);
  CHECK(std::abs(r.y1 - 115) <= 1);
  // No hole inside: every pixel of the rectangle (less its border) is covered.
  for (int y = 36; y < 114; ++y)
    for (int x = 21; x < 179; ++x) REQUIRE(image.at(x, y) == Rgb{0, 0, 0});
}

TEST_CASE("render: at an oblique view the silhouette spans the projected corners of the bounding box", "[render]") {
  const TriangleSoup s = box(1.0, 0.6, 0.3, 4);
  for (const char* view : {"30,20", "-120,-45", "top", "right", "200,80"}) {
    INFO(view);
    RenderParams p;
    p.width = 320;
    p.height = 240;
    p.view = parse_view(view);
    p.shading = Shading::None;
    p.surface = {0, 0, 0};
    const Image image = render_mesh(s.positions, s.triangles, p);
    // The corners projected by hand: orthographic, right = (cos a, 0, -sin a), up = towards x right.
    const double a = p.view.azimuth_deg * M_PI / 180, e = p.view.elevation_deg * M_PI / 180;
    const Vec3 towards(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
    const Vec3 right(std::cos(a), 0, -std::sin(a));
    const Vec3 up = towards.cross(right);
    double lx = 1e9, hx = -1e9, ly = 1e9, hy = -1e9;
    for (int c = 0; c < 8; ++c) {
      const Vec3 q((c & 1) ? 1.0 : 0.0, (c & 2) ? 0.6 : 0.0, (c & 4) ? 0.3 : 0.0);
      lx = std::min(lx, q.dot(right));
      hx = std::max(hx, q.dot(right));
      ly = std::min(ly, q.dot(up));
      hy = std::max(hy, q.dot(up));
    }
    const double scale = std::min((1 - 2 * p.margin) * 320 / (hx - lx), (1 - 2 * p.margin) * 240 / (hy - ly));
    const double w = scale * (hx - lx), h = scale * (hy - ly);
    const Rect r = silhouette(image, p.background);
    CHECK(std::abs(r.x0 - (160 - w / 2)) <= 1.0);
    CHECK(std::abs(r.x1 - (160 + w / 2)) <= 1.0);
    CHECK(std::abs(r.y0 - (120 - h / 2)) <= 1.0);
    CHECK(std::abs(r.y1 - (120 + h / 2)) <= 1.0);
  }
}

TEST_CASE("render: the z-buffer shows the nearest face whatever the face order", "[render]") {
  // Two squares facing the camera, z = 0 (red) and z = 1 (blue), overlapping in x 0.5..1.
  TriangleSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0, 1}, {1.5, 0, 1}, {1.5, 1, 1}, {0.5, 1, 1}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const std::vector<Rgb> near_last = {{255, 0, 0}, {255, 0, 0}, {0, 0, 255}, {0, 0, 255}};
  RenderParams p;
  p.width = 150;
  p.height = 100;
  p.shading = Shading::None;
  const Image a = render_mesh(s.positions, s.triangles, p, &near_last);
  std::vector<Triangle> reversed(s.triangles.rbegin(), s.triangles.rend());
  std::vector<Rgb> reversed_colors(near_last.rbegin(), near_last.rend());
  const Image b = render_mesh(s.positions, reversed, p, &reversed_colors);
  const Camera c = fit_camera(bounds_of(s.positions), p.view, p.width, p.height, p.margin);
  const Eigen::Vector2d overlap = c.project({0.75, 0.5, 0.5}), red_only = c.project({0.25, 0.5, 0.0});
  CHECK(a.at(int(overlap.x()), int(overlap.y())) == Rgb{0, 0, 255});
  CHECK(b.at(int(overlap.x()), int(overlap.y())) == Rgb{0, 0, 255});
  CHECK(a.at(int(red_only.x()), int(red_only.y())) == Rgb{255, 0, 0});
  CHECK(a.rgb == b.rgb);
}

TEST_CASE("render: flat shading gives each side of a box its own uniform brightness, smooth shading differs",
          "[render]") {
  const TriangleSoup s = box(1, 1, 1, 4);
  RenderParams p;
  p.width = 300;
  p.height = 300;
  p.view = parse_view("35,25");
  const Image flat = render_mesh(s.positions, s.triangles, p);
  const Camera c = fit_camera(bounds_of(s.positions), p.view, p.width, p.height, p.margin);
  // Sample the centres of the three visible sides: front (z = 1), right (x = 1), top (y = 1).
  std::set<Rgb> sides;
  for (const Vec3& centre : {Vec3(0.5, 0.5, 1.0), Vec3(1.0, 0.5, 0.5), Vec3(0.5, 1.0, 0.5)}) {
    const Eigen::Vector2d q = c.project(centre);
    const Rgb v = flat.at(int(q.x()), int(q.y()));
    // Uniform around the centre (several triangles of the side).
    for (int dy = -8; dy <= 8; dy += 4)
      for (int dx = -8; dx <= 8; dx += 4) CHECK(flat.at(int(q.x()) + dx, int(q.y()) + dy) == v);
    sides.insert(v);
  }
  CHECK(sides.size() == 3);
  p.shading = Shading::Smooth;
  CHECK(render_mesh(s.positions, s.triangles, p).rgb != flat.rgb);
  p.shading = Shading::Flat;
  p.wireframe = true;
  const Image wire = render_mesh(s.positions, s.triangles, p);
  auto dark = [](const Image& im) {
    std::size_t n = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) n += im.at(x, y)[0] < 90;
    return n;
  };
  CHECK(dark(wire) > dark(flat) + 1000);
}

TEST_CASE("render: error colours are evaluate's per-face values through the evaluate colour map", "[render]") {
  const TriangleSoup truth = test::cube(4);
  TriangleSoup noisy = truth;
  test::jitter(noisy, 0.01, 5);
  const EvaluationReport report = evaluate(noisy, truth);
  const double max_value = largest_value(report.face_angle_deg);
  REQUIRE(max_value > 1.0);
  const std::vector<Rgb> colors = error_colors(report.face_angle_deg, max_value);
  RenderParams p;
  p.width = 400;
  p.height = 400;
  p.shading = Shading::None;
  const Image image = render_mesh(noisy.positions, noisy.triangles, p, &colors);
  const Camera c = fit_camera(bounds_of(noisy.positions), p.view, p.width, p.height, p.margin);
  std::size_t checked = 0;
  std::set<Rgb> distinct;
  for (std::size_t f = 0; f < truth.triangles.size(); ++f) {
    const Triangle& t = truth.triangles[f];
    if (truth.positions[t[0]].z() < 1 || truth.positions[t[1]].z() < 1 || truth.positions[t[2]].z() < 1) continue;
    const Vec3 centroid = (noisy.positions[t[0]] + noisy.positions[t[1]] + noisy.positions[t[2]]) / 3.0;
    const Eigen::Vector2d q = c.project(centroid);
    CHECK(image.at(int(q.x()), int(q.y())) == error_color(report.face_angle_deg[f], max_value));
    distinct.insert(colors[f]);
    ++checked;
  }
  CHECK(checked == 32);         // the front side: 4 x 4 squares, two triangles each
  CHECK(distinct.size() > 10);  // the errors differ, so the check is not trivially one colour
}

TEST_CASE("render: points are drawn as squares within the projected bounds", "[render]") {
  const TriangleSoup s = box(1, 1, 1, 8);
  RenderParams p;
  p.width = 200;
  p.height = 200;
  p.point_size = 3;
  const Image image = render_points(s.positions, p);
  const Rect r = silhouette(image, p.background);
  CHECK(std::abs(r.x0 - 8) <= 2);  // 0.92 of 200 pixels for the unit square, points 3 pixels wide
  CHECK(std::abs(r.x1 - 192) <= 2);
  std::vector<Vec3> with_nan = s.positions;
  with_nan.push_back(Vec3::Constant(std::nan("")));
  CHECK(render_points(with_nan, p).rgb == image.rgb);
}

TEST_CASE("render: the colour bar shows the ramp, max at the top, and its labels", "[render]") {
  Image image(400, 384);
  ColorBar bar;
  bar.ramp = error_color_ramp();
  bar.max_value = 12.5;
  bar.label = "normal error (degrees)";
  const int x0 = 400 - color_bar_width(400, 384);
  draw_color_bar(image, x0, bar);
  const int bar_x = x0 + 6 + 7;
  CHECK(image.at(bar_x, 384 / 8) == error_color(1.0, 1.0));            // red in the top row
  CHECK(image.at(bar_x, 384 - 384 / 8 - 1) == error_color(0.0, 1.0));  // blue in the bottom row
  CHECK(image.at(bar_x, 384 / 2)[1] > 200);                            // green half way
  std::size_t ink = 0;
  for (int y = 0; y < 384 / 8; ++y)
    for (int x = x0; x < 400; ++x) ink += image.at(x, y) == Rgb{30, 30, 30};
  CHECK(ink > 100);  // the label
  CHECK(tick_text(12.5) == "12.5");
  CHECK(tick_text(0) == "0");
}

TEST_CASE("render: PNG encoding round-trips and bad PNG data is an error naming it", "[render]") {
  Image image(7, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) image.set(x, y, {std::uint8_t(30 * x), std::uint8_t(40 * y), 7});
  const std::vector<std::uint8_t> png = encode_png(image);
  CHECK(png[0] == 0x89);
  CHECK(png[1] == 'P');
  // IHDR: 8-bit RGB (colour type 2), not interlaced.
  CHECK(png[24] == 8);
  CHECK(png[25] == 2);
  CHECK(png[28] == 0);
  const Image back = decode_png(png);
  CHECK(back.width == 7);
  CHECK(back.rgb == image.rgb);
  std::vector<std::uint8_t> cut(png.begin(), png.begin() + 40);
  CHECK_THROWS_WITH(decode_png(cut, "cut.png"), Catch::Contains("cut.png") && Catch::Contains("invalid PNG"));
  CHECK_THROWS_WITH(decode_png({1, 2, 3}, "x.png"), Catch::Contains("not a PNG"));
  test::TempDir dir;
  write_png(image, dir / "a.png");
  CHECK(read_png(dir / "a.png").rgb == image.rgb);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  CHECK(files == 1);  // no temporary left behind
}

TEST_CASE("render: views and shadings parse, bad ones are errors naming the text", "[render]") {
  CHECK(parse_view("right").azimuth_deg == 90);
  CHECK(parse_view("top").elevation_deg == 90);
  CHECK(parse_view("-30.5,10").azimuth_deg == -30.5);
  CHECK_THROWS_WITH(parse_view("sideways"), Catch::Contains("sideways"));
  CHECK_THROWS_WITH(parse_view("10,95"), Catch::Contains("[-90, 90]"));
  CHECK_THROWS_WITH(parse_view("10,"), Catch::Contains("AZIMUTH,ELEVATION"));
  CHECK_THROWS_WITH(parse_shading("phong"), Catch::Contains("phong"));
  RenderParams p;
  p.width = 0;
  CHECK_THROWS_WITH(render_mesh({}, {}, p), Catch::Contains("0x768"));
  const TriangleSoup s = test::tetrahedron();
  const std::vector<Rgb> two(2);
  CHECK_THROWS_WITH(render_mesh(s.positions, s.triangles, {}, &two), Catch::Contains("2 face colours for 4 faces"));
}

TEST_CASE("gmnf render: a PNG of the requested size, error colours and a colour bar, bad input a clear error",
          "[render][cli]") {
  test::TempDir dir;
  const TriangleSoup truth = test::cube(4);
  TriangleSoup noisy = truth;
  test::jitter(noisy, 0.01, 3);
  write_mesh(truth, dir / "truth.ply");
  write_mesh(noisy, dir / "noisy.ply");
  std::string output;
  const std::string gmnf = test::gmnf_binary() + " render ";
  REQUIRE(test::run_command(gmnf + quoted(dir / "noisy.ply") + " " + quoted(dir / "plain.png") + " --size 320x200",
                            &output) == 0);
  const Image plain = read_png(dir / "plain.png");
  CHECK(plain.width == 320);
  CHECK(plain.height == 200);
  INFO(output);
  REQUIRE(test::run_command(gmnf + quoted(dir / "noisy.ply") + " " + quoted(dir / "error.png") + " --truth " +
                                quoted(dir / "truth.ply") + " --shading none --view 30,20",
                            &output) == 0);
  const Image error = read_png(dir / "error.png");
  CHECK(error.width == 1024);
  CHECK(error.height == 768);
  // The bar's top is red, its bottom blue.
  const int bar_x = 1024 - color_bar_width(1024, 768) + 12 + 14;
  CHECK(error.at(bar_x, 768 / 8) == error_color(1, 1));
  CHECK(error.at(bar_x, 768 - 768 / 8 - 1) == error_color(0, 1));
  // The mesh pixels hold colours of the map only (unlit), more than a few of them.
  std::set<Rgb> ramp;
  for (int i = 0; i <= 1000; ++i) ramp.insert(error_color(i / 1000.0, 1.0));
  std::set<Rgb> seen;
  for (int y = 0; y < 768; ++y)
    for (int x = 0; x < 1024 - color_bar_width(1024, 768); ++x)
      if (error.at(x, y) != Rgb{255, 255, 255}) seen.insert(error.at(x, y));
  CHECK(seen.size() > 10);
  // error_color's ramp is piecewise linear: every mesh colour lies on it (one channel 0 or 255 bounds).
  for (const Rgb& c : seen) CHECK((c[0] == 0 || c[2] == 0 || c[0] == 255 || c[2] == 255));

  struct Bad {
    std::string args, message;
  };
  const std::vector<Bad> bad = {
      {quoted(dir / "missing.ply") + " " + quoted(dir / "x.png"), "missing.ply"},
      {quoted(dir / "noisy.ply") + " " + quoted(dir / "x.jpg"), "x.jpg: the image is written as .png"},
      {quoted(dir / "noisy.ply") + " " + quoted(dir / "x.png") + " --size 100", "--size '100'"},
      {quoted(dir / "noisy.ply") + " " + quoted(dir / "x.png") + " --view up", "view 'up'"},
      {quoted(dir / "noisy.ply") + " " + quoted(dir / "x.png") + " --truth " + quoted(dir / "missing.ply"),
       "missing.ply"},
  };
  for (const Bad& b : bad) {
    INFO(b.args);
    CHECK(test::run_command(gmnf + b.args, &output) != 0);
    CHECK_THAT(output, Catch::Contains(b.message));
    CHECK(!fs::exists(dir / "x.png"));
  }
}

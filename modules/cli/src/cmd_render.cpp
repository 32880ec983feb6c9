// gmnf render MESH OUT.png [--truth T --color-by angle|distance] [--view V] [--size WxH] [--wireframe]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/metrics/evaluate.hpp"
#include "gmnf/render/image.hpp"
#include "gmnf/render/rasterizer.hpp"

namespace gmnf::cli {
namespace {

struct RenderOptions {
  std::string input, output, truth, view = "front", size = "1024x768", shading = "flat";
  std::string color_by = "angle";
  double color_max = 0.0;
  bool wireframe = false, timing = false;
  int threads = 0;
};

/// "WxH" -> (W, H); throws gmnf::Error otherwise.
std::pair<int, int> parse_size(const std::string& text) {
  const std::size_t x = text.find('x');
  if (x != std::string::npos && x > 0) {
    char *end_w = nullptr, *end_h = nullptr;
    const long w = std::strtol(text.c_str(), &end_w, 10), h = std::strtol(text.c_str() + x + 1, &end_h, 10);
    if (end_w == text.c_str() + x && *end_h == '\0' && end_h != text.c_str() + x + 1 && w >= 1 && h >= 1 &&
        w <= 16384 && h <= 16384)
      return {static_cast<int>(w), static_cast<int>(h)};
  }
  throw Error("--size '" + text + "': expected WIDTHxHEIGHT in pixels, each 1 to 16384 (e.g. 1024x768)");
}

void render_command(const RenderOptions& o) {
  if (extension_of(o.output) != "png") throw Error("the image is written as .png", o.output);
  RenderParams p;
  std::tie(p.width, p.height) = parse_size(o.size);
  p.view = parse_view(o.view);
  p.shading = parse_shading(o.shading);
  p.wireframe = o.wireframe;
  p.threads = o.threads;
  const auto start = std::chrono::steady_clock::now();
  Image image;
  double render_seconds = 0.0;
  if (is_cloud_file(o.input)) {
    if (!o.truth.empty()) throw Error("--truth needs a mesh; this file holds a point cloud", o.input);
    const PointCloud cloud = read_cloud(o.input);
    const auto t0 = std::chrono::steady_clock::now();
    image = render_points(cloud.points, p, cloud.has_normals() ? &cloud.normals : nullptr);
    render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    const MeshFileData mesh = read_oriented_mesh_file(o.input);
    register_input(o.input);
    if (mesh.soup.triangles.empty()) throw Error("the mesh has no faces to render", o.input);
    std::vector<Rgb> colors;
    if (!o.truth.empty()) {
      const MeshFileData truth = read_oriented_mesh_file(o.truth);
      register_input(o.truth);
      EvaluationReport report;
      try {
        report = evaluate(mesh.soup, truth.soup);
      } catch (const Error& e) {
        const bool about_truth = e.element() == "truth" || e.reason().find("ground truth") != std::string::npos;
        throw Error(e.reason(), about_truth ? o.truth : o.input, e.element());
      }
      const std::vector<double> values =
          o.color_by == "angle" ? report.face_angle_deg : face_distance(report, mesh.soup.triangles);
      const double max_value = o.color_max > 0.0 ? o.color_max : largest_value(values);
      colors = error_colors(values, max_value);
      ColorBar bar;
      bar.ramp = error_color_ramp();
      bar.max_value = max_value;
      bar.label = o.color_by == "angle" ? "normal error (degrees)" : "distance to truth (mesh units)";
      p.color_bar = bar;
    }
    const auto t0 = std::chrono::steady_clock::now();
    image = render_mesh(mesh.soup.positions, mesh.soup.triangles, p, colors.empty() ? nullptr : &colors,
                        colors.empty() && !mesh.vertex_colors.empty() ? &mesh.vertex_colors : nullptr);
    render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const auto t1 = std::chrono::steady_clock::now();
  write_png(image, o.output);
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "gmnf: wrote %s (%dx%d)\n", o.output.c_str(), p.width, p.height);
  if (o.timing)
    std::printf("render %.3f s, png %.3f s, total (read, evaluate, render, write) %.3f s\n", render_seconds,
                write_seconds, total);
}

const RegisterCommand registration(52, "render", [](CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand("render", "Render a mesh or point cloud to PNG, optionally coloured by its error");
  sub->add_option("INPUT", o->input, "mesh (.obj .ply .off .stl) or point cloud (.pcd .xyz, .ply without faces)")
      ->required();
  sub->add_option("OUTPUT", o->output, "image to write (.png)")->required();
  sub->add_option("--truth", o->truth, "ground-truth mesh: colour faces by their error against it (as gmnf evaluate)");
  sub->add_option("--color-by", o->color_by,
                  "with --truth: angle (face normal error, degrees) or distance (mean of the face's vertex distances)")
      ->check(CLI::IsMember({"angle", "distance"}))
      ->default_val(o->color_by);
  sub->add_option("--color-max", o->color_max, "error shown as red (default: the largest)");
  sub->add_option("--view", o->view, "front, back, left, right, top, bottom or AZIMUTH,ELEVATION in degrees")
      ->default_val(o->view);
  sub->add_option("--size", o->size, "WIDTHxHEIGHT in pixels")->default_val(o->size);
  sub->add_option("--shading", o->shading, "flat (facets), smooth (interpolated normals) or none (unlit colours)")
      ->check(CLI::IsMember({"flat", "smooth", "none"}))
      ->default_val(o->shading);
  sub->add_flag("--wireframe", o->wireframe, "draw the visible triangle edges");
  sub->add_option("--threads", o->threads, "OpenMP threads (0: all cores)")->check(CLI::Range(0, 4096));
  sub->add_flag("--timing", o->timing, "print the seconds spent rendering and writing");
  sub->callback([o] { render_command(*o); });
});

}  // namespace
}  // namespace gmnf::cli

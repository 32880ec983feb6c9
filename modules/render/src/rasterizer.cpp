// Software rasterizer: transform, z-buffer pass (face ids), shading pass.
// Deferred shading keeps the cost per pixel constant however many faces overlap.
#include "gmnf/render/rasterizer.hpp"

#include <omp.h>

#include <Eigen/Geometry>  // cross(); the Eigen headers above declare it only
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "gmnf/core/error.hpp"
#include "gmnf/render/text.hpp"

namespace gmnf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxSide = 16384;

void check_size(const RenderParams& p) {
  if (p.width < 1 || p.height < 1 || p.width > kMaxSide || p.height > kMaxSide)
    throw Error("image size " + std::to_string(p.width) + "x" + std::to_string(p.height) +
                " is outside 1x1 to 16384x16384");
}

/// The light rig in camera coordinates (x right, y up, z towards the viewer):
/// a key light from the upper left, a dimmer fill from the lower right and a
/// rim light from behind above, so that facets of different orientation get
/// different brightness and sharp edges show.
struct LightRig {
  Vec3 key, fill, rim, half;
  static constexpr double ambient = 0.20, key_power = 0.66, fill_power = 0.34, rim_power = 0.18;
  static constexpr double specular = 0.18, shininess = 36.0;

  explicit LightRig(const Camera& c) {
    auto world = [&c](double x, double y, double z) {
      return Vec3(x * c.right + y * c.up + z * c.towards).normalized();
    };
    key = world(-0.45, 0.55, 0.70);
    fill = world(0.60, -0.25, 0.75);
    rim = world(0.10, 0.70, -0.70);
    half = (key + c.towards).normalized();
  }
  /// Brightness factors (diffuse, specular) for the unit normal n, turned towards the viewer.
  std::pair<double, double> light(Vec3 n, const Vec3& towards) const {
    if (n.dot(towards) < 0) n = -n;
    const double diffuse = ambient + key_power * std::max(0.0, n.dot(key)) + fill_power * std::max(0.0, n.dot(fill)) +
                           rim_power * std::max(0.0, n.dot(rim));
    const double spec = specular * std::pow(std::max(0.0, n.dot(half)), shininess);
    return {diffuse, spec};
  }
};

std::uint8_t clamp_byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v))));
}

Rgb shade(const Rgb& base, std::pair<double, double> light, bool colored) {
  // Error colours keep more of their own brightness so that the colour map stays readable.
  const double d = colored ? 0.45 + 0.6 * light.first : light.first;
  const double s = (colored ? 0.5 : 1.0) * light.second * 255.0;
  return {clamp_byte(base[0] * d + s), clamp_byte(base[1] * d + s), clamp_byte(base[2] * d + s)};
}

Vec3 direction_of(const ViewDirection& v) {
  const double az = v.azimuth_deg * kPi / 180.0, el = v.elevation_deg * kPi / 180.0;
  return {std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
}

/// The drawing area left of the colour bar, and the camera for it.
Camera camera_for(const RenderParams& p, const Bounds& drawn) {
  const int bar = p.color_bar ? color_bar_width(p.width, p.height) : 0;
  return fit_camera(p.bounds ? *p.bounds : drawn, p.view, p.width - bar, p.height, p.margin);
}

void finish(Image& image, const RenderParams& p) {
  if (p.color_bar) draw_color_bar(image, p.width - color_bar_width(p.width, p.height), *p.color_bar);
}

int thread_count(int requested) {
  return requested > 0 ? requested : omp_get_max_threads();
}

}  // namespace

ViewDirection parse_view(const std::string& text) {
  if (text == "front") return {0, 0};
  if (text == "back") return {180, 0};
  if (text == "left") return {-90, 0};
  if (text == "right") return {90, 0};
  if (text == "top") return {0, 90};
  if (text == "bottom") return {0, -90};
  const std::size_t comma = text.find(',');
  if (comma != std::string::npos) {
    const std::string a = text.substr(0, comma), e = text.substr(comma + 1);
    char *end_a = nullptr, *end_e = nullptr;
    const double az = std::strtod(a.c_str(), &end_a), el = std::strtod(e.c_str(), &end_e);
    if (!a.empty() && !e.empty() && *end_a == '\0' && *end_e == '\0' && std::isfinite(az) && std::isfinite(el)) {
      if (el < -90 || el > 90) throw Error("view '" + text + "': the elevation must be in [-90, 90] degrees");
      return {az, el};
    }
  }
  throw Error("view '" + text + "': expected front, back, left, right, top, bottom or AZIMUTH,ELEVATION (degrees)");
}

Shading parse_shading(const std::string& text) {
  if (text == "flat") return Shading::Flat;
  if (text == "smooth") return Shading::Smooth;
  if (text == "none") return Shading::None;
  throw Error("shading '" + text + "': expected flat, smooth or none");
}

Bounds bounds_of(const std::vector<Vec3>& points) {
  Bounds b;
  bool any = false;
  for (const Vec3& p : points) {
    if (!p.allFinite()) continue;
    if (!any) b.min = b.max = p;
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
    any = true;
  }
  return b;
}

Bounds merge(const Bounds& a, const Bounds& b) {
  return {a.min.cwiseMin(b.min), a.max.cwiseMax(b.max)};
}

int color_bar_width(int width, int height) {
  const int scale = std::max(1, height / 384);
  return std::min(width / 3, 118 * scale);
}

Camera fit_camera(const Bounds& bounds, const ViewDirection& view, double area_width, double height, double margin) {
  Camera c;
  c.towards = direction_of(view);
  const double az = view.azimuth_deg * kPi / 180.0;
  c.right = Vec3(std::cos(az), 0.0, -std::sin(az));  // horizontal, also for top and bottom views
  c.up = c.towards.cross(c.right).normalized();
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? bounds.max.x() : bounds.min.x(), (corner & 2) ? bounds.max.y() : bounds.min.y(),
                 (corner & 4) ? bounds.max.z() : bounds.min.z());
    lo_x = std::min(lo_x, p.dot(c.right));
    hi_x = std::max(hi_x, p.dot(c.right));
    lo_y = std::min(lo_y, p.dot(c.up));
    hi_y = std::max(hi_y, p.dot(c.up));
  }
  const double usable = std::max(0.0, 1.0 - 2.0 * margin);
  const double span_x = hi_x - lo_x, span_y = hi_y - lo_y;
  double scale = std::numeric_limits<double>::infinity();
  if (span_x > 0) scale = std::min(scale, usable * area_width / span_x);
  if (span_y > 0) scale = std::min(scale, usable * height / span_y);
  if (!std::isfinite(scale)) scale = 1.0;  // a single point
  c.scale = scale;
  c.cx = 0.5 * area_width - scale * 0.5 * (lo_x + hi_x);
  c.cy = 0.5 * height + scale * 0.5 * (lo_y + hi_y);
  return c;
}

Image render_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                  const RenderParams& params, const std::vector<Rgb>* face_colors,
                  const std::vector<Rgb>* vertex_colors) {
  check_size(params);
  if (face_colors && face_colors->size() != triangles.size())
    throw Error("render: " + std::to_string(face_colors->size()) + " face colours for " +
                std::to_string(triangles.size()) + " faces");
  if (vertex_colors && vertex_colors->size() != positions.size())
    throw Error("render: " + std::to_string(vertex_colors->size()) + " vertex colours for " +
                std::to_string(positions.size()) + " vertices");
  if (face_colors) vertex_colors = nullptr;
  const int n_vertices = static_cast<int>(positions.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (triangles[f][k] < 0 || triangles[f][k] >= n_vertices)
        throw Error("render: vertex index " + std::to_string(triangles[f][k]) + " out of range", "",
                    "face " + std::to_string(f));

  const int W = params.width, H = params.height;
  const Camera cam = camera_for(params, bounds_of(positions));
  const int threads = thread_count(params.threads);

  // Screen coordinates (float: enough for 16384 pixels) and depth.
  std::vector<float> sx(n_vertices), sy(n_vertices), sz(n_vertices);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int v = 0; v < n_vertices; ++v) {
    const Eigen::Vector2d q = cam.project(positions[v]);
    const bool finite = positions[v].allFinite();
    sx[v] = finite ? static_cast<float>(q.x()) : std::numeric_limits<float>::quiet_NaN();
    sy[v] = static_cast<float>(q.y());
    sz[v] = static_cast<float>(positions[v].dot(cam.towards));
  }

  // Z-buffer pass: every thread owns a band of rows and walks all faces.
  std::vector<float> depth(static_cast<std::size_t>(W) * H, -std::numeric_limits<float>::infinity());
  std::vector<int> face_at(static_cast<std::size_t>(W) * H, -1);
  const int n_faces = static_cast<int>(triangles.size());
  const int bands = std::max(1, std::min(threads, H));
#pragma omp parallel for num_threads(bands) schedule(static, 1)
  for (int band = 0; band < bands; ++band) {
    const int row_begin = static_cast<int>(static_cast<long long>(H) * band / bands);
    const int row_end = static_cast<int>(static_cast<long long>(H) * (band + 1) / bands);
    for (int f = 0; f < n_faces; ++f) {
      const Triangle& t = triangles[f];
      const float x0 = sx[t[0]], y0 = sy[t[0]], x1 = sx[t[1]], y1 = sy[t[1]], x2 = sx[t[2]], y2 = sy[t[2]];
      const float ymin = std::min(y0, std::min(y1, y2)), ymax = std::max(y0, std::max(y1, y2));
      // Pixel rows whose centres (j + 0.5) lie in [ymin, ymax].
      const int j0 = std::max(row_begin, static_cast<int>(std::ceil(ymin - 0.5f)));
      const int j1 = std::min(row_end - 1, static_cast<int>(std::floor(ymax - 0.5f)));
      if (!(j0 <= j1)) continue;  // also skips NaN
      const float xmin = std::min(x0, std::min(x1, x2)), xmax = std::max(x0, std::max(x1, x2));
      const int i0 = std::max(0, static_cast<int>(std::ceil(xmin - 0.5f)));
      const int i1 = std::min(W - 1, static_cast<int>(std::floor(xmax - 0.5f)));
      if (i0 > i1) continue;
      const float area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
      if (area == 0.0f) continue;  // edge-on or degenerate: covers no pixel centre
      const float inv = 1.0f / area;
      const float z0 = sz[t[0]], z1 = sz[t[1]], z2 = sz[t[2]];
      for (int j = j0; j <= j1; ++j) {
        const float py = j + 0.5f;
        for (int i = i0; i <= i1; ++i) {
          const float px = i + 0.5f;
          // Barycentric weights (w0 opposite vertex 0), positive inside for either winding.
          const float w0 = ((x1 - px) * (y2 - py) - (x2 - px) * (y1 - py)) * inv;
          const float w1 = ((x2 - px) * (y0 - py) - (x0 - px) * (y2 - py)) * inv;
          const float w2 = 1.0f - w0 - w1;
          if (w0 < -1e-6f || w1 < -1e-6f || w2 < -1e-6f) continue;  // shared edges: no gaps
          const float z = w0 * z0 + w1 * z1 + w2 * z2;
          const std::size_t k = static_cast<std::size_t>(j) * W + i;
          if (z > depth[k]) {
            depth[k] = z;
            face_at[k] = f;
          }
        }
      }
    }
  }

  // Vertex normals (area-weighted) for smooth shading and interpolated colours.
  std::vector<Vec3> vertex_normals;
  if (params.shading == Shading::Smooth) {
    vertex_normals.assign(n_vertices, Vec3::Zero());
    for (const Triangle& t : triangles) {
      const Vec3 n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
      if (!n.allFinite()) continue;
      for (int k = 0; k < 3; ++k) vertex_normals[t[k]] += n;
    }
    for (Vec3& n : vertex_normals) n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  }

  // Shading pass.
  Image image(W, H, params.background);
  const LightRig rig(cam);
  const bool colored = face_colors || vertex_colors;
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int j = 0; j < H; ++j) {
    for (int i = 0; i < W; ++i) {
      const int f = face_at[static_cast<std::size_t>(j) * W + i];
      if (f < 0) continue;
      const Triangle& t = triangles[f];
      const float px = i + 0.5f, py = j + 0.5f;
      const float x0 = sx[t[0]], y0 = sy[t[0]], x1 = sx[t[1]], y1 = sy[t[1]], x2 = sx[t[2]], y2 = sy[t[2]];
      const float inv = 1.0f / ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0));
      const float w0 = ((x1 - px) * (y2 - py) - (x2 - px) * (y1 - py)) * inv;
      const float w1 = ((x2 - px) * (y0 - py) - (x0 - px) * (y2 - py)) * inv;
      const float w2 = 1.0f - w0 - w1;
      Rgb base = params.surface;
      if (face_colors) {
        base = (*face_colors)[f];
      } else if (vertex_colors) {
        for (int k = 0; k < 3; ++k)
          base[k] = clamp_byte(w0 * (*vertex_colors)[t[0]][k] + w1 * (*vertex_colors)[t[1]][k] +
                               w2 * (*vertex_colors)[t[2]][k]);
      }
      Rgb color = base;
      if (params.shading != Shading::None) {
        Vec3 n;
        if (params.shading == Shading::Smooth) {
          n = w0 * vertex_normals[t[0]] + w1 * vertex_normals[t[1]] + w2 * vertex_normals[t[2]];
        } else {
          n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
        }
        const double length = n.norm();
        n = length > 0 ? Vec3(n / length) : cam.towards;
        color = shade(base, rig.light(n, cam.towards), colored);
      }
      if (params.wireframe) {
        // Distance in pixels from the centre to the nearest edge line: w_k times the height over edge k.
        const float twice_area = std::abs(1.0f / inv);
        const float e0 = std::hypot(x2 - x1, y2 - y1), e1 = std::hypot(x0 - x2, y0 - y2),
                    e2 = std::hypot(x1 - x0, y1 - y0);
        const float d = std::min({w0 * twice_area / std::max(e0, 1e-6f), w1 * twice_area / std::max(e1, 1e-6f),
                                  w2 * twice_area / std::max(e2, 1e-6f)});
        if (d < 0.6f) {
          const float a = d < 0.35f ? 0.85f : 0.45f;
          for (int k = 0; k < 3; ++k) color[k] = clamp_byte((1 - a) * color[k] + a * params.wire[k]);
        }
      }
      image.set(i, j, color);
    }
  }
  finish(image, params);
  return image;
}

Image render_points(const std::vector<Vec3>& points, const RenderParams& params, const std::vector<Vec3>* normals,
                    const std::vector<Rgb>* colors) {
  check_size(params);
  if (normals && normals->size() != points.size())
    throw Error("render: " + std::to_string(normals->size()) + " normals for " + std::to_string(points.size()) +
                " points");
  if (colors && colors->size() != points.size())
    throw Error("render: " + std::to_string(colors->size()) + " colours for " + std::to_string(points.size()) +
                " points");
  const int W = params.width, H = params.height;
  const Bounds drawn = bounds_of(points);
  const Camera cam = camera_for(params, drawn);
  const double size = params.point_size > 0 ? params.point_size : std::max(2.0, H / 256.0);
  const int half_lo = static_cast<int>(std::floor((size - 1) / 2)),
            half_hi = static_cast<int>(std::ceil((size - 1) / 2));
  std::vector<float> depth(static_cast<std::size_t>(W) * H, -std::numeric_limits<float>::infinity());
  std::vector<int> point_at(static_cast<std::size_t>(W) * H, -1);
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite()) continue;
    const Eigen::Vector2d q = cam.project(points[k]);
    const int ci = static_cast<int>(std::floor(q.x())), cj = static_cast<int>(std::floor(q.y()));
    const float z = static_cast<float>(points[k].dot(cam.towards));
    for (int j = std::max(0, cj - half_lo); j <= std::min(H - 1, cj + half_hi); ++j)
      for (int i = std::max(0, ci - half_lo); i <= std::min(W - 1, ci + half_hi); ++i) {
        const std::size_t p = static_cast<std::size_t>(j) * W + i;
        if (z > depth[p]) {
          depth[p] = z;
          point_at[p] = static_cast<int>(k);
        }
      }
  }
  Image image(W, H, params.background);
  const LightRig rig(cam);
  const double z_near = drawn.max.dot(cam.towards), z_far = drawn.min.dot(cam.towards);
  double lo = std::min(z_near, z_far), hi = std::max(z_near, z_far);
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 c((corner & 1) ? drawn.max.x() : drawn.min.x(), (corner & 2) ? drawn.max.y() : drawn.min.y(),
                 (corner & 4) ? drawn.max.z() : drawn.min.z());
    lo = std::min(lo, c.dot(cam.towards));
    hi = std::max(hi, c.dot(cam.towards));
  }
  for (std::size_t p = 0; p < point_at.size(); ++p) {
    const int k = point_at[p];
    if (k < 0) continue;
    const Rgb base = colors ? (*colors)[k] : params.surface;
    Rgb color = base;
    if (params.shading != Shading::None) {
      if (normals && (*normals)[k].allFinite() && (*normals)[k].norm() > 0) {
        color = shade(base, rig.light((*normals)[k].normalized(), cam.towards), colors != nullptr);
      } else {  // near points bright, far points dark
        const double t = hi > lo ? (depth[p] - lo) / (hi - lo) : 1.0;
        color = shade(base, {0.35 + 0.75 * t, 0.0}, colors != nullptr);
      }
    }
    image.set(static_cast<int>(p % W), static_cast<int>(p / W), color);
  }
  finish(image, params);
  return image;
}

}  // namespace gmnf

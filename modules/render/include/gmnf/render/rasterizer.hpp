#pragma once
/// Headless software rendering of triangle meshes and point clouds: an
/// orthographic camera fitted to a bounding box, a z-buffer, flat or smooth
/// shading under a fixed three-light rig, optional wireframe, and optional
/// per-face or per-vertex colours (e.g. error colours from gmnf::error_color).
#include <optional>
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/render/image.hpp"

namespace gmnf {

/// Direction the camera looks from, in degrees. Azimuth turns about +y from
/// the front (+z, 0) towards the right (+x, 90); elevation raises the camera
/// towards +y (90: from the top). The camera's up is +y (for top and bottom
/// views: -z and +z).
struct ViewDirection {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
};

/// "front" (0, 0), "back" (180, 0), "left" (-90, 0), "right" (90, 0), "top"
/// (0, 90), "bottom" (0, -90), or "AZIMUTH,ELEVATION" in degrees (elevation in
/// [-90, 90]). Throws gmnf::Error naming the text otherwise.
ViewDirection parse_view(const std::string& text);

/// Axis-aligned box the camera is fitted to.
struct Bounds {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
};
/// Bounds of the finite points (an empty box at 0 when there is none).
Bounds bounds_of(const std::vector<Vec3>& points);
/// The smallest box holding both.
Bounds merge(const Bounds& a, const Bounds& b);

enum class Shading {
  Flat,    ///< one normal per face: facets and sharp edges show as in the paper's figures
  Smooth,  ///< area-weighted vertex normals interpolated per pixel
  None,    ///< unlit: the base colour as it is (for checking colours)
};
/// "flat", "smooth", "none"; throws gmnf::Error otherwise.
Shading parse_shading(const std::string& text);

/// A colour ramp drawn at the right edge of the image with its scale and unit.
struct ColorBar {
  std::vector<Rgb> ramp;  ///< colours from min_value (first) to max_value (last), at least 2
  double min_value = 0.0;
  double max_value = 1.0;
  std::string label;  ///< e.g. "normal error (degrees)"; drawn above the bar
};

struct RenderParams {
  int width = 1024;    ///< pixels
  int height = 768;    ///< pixels
  ViewDirection view;  ///< front
  Shading shading = Shading::Flat;
  bool wireframe = false;  ///< draw the visible triangle edges
  Rgb background = {255, 255, 255};
  Rgb surface = {190, 196, 204};  ///< colour of faces without colours of their own
  Rgb wire = {40, 40, 48};
  double margin = 0.04;     ///< free fraction of the drawing area on each side
  double point_size = 0.0;  ///< points: square side in pixels; 0: height / 256, at least 2
  /// Box the camera is fitted to; none: the bounds of what is drawn. Pass the
  /// same box to render several meshes from the same camera.
  std::optional<Bounds> bounds;
  /// Drawn at the right; the mesh is then fitted into the rest of the image.
  std::optional<ColorBar> color_bar;
  int threads = 0;  ///< OpenMP threads; 0: the default. The image does not depend on it.
};

/// Orthographic camera: pixel (x, y) of a point p is (cx + s p.right, cy - s p.up),
/// with pixel centres at integer + 0.5; depth p.towards grows towards the viewer.
struct Camera {
  Vec3 right = Vec3::UnitX();
  Vec3 up = Vec3::UnitY();
  Vec3 towards = Vec3::UnitZ();  ///< from the scene to the camera
  double scale = 1.0;            ///< pixels per unit
  double cx = 0.0, cy = 0.0;     ///< pixel position of the origin
  Eigen::Vector2d project(const Vec3& p) const { return {cx + scale * p.dot(right), cy - scale * p.dot(up)}; }
};

/// The camera looking from `view` whose projection of the box's eight corners
/// is centred in the area [0, area_width] x [0, height] and fills it up to
/// `margin` on the limiting side.
Camera fit_camera(const Bounds& bounds, const ViewDirection& view, double area_width, double height, double margin);

/// Width in pixels of the strip a colour bar takes at the right of an image of this size.
int color_bar_width(int width, int height);

/// Renders a triangle mesh. Optional colours: `face_colors` (one per
/// triangle) or `vertex_colors` (one per position, interpolated); face colours
/// win when both are given. Faces are lit from both sides (scans are open).
/// Throws gmnf::Error for a bad size (1 to 16384 per side), colour arrays of
/// the wrong length, or an index out of range.
Image render_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                  const RenderParams& params, const std::vector<Rgb>* face_colors = nullptr,
                  const std::vector<Rgb>* vertex_colors = nullptr);

/// Renders points as squares of params.point_size pixels, depth-tested; lit
/// like faces when `normals` (one per point) is given, else shaded by depth.
/// Non-finite points are skipped.
Image render_points(const std::vector<Vec3>& points, const RenderParams& params,
                    const std::vector<Vec3>* normals = nullptr, const std::vector<Rgb>* colors = nullptr);

}  // namespace gmnf

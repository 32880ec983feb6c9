#pragma once
/// Error of a denoised mesh against its ground truth: the normal error delta
/// and the distances D_mean, D_max of Zhang et al. 2015, Sec. 4.2, plus flipped
/// and degenerate faces and per-element errors for error-coloured meshes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// How a result face finds its ground-truth face.
enum class Correspondence {
  Automatic,  ///< Index when both meshes have the same vertex count and the same triangles, else Closest
  Index,      ///< face i against face i (throws gmnf::Error when the triangles differ)
  Closest,    ///< the ground-truth face closest to the result face's centroid (exact, via a BVH)
};

/// "index" or "closest" ("automatic" for Automatic).
const char* correspondence_name(Correspondence c);

struct EvaluationParams {
  Correspondence correspondence = Correspondence::Automatic;
  /// A face is degenerate when it repeats a vertex or |(b - a) x (c - a)| <=
  /// degenerate_tolerance x (its longest edge)^2, i.e. its smallest angle is
  /// below about this many radians. Degenerate faces take no part in delta.
  double degenerate_tolerance = 1e-12;
};

/// Everything evaluate() measured. Distances are absolute (in the meshes'
/// unit) unless named *_rel (divided by the ground truth's bounding-box diagonal).
struct EvaluationReport {
  static constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();
  std::size_t faces = 0;     ///< result faces
  std::size_t vertices = 0;  ///< result vertices
  Correspondence correspondence = Correspondence::Index;  ///< the one used: Index or Closest

  // A metric that is undefined is NaN (and null in summary_fields()), never a
  // number that looks measured: delta when no face could be compared, the
  // distances for a result without vertices, the relative ones when the
  // truth's diagonal is 0.
  double mean_angle_deg = kUndefined;  ///< delta: mean over compared faces of the normal angle, degrees
  std::size_t compared_faces = 0;   ///< faces counted in delta (neither it nor its match degenerate)
  double d_mean = kUndefined;       ///< mean over result vertices of the distance to the truth surface
  double d_max = kUndefined;        ///< maximum of the same
  double d_mean_rel = kUndefined;
  double d_max_rel = kUndefined;
  double truth_diagonal = 0.0;      ///< bounding-box diagonal of the ground truth
  std::size_t flipped_faces = 0;    ///< compared faces whose normal has a negative dot with their match's
  std::size_t degenerate_faces = 0; ///< degenerate result faces
  std::size_t truth_degenerate_faces = 0;

  std::vector<double> face_angle_deg;   ///< per result face; NaN when not compared
  std::vector<int> face_match;          ///< per result face: its ground-truth face
  std::vector<double> vertex_distance;  ///< per result vertex: distance to the truth surface
  std::vector<double> vertex_angle_deg; ///< per result vertex: mean angle of its compared faces (NaN if none)

  double seconds_index = 0.0;      ///< building the BVH over the ground truth
  double seconds_distances = 0.0;  ///< D_mean and D_max
  double seconds_angles = 0.0;     ///< correspondence and delta
};

/// Compares `result` with `truth`. Throws gmnf::Error when the truth has no
/// faces, a coordinate is not finite, an index is out of range, or Index
/// correspondence is asked for meshes whose triangles differ. Runs on all
/// OpenMP threads; the numbers do not depend on their count.
EvaluationReport evaluate(const TriangleSoup& result, const TriangleSoup& truth, const EvaluationParams& params = {});

/// The summary of a report as (key, value) pairs, in the order and with the
/// names of `gmnf evaluate --json`: faces, vertices, correspondence,
/// mean_angle_deg, d_mean, d_max, d_mean_rel, d_max_rel, flipped_faces,
/// degenerate_faces. Writers (JSON, CSV, Markdown) share these keys.
/// A metric that is undefined is nullptr (JSON null, "n/a" in tables), never
/// NaN: mean_angle_deg when no face could be compared (compared_faces == 0,
/// every face or its match degenerate), d_mean and d_max for a result without
/// vertices, d_mean_rel and d_max_rel when the truth's bounding-box diagonal is 0.
using SummaryValue = std::variant<std::size_t, double, std::string, std::nullptr_t>;
std::vector<std::pair<std::string, SummaryValue>> summary_fields(const EvaluationReport& report);

/// Blue (0) to red (max_value) through cyan, green and yellow; values above
/// max_value are red, NaN is grey. max_value <= 0 maps everything to blue.
std::array<std::uint8_t, 3> error_color(double value, double max_value);
std::vector<std::array<std::uint8_t, 3>> error_colors(const std::vector<double>& values, double max_value);
/// `count` (>= 2) colours of error_color from 0 to max, evenly spaced: the ramp of a colour bar.
std::vector<std::array<std::uint8_t, 3>> error_color_ramp(int count = 65);

/// Per result face: the mean of its corners' vertex_distance (NaN when the
/// report has no distances), the distance counterpart of face_angle_deg.
std::vector<double> face_distance(const EvaluationReport& report, const std::vector<Triangle>& triangles);
/// The largest value that is not NaN (0 when there is none): the default
/// colour scale of `gmnf evaluate --colored` and `gmnf render --truth`.
double largest_value(const std::vector<double>& values);

}  // namespace gmnf

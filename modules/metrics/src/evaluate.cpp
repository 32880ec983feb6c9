#include "gmnf/metrics/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/metrics/triangle_bvh.hpp"

namespace gmnf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegreesPerRadian = 57.295779513082320876798154814105;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void validate(const TriangleSoup& soup, const char* which) {
  for (std::size_t v = 0; v < soup.positions.size(); ++v)
    if (!soup.positions[v].allFinite())
      throw Error(std::string("non-finite coordinate in the ") + which, {}, "vertex " + std::to_string(v));
  const int n = static_cast<int>(soup.positions.size());
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || i >= n)
        throw Error(std::string("vertex index out of range in the ") + which, {}, "face " + std::to_string(f));
}

/// Unit normals, zero for degenerate faces (see EvaluationParams::degenerate_tolerance).
std::vector<Vec3> normals_or_zero(const TriangleSoup& soup, double tolerance, std::size_t& degenerate) {
  std::vector<Vec3> normals(soup.triangles.size());
  degenerate = 0;
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    const Triangle& t = soup.triangles[f];
    const Vec3& a = soup.positions[t[0]];
    const Vec3& b = soup.positions[t[1]];
    const Vec3& c = soup.positions[t[2]];
    const Vec3 n = triangle_area_vector(a, b, c);
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double length = n.norm();
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
    if (repeated || !(length > tolerance * longest2)) {
      normals[f] = Vec3::Zero();
      ++degenerate;
    } else {
      normals[f] = n / length;
    }
  }
  return normals;
}

bool same_topology(const TriangleSoup& a, const TriangleSoup& b) {
  return a.positions.size() == b.positions.size() && a.triangles == b.triangles;
}

}  // namespace

const char* correspondence_name(Correspondence c) {
  switch (c) {
    case Correspondence::Index: return "index";
    case Correspondence::Closest: return "closest";
    case Correspondence::Automatic: break;
  }
  return "automatic";
}

EvaluationReport evaluate(const TriangleSoup& result, const TriangleSoup& truth, const EvaluationParams& params) {
  validate(result, "result");
  validate(truth, "ground truth");
  if (truth.triangles.empty()) throw Error("the ground truth has no faces", {}, "truth");
  if (!(params.degenerate_tolerance >= 0.0))
    throw Error("degenerate_tolerance must be >= 0", {}, "degenerate_tolerance");

  EvaluationReport report;
  report.faces = result.triangles.size();
  report.vertices = result.positions.size();
  const bool same = same_topology(result, truth);
  if (params.correspondence == Correspondence::Index && !same)
    throw Error("index correspondence needs the same vertex count and the same triangles in both meshes", {},
                "correspondence");
  report.correspondence = params.correspondence == Correspondence::Automatic
                              ? (same ? Correspondence::Index : Correspondence::Closest)
                              : params.correspondence;

  auto start = std::chrono::steady_clock::now();
  const TriangleBVH bvh(truth);
  report.seconds_index = seconds_since(start);
  report.truth_diagonal = bounding_box(truth.positions).diagonal();

  // D_mean, D_max: exact point-to-surface distances of the result's vertices.
  start = std::chrono::steady_clock::now();
  const auto vertex_count = static_cast<std::ptrdiff_t>(result.positions.size());
  report.vertex_distance.resize(result.positions.size());
#pragma omp parallel for schedule(dynamic, 4096)
  for (std::ptrdiff_t v = 0; v < vertex_count; ++v)
    report.vertex_distance[v] = std::sqrt(bvh.closest(result.positions[v]).squared_distance);
  // Summed in vertex order: the same numbers for any thread count.
  double sum = 0.0, largest = 0.0;
  for (double d : report.vertex_distance) {
    sum += d;
    largest = std::max(largest, d);
  }
  if (vertex_count > 0) report.d_mean = sum / static_cast<double>(vertex_count), report.d_max = largest;
  if (report.truth_diagonal > 0.0 && vertex_count > 0) {
    report.d_mean_rel = report.d_mean / report.truth_diagonal;
    report.d_max_rel = report.d_max / report.truth_diagonal;
  }
  report.seconds_distances = seconds_since(start);

  // delta: angle between matched face normals; atan2(|n x m|, n . m) stays accurate near 0 where acos does not.
  start = std::chrono::steady_clock::now();
  const std::vector<Vec3> result_normals = normals_or_zero(result, params.degenerate_tolerance, report.degenerate_faces);
  const std::vector<Vec3> truth_normals =
      normals_or_zero(truth, params.degenerate_tolerance, report.truth_degenerate_faces);
  const auto face_count = static_cast<std::ptrdiff_t>(result.triangles.size());
  report.face_match.resize(result.triangles.size());
  report.face_angle_deg.assign(result.triangles.size(), kNaN);
  const bool by_index = report.correspondence == Correspondence::Index;
#pragma omp parallel for schedule(dynamic, 4096)
  for (std::ptrdiff_t f = 0; f < face_count; ++f) {
    const Triangle& t = result.triangles[f];
    int match = static_cast<int>(f);
    if (!by_index) {
      const Vec3 centroid = (result.positions[t[0]] + result.positions[t[1]] + result.positions[t[2]]) / 3.0;
      match = bvh.closest(centroid).face;
    }
    report.face_match[f] = match;
    const Vec3& n = result_normals[f];
    const Vec3& m = truth_normals[match];
    if (n.squaredNorm() == 0.0 || m.squaredNorm() == 0.0) continue;
    report.face_angle_deg[f] = std::atan2(n.cross(m).norm(), n.dot(m)) * kDegreesPerRadian;
  }
  double angle_sum = 0.0;
  std::vector<double> vertex_angle_sum(result.positions.size(), 0.0);
  std::vector<int> vertex_angle_count(result.positions.size(), 0);
  for (std::ptrdiff_t f = 0; f < face_count; ++f) {
    const double angle = report.face_angle_deg[f];
    if (std::isnan(angle)) continue;
    ++report.compared_faces;
    angle_sum += angle;
    if (result_normals[f].dot(truth_normals[report.face_match[f]]) < 0.0) ++report.flipped_faces;
    for (int v : result.triangles[f]) {
      vertex_angle_sum[v] += angle;
      ++vertex_angle_count[v];
    }
  }
  if (report.compared_faces) report.mean_angle_deg = angle_sum / static_cast<double>(report.compared_faces);
  report.vertex_angle_deg.resize(result.positions.size());
  for (std::size_t v = 0; v < result.positions.size(); ++v)
    report.vertex_angle_deg[v] = vertex_angle_count[v] ? vertex_angle_sum[v] / vertex_angle_count[v] : kNaN;
  report.seconds_angles = seconds_since(start);
  return report;
}

std::vector<std::pair<std::string, SummaryValue>> summary_fields(const EvaluationReport& r) {
  // Undefined metrics (NaN in the report) are null.
  auto defined = [](double value) { return std::isnan(value) ? SummaryValue(nullptr) : SummaryValue(value); };
  return {{"faces", r.faces},
          {"vertices", r.vertices},
          {"correspondence", std::string(correspondence_name(r.correspondence))},
          {"mean_angle_deg", defined(r.mean_angle_deg)},
          {"d_mean", defined(r.d_mean)},
          {"d_max", defined(r.d_max)},
          {"d_mean_rel", defined(r.d_mean_rel)},
          {"d_max_rel", defined(r.d_max_rel)},
          {"flipped_faces", r.flipped_faces},
          {"degenerate_faces", r.degenerate_faces}};
}

std::array<std::uint8_t, 3> error_color(double value, double max_value) {
  if (std::isnan(value)) return {128, 128, 128};
  const double t = max_value > 0.0 ? std::min(1.0, std::max(0.0, value / max_value)) : 0.0;
  // Piecewise linear through blue, cyan, green, yellow, red.
  static const double stops[5][3] = {{0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  const double x = t * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const double u = x - i;
  std::array<std::uint8_t, 3> color{};
  for (int k = 0; k < 3; ++k)
    color[k] = static_cast<std::uint8_t>(std::lround(stops[i][k] + u * (stops[i + 1][k] - stops[i][k])));
  return color;
}

std::vector<std::array<std::uint8_t, 3>> error_colors(const std::vector<double>& values, double max_value) {
  std::vector<std::array<std::uint8_t, 3>> colors(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) colors[i] = error_color(values[i], max_value);
  return colors;
}

std::vector<std::array<std::uint8_t, 3>> error_color_ramp(int count) {
  count = std::max(2, count);
  std::vector<std::array<std::uint8_t, 3>> ramp(count);
  for (int i = 0; i < count; ++i) ramp[i] = error_color(static_cast<double>(i) / (count - 1), 1.0);
  return ramp;
}

std::vector<double> face_distance(const EvaluationReport& report, const std::vector<Triangle>& triangles) {
  std::vector<double> values(triangles.size(), std::numeric_limits<double>::quiet_NaN());
  const std::size_t n = report.vertex_distance.size();
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    if (static_cast<std::size_t>(t[0]) < n && static_cast<std::size_t>(t[1]) < n && static_cast<std::size_t>(t[2]) < n)
      values[f] = (report.vertex_distance[t[0]] + report.vertex_distance[t[1]] + report.vertex_distance[t[2]]) / 3.0;
  }
  return values;
}

double largest_value(const std::vector<double>& values) {
  double largest = 0.0;
  for (double v : values)
    if (!std::isnan(v)) largest = std::max(largest, v);
  return largest;
}

}  // namespace gmnf

#pragma once
// Private helpers shared by the comparison denoisers (not installed, not public API).
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/mesh.hpp"
#include "gmnf/filter/denoise_report.hpp"

namespace gmnf::detail {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Sets OpenMP's thread count for the scope of one call, restoring it after.
class ScopedThreads {
 public:
  explicit ScopedThreads(int threads) : previous_(omp_get_max_threads()) {
    if (threads > 0) omp_set_num_threads(threads);
  }
  ~ScopedThreads() { omp_set_num_threads(previous_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int previous_;
};

/// Throws unless the mesh has faces, finite coordinates and indices in range.
inline void check_mesh(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles) {
  if (triangles.empty()) throw Error("the mesh has no faces");
  for (std::size_t v = 0; v < positions.size(); ++v)
    if (!positions[v].allFinite()) throw Error("non-finite coordinate", "", "vertex " + std::to_string(v));
  const int n = static_cast<int>(positions.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int v : triangles[f])
      if (v < 0 || v >= n) throw Error("vertex index " + std::to_string(v) + " out of range", "", "face " + std::to_string(f));
}

inline void require_positive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw Error(std::string(name) + " must be a positive number, got " + std::to_string(value));
}
inline void require_non_negative(const char* name, int value) {
  if (value < 0) throw Error(std::string(name) + " must be >= 0, got " + std::to_string(value));
}
inline void require_non_negative(const char* name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw Error(std::string(name) + " must be a number >= 0, got " + std::to_string(value));
}

/// The common start of every comparison denoiser: checks the mesh, starts the
/// clock, sets the thread count for the call's scope and fills the report's
/// sizes. elapsed() is the time since it began.
class DenoiseRun {
 public:
  DenoiseRun(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles, int threads)
      : threads_((check_mesh(positions, triangles), threads)) {
    report.faces = triangles.size();
    report.vertices = positions.size();
    report.threads = omp_get_max_threads();
  }
  double elapsed() const { return seconds_since(start_); }
  DenoiseReport report;

 private:
  Clock::time_point start_ = Clock::now();
  ScopedThreads threads_;
};

/// Unit normals (zero for zero-area faces), areas and centroids of every face.
inline void face_geometry(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                          std::vector<Vec3>& normals, std::vector<double>& areas, std::vector<Vec3>& centroids) {
  const long long face_count = static_cast<long long>(triangles.size());
  resize_huge(normals, triangles.size());
  resize_huge(areas, triangles.size());
  resize_huge(centroids, triangles.size());
#pragma omp parallel for schedule(static)
  for (long long f = 0; f < face_count; ++f) {
    const std::size_t fs = static_cast<std::size_t>(f);
    const Triangle& t = triangles[fs];
    const Vec3 cross = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
    const double length = cross.norm();
    normals[fs] = length > 0.0 ? Vec3(cross / length) : Vec3::Zero();
    areas[fs] = 0.5 * length;
    centroids[fs] = (positions[t[0]] + positions[t[1]] + positions[t[2]]) / 3.0;
  }
}

}  // namespace gmnf::detail

#include "gmnf/filter/residual_whiteness.hpp"

#include <omp.h>

#include <cmath>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"

namespace gmnf {

ResidualCorrelation residual_correlation(const std::vector<Vec3>& input, const std::vector<Vec3>& current,
                                         const std::vector<Triangle>& triangles, const CsrLists& vertex_faces,
                                         const CsrLists& vertex_neighbors) {
  const std::size_t n = current.size();
  if (input.size() != n || vertex_neighbors.lists() != n || vertex_faces.lists() != n)
    throw Error("residual_correlation: input positions, current positions and neighbour lists differ in size");
  std::vector<double> residual(n);
  const long long count = static_cast<long long>(n);
  // Gathered per vertex (each face's cross product three times) rather than
  // scattered from the faces: no write conflicts, so it runs in parallel.
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < count; ++i) {
    const std::size_t v = static_cast<std::size_t>(i);
    Vec3 normal = Vec3::Zero();  // area-weighted
    for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f) {
      const Triangle& t = triangles[static_cast<std::size_t>(*f)];
      normal += triangle_area_vector(current[t[0]], current[t[1]], current[t[2]]);
    }
    const double length = normal.norm();
    residual[v] = length > 0.0 ? normal.dot(input[v] - current[v]) / length : 0.0;
  }
  long long agree = 0, edges = 0;
  double product = 0.0, magnitude = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : agree, edges, product, magnitude)
  for (long long i = 0; i < count; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    const double ru = residual[u];
    const int su = (ru > 0.0) - (ru < 0.0);
    for (const int* w = vertex_neighbors.begin(u); w != vertex_neighbors.end(u); ++w) {
      if (*w <= i) continue;  // each edge once
      const double rw = residual[static_cast<std::size_t>(*w)];
      agree += su * ((rw > 0.0) - (rw < 0.0));
      ++edges;
      product += ru * rw;
      magnitude += std::abs(ru * rw);
    }
  }
  ResidualCorrelation c;
  if (edges > 0) c.by_sign = static_cast<double>(agree) / static_cast<double>(edges);
  if (magnitude > 0.0) c.by_value = product / magnitude;
  return c;
}

}  // namespace gmnf

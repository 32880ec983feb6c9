#include "gmnf/filter/residual_whiteness.hpp"

#include <omp.h>

#include <cmath>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/ordered_sums.hpp"

namespace gmnf {

ResidualCorrelation residual_correlation(const std::vector<Vec3>& input, const std::vector<Vec3>& current,
                                         const std::vector<Triangle>& triangles, const CsrLists& vertex_faces,
                                         const CsrLists& vertex_neighbors, ResidualWorkspace* workspace) {
  const std::size_t n = current.size();
  if (input.size() != n || vertex_neighbors.lists() != n || vertex_faces.lists() != n)
    throw Error("residual_correlation: input positions, current positions and neighbour lists differ in size");
  ResidualWorkspace local;
  ResidualWorkspace& w = workspace ? *workspace : local;
  resize_huge(w.area_vectors, triangles.size());
  resize_huge(w.residuals, n);
  const long long count = static_cast<long long>(n);
  const long long face_count = static_cast<long long>(triangles.size());
  long long agree = 0, edges = 0;
  OrderedSums<2> products(count);  // sum of r_u r_v and of |r_u r_v|, the same on any thread count
#pragma omp parallel reduction(+ : agree, edges)
  {
    OrderedSums<2>::Accumulator sum(products);
    // Each face's area vector once, then summed per vertex (gathered, so
    // without write conflicts).
#pragma omp for schedule(static)
    for (long long f = 0; f < face_count; ++f) {
      const Triangle& t = triangles[static_cast<std::size_t>(f)];
      w.area_vectors[static_cast<std::size_t>(f)] = triangle_area_vector(current[t[0]], current[t[1]], current[t[2]]);
    }
#pragma omp for schedule(static)
    for (long long i = 0; i < count; ++i) {
      const std::size_t v = static_cast<std::size_t>(i);
      Vec3 normal = Vec3::Zero();  // area-weighted
      for (const int* f = vertex_faces.begin(v); f != vertex_faces.end(v); ++f)
        normal += w.area_vectors[static_cast<std::size_t>(*f)];
      const double length = normal.norm();
      w.residuals[v] = length > 0.0 ? normal.dot(input[v] - current[v]) / length : 0.0;
    }
#pragma omp for schedule(static, products.group)
    for (long long i = 0; i < count; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      const double ru = w.residuals[u];
      const int su = (ru > 0.0) - (ru < 0.0);
      for (const int* v = vertex_neighbors.begin(u); v != vertex_neighbors.end(u); ++v) {
        if (*v <= i) continue;  // each edge once
        const double rv = w.residuals[static_cast<std::size_t>(*v)];
        agree += su * ((rv > 0.0) - (rv < 0.0));
        ++edges;
        sum.add(i, {ru * rv, std::abs(ru * rv)});
      }
    }
  }
  const std::array<double, 2> sums = products.total();
  const double product = sums[0], magnitude = sums[1];
  ResidualCorrelation c;
  if (edges > 0) c.by_sign = static_cast<double>(agree) / static_cast<double>(edges);
  if (magnitude > 0.0) c.by_value = product / magnitude;
  return c;
}

}  // namespace gmnf

#include "gmnf/filter/residual_whiteness.hpp"

#include <omp.h>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"

namespace gmnf {

double residual_sign_correlation(const std::vector<Vec3>& input, const std::vector<Vec3>& current,
                                 const std::vector<Triangle>& triangles, const CsrLists& vertex_neighbors) {
  const std::size_t n = current.size();
  if (input.size() != n || vertex_neighbors.lists() != n)
    throw Error("residual_sign_correlation: input positions, current positions and neighbour lists differ in size");
  const std::vector<Vec3> normal = vertex_normals(current, triangles);  // area-weighted
  std::vector<signed char> sign(n);
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < count; ++i) {
    const std::size_t v = static_cast<std::size_t>(i);
    const double r = normal[v].dot(input[v] - current[v]);
    sign[v] = static_cast<signed char>((r > 0.0) - (r < 0.0));
  }
  long long agree = 0, edges = 0;
#pragma omp parallel for schedule(static) reduction(+ : agree, edges)
  for (long long i = 0; i < count; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    for (const int* w = vertex_neighbors.begin(u); w != vertex_neighbors.end(u); ++w) {
      if (*w <= i) continue;  // each edge once
      agree += sign[u] * sign[static_cast<std::size_t>(*w)];
      ++edges;
    }
  }
  return edges > 0 ? static_cast<double>(agree) / static_cast<double>(edges) : 0.0;
}

}  // namespace gmnf

#include "gmnf/filter/boundary_drift.hpp"

#include <algorithm>
#include <cmath>

#include "gmnf/core/error.hpp"

namespace gmnf {

std::size_t limit_boundary_drift(std::vector<Vec3>& positions, const std::vector<Vec3>& start,
                                 const std::vector<std::uint8_t>& boundary_vertex, double quantile) {
  if (start.size() != positions.size() || boundary_vertex.size() != positions.size())
    throw Error("limit_boundary_drift: positions, start positions and boundary flags differ in size");
  if (!(quantile >= 0.0 && quantile <= 1.0)) throw Error("limit_boundary_drift: quantile must be in [0, 1]");
  std::vector<double> interior;
  interior.reserve(positions.size());
  bool any_boundary = false;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (boundary_vertex[v]) any_boundary = true;
    else interior.push_back((positions[v] - start[v]).norm());
  }
  if (!any_boundary) return 0;
  double cap = 0.0;  // no interior vertex: nothing says how far a vertex may move
  if (!interior.empty()) {
    const auto rank = static_cast<std::size_t>(std::floor(quantile * static_cast<double>(interior.size() - 1)));
    std::nth_element(interior.begin(), interior.begin() + static_cast<std::ptrdiff_t>(rank), interior.end());
    cap = interior[rank];
  }
  std::size_t limited = 0;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (!boundary_vertex[v]) continue;
    const Vec3 displacement = positions[v] - start[v];
    const double length = displacement.norm();
    if (length <= cap) continue;
    positions[v] = start[v] + displacement * (cap / length);
    ++limited;
  }
  return limited;
}

}  // namespace gmnf

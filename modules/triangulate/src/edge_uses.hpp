#pragma once
// The edges of a triangle soup, each use once, grouped by edge.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "gmnf/core/edge_use_sort.hpp"
#include "gmnf/core/mesh.hpp"

namespace gmnf::detail {

/// Undirected key of the edge (a, b).
inline std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)), hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

/// (edge key, face) for every edge of every face (repeated corners skipped),
/// sorted, so that the uses of one edge are next to each other.
inline std::vector<std::pair<std::uint64_t, int>> sorted_edge_uses(const std::vector<Triangle>& triangles) {
  std::vector<std::pair<std::uint64_t, int>> uses;
  uses.reserve(3 * triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = triangles[f][c], b = triangles[f][(c + 1) % 3];
      if (a != b) uses.emplace_back(edge_key(a, b), static_cast<int>(f));
    }
  sort_edge_uses(uses, [](const auto& u) { return u.first; });  // in face order: std::sort's order
  return uses;
}

/// Calls on_edge(first, last) for each run [first, last) of uses of one edge.
template <typename OnEdge>
void for_each_edge(const std::vector<std::pair<std::uint64_t, int>>& uses, OnEdge&& on_edge) {
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i + 1;
    while (j < uses.size() && uses[j].first == uses[i].first) ++j;
    on_edge(i, j);
    i = j;
  }
}

}  // namespace gmnf::detail

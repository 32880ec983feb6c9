#pragma once
/// Sorting the edge uses of a triangle soup (one entry per edge of every face,
/// keyed by the edge's two vertices) in linear time at the usual valences: the
/// order std::sort gives by (key, face), used to group the uses of each edge.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gmnf {

/// Sorts `uses` by key_of(use), a 64-bit key of (smaller vertex << 32 |
/// larger vertex; negative indices cast to unsigned), keeping the given order
/// among equal keys. With the uses given in face order this is the order of
/// std::sort by (key, face). A counting sort on the smaller vertex (stable),
/// then, within each vertex's uses, an insertion sort by key where they are
/// few (the usual valences) and std::stable_sort where they are many (a fan of
/// 100,000 faces around one vertex would take the insertion sort quadratic
/// time), both stable. Where the smaller vertices reach far beyond the uses'
/// count (a negative index, or a counting table mostly empty), std::stable_sort
/// by key alone.
template <typename Use, typename KeyOf>
void sort_edge_uses(std::vector<Use>& uses, KeyOf key_of) {
  constexpr std::size_t kInsertionRun = 32;
  auto by_key = [&](const Use& a, const Use& b) { return key_of(a) < key_of(b); };
  std::size_t vertex_bound = 0;  // one past the largest smaller vertex
  for (const Use& u : uses) vertex_bound = std::max(vertex_bound, static_cast<std::size_t>(key_of(u) >> 32) + 1);
  if (vertex_bound > 4 * uses.size() + 64) {
    std::stable_sort(uses.begin(), uses.end(), by_key);
    return;
  }
  std::vector<std::size_t> end(vertex_bound + 1, 0);
  for (const Use& u : uses) ++end[static_cast<std::size_t>(key_of(u) >> 32) + 1];
  for (std::size_t v = 0; v < vertex_bound; ++v) end[v + 1] += end[v];
  std::vector<Use> sorted(uses.size());
  for (const Use& u : uses) sorted[end[static_cast<std::size_t>(key_of(u) >> 32)]++] = u;
  // end[v] is now where vertex v's uses end (and v + 1's begin).
  std::size_t begin = 0;
  for (std::size_t v = 0; v < vertex_bound; ++v) {
    if (end[v] - begin > kInsertionRun) {
      std::stable_sort(sorted.begin() + static_cast<std::ptrdiff_t>(begin),
                       sorted.begin() + static_cast<std::ptrdiff_t>(end[v]), by_key);
      begin = end[v];
      continue;
    }
    for (std::size_t i = begin + 1; i < end[v]; ++i) {
      const Use u = sorted[i];
      const std::uint64_t key = key_of(u);
      std::size_t j = i;
      for (; j > begin && key_of(sorted[j - 1]) > key; --j) sorted[j] = sorted[j - 1];
      sorted[j] = u;
    }
    begin = end[v];
  }
  uses.swap(sorted);
}

}  // namespace gmnf

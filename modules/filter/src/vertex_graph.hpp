#pragma once
// Private: connected balls around a vertex.
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/csr.hpp"

namespace gmnf::detail {

/// Per-thread buffers of vertex_ball: nothing is allocated per vertex once warm.
struct VertexBallScratch {
  std::vector<unsigned char> visited;  ///< all 0 between calls
  std::vector<int> ball;
};

/// The vertices within `radius` of vertex v (inclusive) reachable from v
/// through edges between such vertices, v first, into `s.ball`.
inline void vertex_ball(const std::vector<Vec3>& positions, const CsrLists& neighbors, std::size_t v, double radius,
                        VertexBallScratch& s) {
  if (s.visited.size() != positions.size()) s.visited.assign(positions.size(), 0);
  const double r2 = radius * radius;
  const Vec3& p = positions[v];
  s.ball.clear();
  s.ball.push_back(static_cast<int>(v));
  s.visited[v] = 1;
  for (std::size_t head = 0; head < s.ball.size(); ++head) {
    const std::size_t u = static_cast<std::size_t>(s.ball[head]);
    for (const int* w = neighbors.begin(u); w != neighbors.end(u); ++w) {
      const std::size_t ws = static_cast<std::size_t>(*w);
      if (s.visited[ws] || (positions[ws] - p).squaredNorm() > r2) continue;
      s.visited[ws] = 1;
      s.ball.push_back(*w);
    }
  }
  for (int u : s.ball) s.visited[static_cast<std::size_t>(u)] = 0;
}

}  // namespace gmnf::detail

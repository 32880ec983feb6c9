#pragma once
/// The stopping test of the guided filter's `auto` mode: is what the filter
/// removed from the input still noise?
///
/// The residual of vertex v is r_v = m_v . (x0_v - x_v), the input position
/// x0_v minus the current one x_v along the current area-weighted vertex
/// normal m_v. Scan noise is independent from point to point, so once the
/// filter has removed the noise and nothing else, the residuals of the two
/// ends of an edge are uncorrelated. Before that they are anti-correlated:
/// an unfinished smoothing is a high-pass residual, each vertex pulled towards
/// its neighbours. After it they are positively correlated: shape that is
/// smoothed away shows up as patches of residual of one sign. The iteration
/// at which the correlation crosses zero is the whiteness (discrepancy)
/// principle of regularisation theory applied to the iteration count.
///
/// Two measures of the correlation, each blind where the other is not:
/// - by sign, the mean over edges of sign(r_u) sign(r_v): the few vertices
///   that slide by an edge length onto a sharp crease (large residuals, not
///   noise) do not dominate it;
/// - by value, sum r_u r_v / sum |r_u r_v| over edges: the many vertices with
///   tiny residuals do not dominate it. Impulsive noise leaves most vertices
///   clean; smoothing spreads each spike onto its clean one-ring, whose
///   residuals then share a sign, and the sign measure turns positive after a
///   few iterations although the spikes themselves are still being removed.
/// `auto` stops when both have reached their thresholds.
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/neighbors/csr.hpp"

namespace gmnf {

/// The two correlations of the residual between edge neighbours, in [-1, 1].
struct ResidualCorrelation {
  double by_sign = 0.0;   ///< mean over edges of sign(r_u) sign(r_v); a residual of exactly 0 counts 0
  double by_value = 0.0;  ///< sum over edges of r_u r_v / sum of |r_u r_v|; 0 when every product is 0
};

/// The correlations over the edges (u, v) in `vertex_neighbors` (each edge
/// listed at both ends, counted once). `input` and `current` hold one position
/// per vertex; `vertex_faces` lists the faces of each vertex (MeshAdjacency),
/// over which the vertex normals are summed. Both are 0 for a mesh without
/// edges. Throws gmnf::Error when the sizes differ. `workspace`, when given,
/// keeps its buffers between calls (a test per iteration allocates nothing).
struct ResidualWorkspace {
  std::vector<Vec3> area_vectors;  ///< per face: (b - a) x (c - a)
  std::vector<double> residuals;   ///< per vertex
};
ResidualCorrelation residual_correlation(const std::vector<Vec3>& input, const std::vector<Vec3>& current,
                                         const std::vector<Triangle>& triangles, const CsrLists& vertex_faces,
                                         const CsrLists& vertex_neighbors, ResidualWorkspace* workspace = nullptr);

}  // namespace gmnf

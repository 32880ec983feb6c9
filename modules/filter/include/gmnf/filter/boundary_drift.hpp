#pragma once
/// Keeps the open boundary of a scan mesh from drifting during filtering.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// Scales back the displacement x_i - x_i^0 of every boundary vertex to at
/// most the `quantile` quantile of the interior vertices' displacement lengths.
/// Why: the vertex update (Eq. 6 of Zhang et al. 2015) constrains an interior
/// vertex from all sides, but a boundary vertex only from the faces on one
/// side, so a biased filtered normal there swings its faces around the inner
/// edges iteration after iteration and the vertex drifts off the surface.
/// Denoising moves a vertex by about the noise; the interior shows how far
/// that is. No effect on closed meshes. Returns the vertices scaled back.
/// Throws gmnf::Error when the sizes differ or quantile is not in [0, 1].
std::size_t limit_boundary_drift(std::vector<Vec3>& positions, const std::vector<Vec3>& start,
                                 const std::vector<std::uint8_t>& boundary_vertex, double quantile = 0.9);

}  // namespace gmnf

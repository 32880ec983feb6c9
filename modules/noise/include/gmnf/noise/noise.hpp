#pragma once
/// Synthetic noise for evaluations (Zhang et al. 2015, Sec. 4: noise of
/// standard deviation sigma_E x mean edge length, Gaussian or impulsive).
#include <cstddef>
#include <cstdint>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

enum class NoiseKind {
  Gaussian,   ///< every vertex moves
  Impulsive,  ///< a fraction of the vertices, picked without repetition, moves
};

enum class NoiseDirection {
  Normal,  ///< along the area-weighted vertex normal
  Random,  ///< along a uniformly distributed unit direction, one per vertex
};

/// Parameters of add_noise.
struct NoiseParams {
  NoiseKind kind = NoiseKind::Gaussian;
  double level = 0.3;     ///< sigma in units of the mean edge length (sigma_E); >= 0
  double fraction = 0.1;  ///< Impulsive only: share of the vertices that move, in [0, 1]
  NoiseDirection direction = NoiseDirection::Normal;
  std::uint64_t seed = 0;  ///< same seed, same displacements (see gmnf/noise/random.hpp)
  /// Noise correlated over a few edges (scanners that interpolate depth,
  /// remeshed or subdivided scans): each vertex's offset is replaced by the
  /// mean of itself and its edge neighbours' mean, this many times, and the
  /// offsets are then scaled back to their root mean square before (over all
  /// vertices). 0 (the default): independent per vertex. About 3 passes
  /// correlate neighbours by 0.3, 10 by 0.5 (the residuals'
  /// neighbour correlation that `--auto` reports).
  int spread = 0;
};

/// What add_noise did.
struct NoiseReport {
  double mean_edge_length = 0.0;
  double sigma = 0.0;  ///< level x mean edge length
  std::size_t vertices_moved = 0;
  double mean_displacement = 0.0;  ///< mean |offset| over the moved vertices
  double max_displacement = 0.0;
};

/// Moves the vertices of `soup` in place: vertex v gets s * d_v with s drawn
/// from N(0, sigma^2) and d_v its direction. Vertices without a normal (not
/// on any face) keep their place under NoiseDirection::Normal. Throws
/// gmnf::Error when level < 0, fraction is outside [0, 1], spread < 0, the
/// mesh has no edges, or its mean edge length is zero.
NoiseReport add_noise(TriangleSoup& soup, const NoiseParams& params);

}  // namespace gmnf

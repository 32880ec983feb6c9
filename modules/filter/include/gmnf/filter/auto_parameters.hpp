#pragma once
/// Parameters of the guided filter chosen from the noisy mesh alone (no
/// ground truth): `gmnf denoise --auto`, `filters.guided` `auto: true`.
///
/// The choice that matters most is the number of normal iterations. The best
/// count runs from about 5 for detailed organic shapes to 75 and more for
/// piecewise-flat CAD shapes, and a wrong count costs degrees either way
/// (docs/auto_parameters.md has the measurements). `auto` does not guess it
/// up front. It runs up to `max_normal_iterations` and stops at the first
/// iteration where what the filter has removed from the input stops looking
/// like noise (the whiteness test of residual_whiteness.hpp). The other
/// choices are fixed or follow the mesh's measurements, as listed on
/// AutoParameters.
#include <string>
#include <vector>

#include "gmnf/core/mesh.hpp"
#include "gmnf/filter/guided_filter.hpp"

namespace gmnf {

/// Rules of choose_parameters(), with their defaults.
struct AutoRules {
  int max_normal_iterations = 75;  ///< upper bound of the count; the whiteness test stops earlier
  double sigma_r = 0.2;            ///< range kernel width: narrow, so that creases stay sharp over many iterations
  /// Sign correlation at which the residual counts as white. Slightly above
  /// 0: creases on CAD shapes keep a small positive correlation (vertices
  /// sliding onto them) long before the filter stops helping there.
  double white_threshold = 0.04;
  /// Value correlation at which the residual counts as white: 0, the
  /// crossing itself. It holds the test back under impulsive noise, where the
  /// sign correlation turns positive early (residual_whiteness.hpp).
  double white_value_threshold = 0.0;
};

/// What choose_parameters() measured on the input and chose.
struct AutoParameters {
  GuidedFilterParams params;             ///< the parameters to filter with
  double mean_edge_length = 0.0;         ///< of the input
  double noise_estimate = 0.0;           ///< robust noise sigma along the normals, in mean edge lengths
  double boundary_vertex_fraction = 0.0; ///< vertices on open boundaries / all vertices
  std::string reason;                    ///< one line per choice
};

/// Measures the mesh given by `positions` and `triangles` and returns the
/// parameters for it:
/// - normal iterations: up to rules.max_normal_iterations, with
///   stop_when_residual_white (thresholds rules.white_threshold and
///   rules.white_value_threshold);
/// - sigma_r: rules.sigma_r;
/// - vertex update: flip-safe (on the scan benchmark it lowers delta on 4 of
///   4 rows tried, by 0.1 to 0.34 degrees, with this count);
/// - everything else as in `base`.
/// The noise estimate is 1.4826 x the median, over interior vertices, of the
/// distance of the vertex from the plane through its one-ring neighbours'
/// centroid, normal to the area-weighted vertex normal. It is reported with the
/// other measurements but does not decide anything: it cannot tell residual
/// noise from curvature, which is why the count is left to the whiteness test.
/// Throws gmnf::Error for a mesh without faces or with non-finite positions.
AutoParameters choose_parameters(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                 const GuidedFilterParams& base = {}, const AutoRules& rules = {});

}  // namespace gmnf

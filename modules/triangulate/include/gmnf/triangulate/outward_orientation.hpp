#pragma once
/// Outward orientation of a triangulated scan without a known sensor: each
/// consistently ordered component of the mesh gets the sign whose normals
/// point out of the object it is part of.
#include <cstddef>
#include <vector>

#include "gmnf/core/mesh.hpp"

namespace gmnf {

/// Parameters of orient_components_outward().
struct OutwardOrientationParams {
  /// Components with fewer faces (the slivers and pockets greedy projection
  /// leaves at sharp edges and holes) are too small for the rules below: they
  /// follow their group (see orient_components_outward()).
  std::size_t min_component_faces = 50;
  /// Faces per component that cast the two parity rays (spread evenly over the component).
  int ray_samples = 64;
  /// Ray parity decides when at least this share of the samples is decisive
  /// (an odd count of crossings on exactly one side) ...
  double min_decisive_share = 0.25;
  /// ... and at least this share of the decisive samples agree.
  double min_agreement = 2.0 / 3.0;
};

/// What orient_components_outward() did: one rule decided each component.
struct OutwardOrientationReport {
  std::size_t components = 0;
  std::size_t by_signed_volume = 0;  ///< closed components (no boundary edge): sign of the enclosed volume
  std::size_t by_ray_parity = 0;     ///< open ones inside a (nearly) closed surface: parity of ray crossings
  std::size_t by_centroid = 0;       ///< open patches: normals away from the component's centroid
  std::size_t by_group = 0;          ///< small components: as the larger components of their group
  std::size_t as_given = 0;          ///< small components in a group without a larger one: unchanged
  std::size_t components_reversed = 0;
  std::size_t faces_reversed = 0;
};

/// Reverses the components (labels in `component_of_face`, 0-based, each
/// consistently ordered, as repair_triangle_orientation() leaves them) whose
/// normals point inwards, by the first rule that applies:
/// 1. closed component: the signed volume sum a . (b x c) / 6 must be positive;
/// 2. ray parity against the whole mesh: from sample face centroids, a ray
///    along +n and one along -n; an even number of crossings on the +n side and
///    an odd one on the -n side says n points outward (holes and grazing rays
///    make single samples wrong, so a qualified majority decides);
/// 3. otherwise (an open patch that nothing encloses, e.g. one view of an
///    object): the area-weighted normals point away from the component's
///    centroid, sum A_f n_f . (c_f - c) > 0, which is the outside of a cap
///    seen from its convex side.
/// These rules apply to components of at least params.min_component_faces
/// faces. A smaller component shares its sign with the point normals of its
/// group (`group_of_vertex`: e.g. the propagation graph's component of each
/// vertex; all one group when null), so it is reversed when most of the area
/// that the rules decided in its group was reversed, and kept otherwise.
OutwardOrientationReport orient_components_outward(const std::vector<Vec3>& positions,
                                                   std::vector<Triangle>& triangles,
                                                   const std::vector<int>& component_of_face,
                                                   const std::vector<int>* group_of_vertex = nullptr,
                                                   const OutwardOrientationParams& params = {});

}  // namespace gmnf

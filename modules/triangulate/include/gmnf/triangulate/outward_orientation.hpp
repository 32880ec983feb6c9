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
  /// The centroid rule decides only when |sum A_f n_f . (c_f - c)| is at least
  /// this share of sum A_f |c_f - c| (a flat patch gives about 0 and keeps its sign).
  double min_centroid_vote = 0.05;
};

/// What orient_components_outward() did: one rule decided each component.
struct OutwardOrientationReport {
  std::size_t components = 0;
  std::size_t by_signed_volume = 0;  ///< closed components (no boundary edge): sign of the enclosed volume
  std::size_t by_ray_parity = 0;     ///< open ones inside a (nearly) closed surface: parity of ray crossings
  std::size_t by_group = 0;          ///< as the components decided by volume or parity in their group
  std::size_t by_centroid = 0;       ///< large open patches not outweighed by their group's decided area: away from their centroid
  std::size_t as_given = 0;          ///< small components in an undecided group: unchanged
  std::size_t components_reversed = 0;
  std::size_t faces_reversed = 0;
};

/// Reverses the components (labels in `component_of_face`, 0-based, each
/// consistently ordered, as repair_triangle_orientation() leaves them) whose
/// normals point inwards. A component of at least params.min_component_faces
/// faces is decided by
/// 1. closed component: the signed volume sum a . (b x c) / 6 must be positive;
/// 2. open: ray parity against the whole mesh: from sample face centroids, a
///    ray along +n and one along -n; an even number of crossings on the +n
///    side and an odd one on the -n side says n points outward (holes and
///    grazing rays make single samples wrong, so a qualified majority decides).
/// The others (small, or open without a parity majority) share their sign
/// with the point normals of their group (`group_of_vertex`: e.g. the
/// propagation graph's component of each vertex; all one group when null):
/// 3. reversed when most of the area decided by 1 and 2 in their group was
///    reversed, kept when most was kept; a large component follows only when
///    that decided area is at least its own (a sliver's rays do not decide the
///    sheet it lies against);
/// 4. otherwise (an open patch that nothing encloses, e.g. one view of an
///    object) a large component's area-weighted normals must point away from
///    its centroid, sum A_f n_f . (c_f - c) > 0, the outside of a cap seen
///    from its convex side, when that sum is clear of 0
///    (params.min_centroid_vote); when it is not, the group's decided area
///    decides after all if there is any; a small or flat one in an undecided
///    group stays as it is.
OutwardOrientationReport orient_components_outward(const std::vector<Vec3>& positions,
                                                   std::vector<Triangle>& triangles,
                                                   const std::vector<int>& component_of_face,
                                                   const std::vector<int>* group_of_vertex = nullptr,
                                                   const OutwardOrientationParams& params = {});

}  // namespace gmnf

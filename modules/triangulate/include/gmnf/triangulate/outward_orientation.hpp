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
  /// (an odd count of crossings on exactly one side), in the component and,
  /// weighted by area, over the large open components of its group ...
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
  std::size_t by_group = 0;          ///< the sign of the area decided in their group (rules 3 and 4)
  std::size_t by_centroid = 0;       ///< large open patches not outweighed by their group's decided area: away from their centroid
  std::size_t as_given = 0;          ///< small or flat components in an undecided group: unchanged
  std::size_t components_reversed = 0;
  std::size_t faces_reversed = 0;
};

/// Reverses the components (labels in `component_of_face`, 0-based, each
/// consistently ordered, as repair_triangle_orientation() leaves them) whose
/// normals point inwards. Groups (`group_of_vertex`: e.g. the propagation
/// graph's component of each vertex; all one group when null) share their
/// point normals, so a component may take its sign from the others of its
/// group. "Large" means at least params.min_component_faces faces. In order:
/// 1. a large closed component: the signed volume sum a . (b x c) / 6 must
///    be positive;
/// 2. a large open component: ray parity against the whole mesh. From sample
///    face centroids, a ray along +n and one along -n; an even number of
///    crossings on the +n side and an odd one on the -n side says n points
///    outward. A qualified majority of its samples decides (holes and grazing
///    rays make single samples wrong), and only when the group's large open
///    components, weighted by area, have at least min_decisive_share of their
///    rays decisive: in one view of an object most rays cross nothing, and a
///    patch in a notch, whose rays cross the notch's far wall, says nothing;
/// 3. each large component still open to choice: its group's sign (reversed
///    when most of the area decided by 1 and 2 in the group was reversed) when
///    that area is at least its own; otherwise the centroid rule, when its vote
///    is clear of 0 (params.min_centroid_vote): the area-weighted normals must
///    point away from its centroid, sum A_f n_f . (c_f - c) > 0, the outside of
///    a cap seen from its convex side; otherwise its group's sign, if anything
///    in the group was decided;
/// 4. the rest (small components, and large flat ones in an undecided group):
///    their group's sign, the centroid decisions of 3 now counted with 1 and 2;
///    unchanged when nothing in the group was decided.
OutwardOrientationReport orient_components_outward(const std::vector<Vec3>& positions,
                                                   std::vector<Triangle>& triangles,
                                                   const std::vector<int>& component_of_face,
                                                   const std::vector<int>* group_of_vertex = nullptr,
                                                   const OutwardOrientationParams& params = {});

}  // namespace gmnf

// orient_components_outward(): signed volume, ray parity, or centroid, per component.
#include "gmnf/triangulate/outward_orientation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/metrics/triangle_bvh.hpp"
#include "edge_uses.hpp"

namespace gmnf {
namespace {

/// Per component: whether any of its edges is used by one face only.
std::vector<char> open_components(const std::vector<Triangle>& triangles, const std::vector<int>& component,
                                  std::size_t count) {
  const auto uses = detail::sorted_edge_uses(triangles);
  std::vector<char> open(count, 0);
  detail::for_each_edge(uses, [&](std::size_t first, std::size_t last) {
    if (last - first == 1) open[component[uses[first].second]] = 1;
  });
  return open;
}

/// Two unit vectors orthogonal to unit `n` and to each other.
std::pair<Vec3, Vec3> tangents(const Vec3& n) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = n.cross(helper).normalized();
  return {t1, n.cross(t1)};
}

}  // namespace

OutwardOrientationReport orient_components_outward(const std::vector<Vec3>& positions,
                                                   std::vector<Triangle>& triangles,
                                                   const std::vector<int>& component_of_face,
                                                   const std::vector<int>* group_of_vertex,
                                                   const OutwardOrientationParams& params) {
  if (component_of_face.size() != triangles.size())
    throw Error("orient_components_outward: one component label per face needed");
  if (params.ray_samples < 1) throw Error("orient_components_outward: ray_samples must be at least 1");
  OutwardOrientationReport report;
  std::size_t count = 0;
  for (int c : component_of_face) {
    if (c < 0) throw Error("orient_components_outward: negative component label");
    count = std::max(count, static_cast<std::size_t>(c) + 1);
  }
  report.components = count;
  if (count == 0) return report;

  const std::vector<char> open = open_components(triangles, component_of_face, count);
  std::vector<std::vector<int>> faces_of(count);
  for (std::size_t f = 0; f < triangles.size(); ++f) faces_of[component_of_face[f]].push_back(static_cast<int>(f));

  // Rule 1 and the centroid rule's sums, both relative to the component's
  // area-weighted centroid (which keeps the volume sum well conditioned).
  std::vector<double> volume(count, 0.0), away(count, 0.0), spread(count, 0.0), area(count, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    Vec3 centre = Vec3::Zero();
    for (int f : faces_of[c]) {
      const Triangle& t = triangles[f];
      const double a = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]).norm();
      centre += a * (positions[t[0]] + positions[t[1]] + positions[t[2]]) / 3.0;
      area[c] += a;
    }
    if (area[c] > 0.0) centre /= area[c];
    for (int f : faces_of[c]) {
      const Triangle& t = triangles[f];
      const Vec3 a = positions[t[0]] - centre, b = positions[t[1]] - centre, d = positions[t[2]] - centre;
      volume[c] += a.dot(b.cross(d)) / 6.0;
      // A_f n_f . (c_f - c) with A_f n_f = (b - a) x (d - a) / 2; spread: A_f |c_f - c|.
      const Vec3 area_normal = 0.5 * (b - a).cross(d - a);
      away[c] += area_normal.dot((a + b + d) / 3.0);
      spread[c] += area_normal.norm() * ((a + b + d) / 3.0).norm();
    }
  }

  int groups = 1;
  if (group_of_vertex) {
    if (group_of_vertex->size() != positions.size())
      throw Error("orient_components_outward: one group label per vertex needed");
    for (int g : *group_of_vertex) groups = std::max(groups, g + 1);
  }
  auto group_of = [&](std::size_t c) {
    return group_of_vertex ? std::max(0, (*group_of_vertex)[triangles[faces_of[c].front()][0]]) : 0;
  };
  // Rule 2 for the open components: parity of the crossings on either side.
  const BoundingBox box = bounding_box(positions);
  const double t_min = 1e-9 * std::max(box.diagonal(), 1e-300);
  TriangleBVH bvh;
  bool bvh_built = false;
  std::vector<int> decision(count, 0);  // +1 keep, -1 reverse, 0 small: decided by its group below
  std::vector<int> by_parity(count, 0);  // the parity majority of each large open component, if any
  // Per group: the area of its large open components, and that area times the share of decisive rays.
  std::vector<double> open_area(groups, 0.0), decisive_area(groups, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    if (faces_of[c].size() < params.min_component_faces) continue;
    if (!open[c]) {
      decision[c] = volume[c] < 0.0 ? -1 : 1;
      ++report.by_signed_volume;
      continue;
    }
    if (!bvh_built) bvh = TriangleBVH(positions, triangles), bvh_built = true;
    const std::vector<int>& faces = faces_of[c];
    const std::size_t samples = std::min<std::size_t>(faces.size(), static_cast<std::size_t>(params.ray_samples));
    long outward = 0, inward = 0;
#pragma omp parallel for reduction(+ : outward, inward) schedule(dynamic, 4)
    for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(samples); ++s) {
      const Triangle& t = triangles[faces[static_cast<std::size_t>(s) * faces.size() / samples]];
      const Vec3 n = triangle_normal(positions[t[0]], positions[t[1]], positions[t[2]]);
      if (!n.allFinite() || n.squaredNorm() == 0.0) continue;
      // Slightly off the normal, so that axis-aligned CAD edges and vertices are not grazed.
      const auto [t1, t2] = tangents(n);
      const Vec3 direction = (n + 0.0173 * t1 + 0.0291 * t2).normalized();
      const Vec3 origin = (positions[t[0]] + positions[t[1]] + positions[t[2]]) / 3.0;
      const std::size_t front = bvh.count_hits(origin, direction, t_min, std::numeric_limits<double>::infinity());
      const std::size_t back = bvh.count_hits(origin, -direction, t_min, std::numeric_limits<double>::infinity());
      if (front % 2 == 0 && back % 2 == 1) ++outward;
      else if (front % 2 == 1 && back % 2 == 0) ++inward;
    }
    const long decisive = outward + inward;
    const int g = group_of(c);
    open_area[g] += area[c];
    decisive_area[g] += area[c] * static_cast<double>(decisive) / static_cast<double>(samples);
    if (decisive >= 1 && static_cast<double>(decisive) >= params.min_decisive_share * static_cast<double>(samples) &&
        static_cast<double>(std::max(outward, inward)) >= params.min_agreement * static_cast<double>(decisive))
      by_parity[c] = outward >= inward ? 1 : -1;
  }
  // Parity means inside and outside only where a surface encloses: in a group
  // whose open sheets leave most rays undecided (a view of an object, whose
  // back was never scanned) a ray that crosses the far wall of a notch says
  // nothing, so none of its parity votes count.
  for (std::size_t c = 0; c < count; ++c) {
    const int g = group_of(c);
    if (by_parity[c] == 0 || decisive_area[g] < params.min_decisive_share * open_area[g]) continue;
    decision[c] = by_parity[c];
    ++report.by_ray_parity;
  }

  // The others follow their group: reversed when most of the area decided
  // above in their group was reversed (the sign they share with it came from
  // the same point normals). A large open component follows only a decided
  // area at least its own: otherwise the centroid rule decides it when its
  // vote is clear (a view of an object whose main sheet the rays leave
  // undecided once had its sign set by a 97-face sliver under an overhang,
  // whose rays crossed the main sheet), and the group, if anything, when not.
  // Where nothing in the group was decided, small components stay as they are.
  std::vector<double> reversed_area(groups, 0.0), kept_area(groups, 0.0);
  for (std::size_t c = 0; c < count; ++c)
    if (decision[c] != 0) (decision[c] < 0 ? reversed_area : kept_area)[group_of(c)] += area[c];
  auto follow_group = [&](std::size_t c) {
    const int g = group_of(c);
    decision[c] = reversed_area[g] > kept_area[g] ? -1 : 1;
    ++report.by_group;
  };
  // First the large components, whose centroid votes then count in their
  // group's decided area as the volume and parity decisions do.
  std::vector<double> centroid_reversed(groups, 0.0), centroid_kept(groups, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    if (decision[c] != 0 || faces_of[c].size() < params.min_component_faces) continue;
    const int g = group_of(c);
    const double decided_area = reversed_area[g] + kept_area[g];
    if (decided_area > 0.0 && decided_area >= area[c]) {
      follow_group(c);
    } else if (std::abs(away[c]) > params.min_centroid_vote * spread[c]) {
      decision[c] = away[c] < 0.0 ? -1 : 1;
      (decision[c] < 0 ? centroid_reversed : centroid_kept)[g] += area[c];
      ++report.by_centroid;
    } else if (decided_area > 0.0) {
      follow_group(c);
    }
  }
  for (int g = 0; g < groups; ++g) reversed_area[g] += centroid_reversed[g], kept_area[g] += centroid_kept[g];
  for (std::size_t c = 0; c < count; ++c) {
    if (decision[c] != 0 || faces_of[c].empty()) continue;  // labels need not be contiguous
    const int g = group_of(c);
    if (reversed_area[g] + kept_area[g] > 0.0) {
      follow_group(c);
    } else {
      decision[c] = 1;
      ++report.as_given;
    }
  }

  for (std::size_t c = 0; c < count; ++c) {
    if (decision[c] >= 0) continue;
    ++report.components_reversed;
    for (int f : faces_of[c]) {
      std::swap(triangles[f][1], triangles[f][2]);
      ++report.faces_reversed;
    }
  }
  return report;
}

}  // namespace gmnf

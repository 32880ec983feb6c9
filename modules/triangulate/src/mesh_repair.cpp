// find_folded_faces() and fill_holes(): the repairs after greedy projection.
#include "gmnf/triangulate/mesh_repair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <OpenMesh/Core/System/omstream.hh>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "edge_uses.hpp"

namespace gmnf {

std::vector<char> find_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals,
                                    const std::vector<int>& component_of_face, double fold_angle_deg) {
  const std::size_t face_count = triangles.size();
  if (component_of_face.size() != face_count) throw Error("find_folded_faces: one component label per face needed");
  if (!point_normals.empty() && point_normals.size() != positions.size())
    throw Error("find_folded_faces: one point normal per vertex needed");
  if (!(fold_angle_deg >= 0.0 && fold_angle_deg <= 180.0))
    throw Error("fold_angle must be in [0, 180] degrees", "", "find_folded_faces");
  const double cos_limit = std::cos(fold_angle_deg * 3.14159265358979323846 / 180.0);

  std::vector<Vec3> area_normal(face_count);  // A_f n_f (twice the area)
  for (std::size_t f = 0; f < face_count; ++f) {
    const Triangle& t = triangles[f];
    area_normal[f] = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
  }

  // Sum of the neighbours' A_g n_g over every edge the face shares.
  std::vector<Vec3> around(face_count, Vec3::Zero());
  const auto uses = detail::sorted_edge_uses(triangles);
  detail::for_each_edge(uses, [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i)
      for (std::size_t j = first; j < last; ++j)
        if (uses[i].second != uses[j].second) around[uses[i].second] += area_normal[uses[j].second];
  });

  // The corners' point normals, with each component's sign.
  std::vector<Vec3> corner_mean(face_count, Vec3::Zero());
  if (!point_normals.empty()) {
    int count = 0;
    for (int c : component_of_face) count = std::max(count, c + 1);
    std::vector<double> agreement(count, 0.0);
    for (std::size_t f = 0; f < face_count; ++f) {
      const Triangle& t = triangles[f];
      corner_mean[f] = point_normals[t[0]] + point_normals[t[1]] + point_normals[t[2]];
      const double dot = area_normal[f].dot(corner_mean[f]);
      if (std::isfinite(dot)) agreement[component_of_face[f]] += dot;
    }
    for (std::size_t f = 0; f < face_count; ++f)
      if (agreement[component_of_face[f]] < 0.0) corner_mean[f] = -corner_mean[f];
  }

  // cos(angle(a, b)) < cos_limit, for non-zero a and b.
  auto beyond = [&](const Vec3& a, const Vec3& b) {
    const double norms = a.norm() * b.norm();
    return norms > 0.0 && std::isfinite(norms) && a.dot(b) < cos_limit * norms;
  };
  std::vector<char> folded(face_count, 0);
  for (std::size_t f = 0; f < face_count; ++f)
    folded[f] = (beyond(area_normal[f], around[f]) ? kFoldedAgainstNeighbours : 0) |
                (beyond(area_normal[f], corner_mean[f]) ? kFoldedAgainstPoints : 0);
  // The partner of a fold goes too: the face a folded face lies turned over
  // against. Without it, the hole left would be the folded face's own outline
  // around its partner, which no face can close without folding again.
  std::vector<char> partner(face_count, 0);
  detail::for_each_edge(uses, [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i)
      for (std::size_t j = first; j < last; ++j) {
        const int f = uses[i].second, g = uses[j].second;
        if (f != g && folded[f] && beyond(area_normal[f], area_normal[g])) partner[g] = 1;
      }
  });
  for (std::size_t f = 0; f < face_count; ++f)
    if (partner[f]) folded[f] |= kFoldPartner;
  return folded;
}

namespace {

/// Triangles closing the simple polygon `loop` (3D points, in the order of
/// the boundary halfedges), as index triples into `loop`, ordered like the
/// loop; empty when the projection is degenerate or the loop's normal is
/// against `around` (the summed area normals of the faces along the loop).
std::vector<std::array<int, 3>> ear_clip(const std::vector<Vec3>& loop, const Vec3& around) {
  const int n = static_cast<int>(loop.size());
  Vec3 normal = Vec3::Zero();  // Newell's normal of the loop
  for (int i = 0; i < n; ++i) normal += loop[i].cross(loop[(i + 1) % n]);
  const double length = normal.norm();
  if (!(length > 0.0) || !std::isfinite(length)) return {};
  // A loop that turns against the faces around it is no hole in the surface
  // but a pocket behind it (the back of a lone face, a tent of folded faces):
  // closing it would add faces turned over against their neighbours.
  if (!(normal.dot(around) > 0.0)) return {};
  normal /= length;
  const Vec3 helper = std::abs(normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = normal.cross(helper).normalized(), v = normal.cross(u);
  std::vector<Eigen::Vector2d> p(n);
  for (int i = 0; i < n; ++i) p[i] = {loop[i].dot(u), loop[i].dot(v)};  // counter-clockwise about `normal`

  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::vector<int> left(n);
  for (int i = 0; i < n; ++i) left[i] = i;
  std::vector<std::array<int, 3>> faces;
  while (left.size() > 3) {
    const int m = static_cast<int>(left.size());
    int best = -1;
    double best_angle = std::numeric_limits<double>::infinity();
    for (int k = 0; k < m; ++k) {
      const int a = left[(k + m - 1) % m], b = left[k], c = left[(k + 1) % m];
      if (cross(p[a], p[b], p[c]) <= 0.0) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (int j = 0; j < m && empty; ++j) {
        const int q = left[j];
        if (q == a || q == b || q == c) continue;
        empty = !(cross(p[a], p[b], p[q]) >= 0.0 && cross(p[b], p[c], p[q]) >= 0.0 && cross(p[c], p[a], p[q]) >= 0.0);
      }
      if (!empty) continue;
      const Eigen::Vector2d e1 = p[a] - p[b], e2 = p[c] - p[b];
      const double angle = std::atan2(std::abs(e1.x() * e2.y() - e1.y() * e2.x()), e1.dot(e2));
      if (angle < best_angle) best_angle = angle, best = k;
    }
    if (best < 0) return {};
    faces.push_back({left[(best + m - 1) % m], left[best], left[(best + 1) % m]});
    left.erase(left.begin() + best);
  }
  faces.push_back({left[0], left[1], left[2]});
  return faces;
}

}  // namespace

HoleFillReport fill_holes(Mesh& mesh, std::size_t max_hole_edges) {
  HoleFillReport report;
  // The loops first: filling changes the boundary.
  const std::vector<std::vector<Mesh::HalfedgeHandle>> loops = boundary_loops(mesh);
  report.boundary_loops = loops.size();

  for (const auto& loop : loops) {
    if (loop.size() > max_hole_edges) {
      ++report.holes_too_large;
      continue;
    }
    std::vector<Mesh::VertexHandle> corners;
    std::vector<Vec3> points;
    Vec3 around = Vec3::Zero();
    std::vector<Vec3> outside;  // per loop edge (corner i to i + 1): A n of the face across it
    for (const auto h : loop) {
      corners.push_back(mesh.from_vertex_handle(h));
      points.push_back(to_eigen(mesh.point(corners.back())));
      outside.push_back(Vec3::Zero());
      const auto face = mesh.face_handle(mesh.opposite_halfedge_handle(h));
      if (!face.is_valid()) continue;
      auto corner = mesh.cfv_iter(face);
      const Vec3 a = to_eigen(mesh.point(*corner++)), b = to_eigen(mesh.point(*corner++)),
                 c = to_eigen(mesh.point(*corner));
      outside.back() = (b - a).cross(c - a);
      around += outside.back();
    }
    std::vector<Mesh::VertexHandle> sorted = corners;
    std::sort(sorted.begin(), sorted.end());
    bool ok = loop.size() >= 3 && std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
    const std::vector<std::array<int, 3>> faces = ok ? ear_clip(points, around) : std::vector<std::array<int, 3>>{};
    ok = ok && !faces.empty();
    // A diagonal that is an edge already would make that edge non-manifold;
    // a new face turned against the face across its loop edge (a twisted
    // loop) would be a fold of its own.
    const int n = static_cast<int>(corners.size());
    for (const auto& f : faces) {
      const Vec3 normal = (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]]);
      for (int e = 0; e < 3 && ok; ++e) {
        const int a = f[e], b = f[(e + 1) % 3];
        if ((b - a + n) % n == 1) ok = normal.dot(outside[a]) > 0.0;
        else ok = mesh.find_halfedge(corners[a], corners[b]).is_valid() == false;
      }
    }
    if (!ok) {
      ++report.holes_refused;
      continue;
    }
    std::size_t added = 0;
    omerr().disable();  // a refused face is counted, not printed
    for (const auto& f : faces)
      if (mesh.add_face(corners[f[0]], corners[f[1]], corners[f[2]]).is_valid()) ++added;
    omerr().enable();
    report.faces_added += added;
    if (added == faces.size()) ++report.holes_filled;
    else ++report.holes_refused;
  }
  return report;
}

}  // namespace gmnf

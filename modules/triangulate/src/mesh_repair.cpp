// find_folded_faces() and fill_holes(): the repairs after greedy projection.
#include "gmnf/triangulate/mesh_repair.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <OpenMesh/Core/System/omstream.hh>

#include "gmnf/core/error.hpp"
#include "gmnf/core/geometry.hpp"
#include "gmnf/triangulate/triangulate.hpp"
#include "edge_uses.hpp"

namespace gmnf {

namespace {

struct FaceSurroundings {
  std::vector<Vec3> area_normal;  // A_f n_f (twice the area)
  std::vector<Vec3> around;       // sum of the edge neighbours' A_g n_g over every edge the face shares
};

FaceSurroundings face_surroundings(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                   const std::vector<std::pair<std::uint64_t, int>>& uses) {
  FaceSurroundings s;
  s.area_normal.resize(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    s.area_normal[f] = triangle_area_vector(positions[t[0]], positions[t[1]], positions[t[2]]);
  }
  s.around.assign(triangles.size(), Vec3::Zero());
  detail::for_each_edge(uses, [&](std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i)
      for (std::size_t j = first; j < last; ++j)
        if (uses[i].second != uses[j].second) s.around[uses[i].second] += s.area_normal[uses[j].second];
  });
  return s;
}

FoldAngleChoice fold_angle_from(const FaceSurroundings& s, const FoldAngleRule& rule) {
  if (!(rule.fold_angle >= 0.0 && rule.fold_angle <= 180.0))
    throw Error("fold_angle must be in [0, 180] degrees", "", "choose_fold_angle");
  if (!(rule.fold_angle_min >= 0.0 && rule.fold_angle_min <= 180.0))
    throw Error("fold_angle_min must be in [0, 180] degrees", "", "choose_fold_angle");
  if (!(rule.quantile > 0.0 && rule.quantile <= 1.0)) throw Error("quantile must be in (0, 1]", "", "choose_fold_angle");
  if (!(rule.factor >= 0.0 && std::isfinite(rule.factor)))
    throw Error("factor must be finite and not negative", "", "choose_fold_angle");
  if (!(rule.point_fold_angle >= 0.0 && rule.point_fold_angle <= 180.0))
    throw Error("point_fold_angle must be in [0, 180] degrees", "", "choose_fold_angle");
  std::vector<double> deviation;
  deviation.reserve(s.area_normal.size());
  for (std::size_t f = 0; f < s.area_normal.size(); ++f) {
    const double norms = s.area_normal[f].norm() * s.around[f].norm();
    if (!(norms > 0.0) || !std::isfinite(norms)) continue;  // no area, or no neighbour
    deviation.push_back(angle_between(s.area_normal[f], s.around[f]) * 180.0 / 3.14159265358979323846);
  }
  FoldAngleChoice choice;
  if (deviation.empty()) {
    choice.fold_angle_used = rule.fold_angle;
    choice.face_deviation_p90 = std::numeric_limits<double>::quiet_NaN();
  } else {
    // Nearest rank: the smallest value with at least `quantile` of them at or below it.
    const double rank = std::ceil(rule.quantile * static_cast<double>(deviation.size()));
    const auto at = deviation.begin() + static_cast<std::ptrdiff_t>(std::max(rank, 1.0) - 1.0);
    std::nth_element(deviation.begin(), at, deviation.end());
    choice.face_deviation_p90 = *at;
    choice.fold_angle_used =
        std::min(rule.fold_angle, std::max(rule.fold_angle_min, rule.factor * choice.face_deviation_p90));
  }
  choice.point_fold_angle_used = std::min(choice.fold_angle_used, rule.point_fold_angle);
  return choice;
}

std::vector<char> folded_faces_from(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals, const std::vector<int>& component_of_face,
                                    const std::vector<std::pair<std::uint64_t, int>>& uses,
                                    const FaceSurroundings& surroundings, double fold_angle_deg,
                                    double point_fold_angle_deg) {
  const std::size_t face_count = triangles.size();
  if (component_of_face.size() != face_count) throw Error("find_folded_faces: one component label per face needed");
  if (!point_normals.empty() && point_normals.size() != positions.size())
    throw Error("find_folded_faces: one point normal per vertex needed");
  if (!(fold_angle_deg >= 0.0 && fold_angle_deg <= 180.0))
    throw Error("fold_angle must be in [0, 180] degrees", "", "find_folded_faces");
  if (!(point_fold_angle_deg >= 0.0 && point_fold_angle_deg <= 180.0))
    throw Error("point_fold_angle must be in [0, 180] degrees", "", "find_folded_faces");
  point_fold_angle_deg = std::min(point_fold_angle_deg, fold_angle_deg);
  const double cos_limit = std::cos(fold_angle_deg * 3.14159265358979323846 / 180.0);
  const double cos_points_limit = std::cos(point_fold_angle_deg * 3.14159265358979323846 / 180.0);
  const std::vector<Vec3>& area_normal = surroundings.area_normal;
  const std::vector<Vec3>& around = surroundings.around;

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

  // cos(angle(a, b)) < cos_of_the_angle, for non-zero a and b.
  auto beyond_angle = [](const Vec3& a, const Vec3& b, double cos_of_the_angle) {
    const double norms = a.norm() * b.norm();
    return norms > 0.0 && std::isfinite(norms) && a.dot(b) < cos_of_the_angle * norms;
  };
  auto beyond = [&](const Vec3& a, const Vec3& b) { return beyond_angle(a, b, cos_limit); };
  std::vector<char> folded(face_count, 0);
  for (std::size_t f = 0; f < face_count; ++f)
    folded[f] = (beyond(area_normal[f], around[f]) ? kFoldedAgainstNeighbours : 0) |
                (beyond_angle(area_normal[f], corner_mean[f], cos_points_limit) ? kFoldedAgainstPoints : 0);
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

}  // namespace

FoldAngleChoice choose_fold_angle(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                  const FoldAngleRule& rule) {
  return fold_angle_from(face_surroundings(positions, triangles, detail::sorted_edge_uses(triangles)), rule);
}

std::vector<char> find_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals,
                                    const std::vector<int>& component_of_face, double fold_angle_deg,
                                    double point_fold_angle_deg) {
  const auto uses = detail::sorted_edge_uses(triangles);
  return folded_faces_from(positions, triangles, point_normals, component_of_face, uses,
                           face_surroundings(positions, triangles, uses), fold_angle_deg, point_fold_angle_deg);
}

std::vector<char> find_folded_faces(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                                    const std::vector<Vec3>& point_normals,
                                    const std::vector<int>& component_of_face, const FoldAngleRule& rule,
                                    FoldAngleChoice* choice) {
  const auto uses = detail::sorted_edge_uses(triangles);
  const FaceSurroundings surroundings = face_surroundings(positions, triangles, uses);
  const FoldAngleChoice chosen = fold_angle_from(surroundings, rule);
  if (choice) *choice = chosen;
  return folded_faces_from(positions, triangles, point_normals, component_of_face, uses, surroundings,
                           chosen.fold_angle_used, chosen.point_fold_angle_used);
}

namespace {

/// True when the loop (3D points, in the order of the boundary halfedges)
/// turns against `around`, the summed area normals of the faces along it, or
/// has no area (Newell's normal): a pocket behind the surface (the back of a
/// lone face, a tent of folded faces), which closing would fold.
bool turns_against(const std::vector<Vec3>& loop, const Vec3& around) {
  Vec3 newell = Vec3::Zero();
  for (std::size_t i = 0; i < loop.size(); ++i) newell += loop[i].cross(loop[(i + 1) % loop.size()]);
  return !(newell.norm() > 0.0) || !std::isfinite(newell.norm()) || !(newell.dot(around) > 0.0);
}

/// Cost of a dihedral: 1 - cos of the angle between the two normals (0 flat,
/// 2 folded onto itself); an absent or zero-area neighbour costs 0.
double bend(const Vec3& a, const Vec3& b) {
  const double norms = a.norm() * b.norm();
  return norms > 0.0 ? 1.0 - a.dot(b) / norms : 0.0;
}

/// Twice the area below which a new triangle counts as zero-area: three
/// corners in a line (as along a straight side of the loop) would cost
/// nothing and leave a degenerate face; "zero" is relative to the loop's size.
double smallest_fill_twice_area(const std::vector<Vec3>& loop) {
  double size2 = 0.0;
  for (const Vec3& p : loop) size2 = std::max(size2, (p - loop[0]).squaredNorm());
  return 1e-12 * size2;
}

/// Triangles closing the simple loop `loop` (3D points, in the order of the
/// boundary halfedges), as index triples into `loop` ordered like the loop:
/// among all triangulations of the polygon that use no diagonal marked in
/// `is_edge` (n x n, row-major: already an edge of the mesh) and no
/// zero-area triangle, the one whose largest dihedral angle is smallest, then
/// the one of least area (the weight of Liepa 2003, "Filling holes in meshes",
/// Sec. 3.1). The angles counted are those between the new triangles and
/// between a new triangle and the face across its loop edge (`outside`, one
/// area normal per loop edge from corner i to i + 1; zero: no face there).
/// Exact dynamic programming over the sub-polygons i..k together with the
/// apex p of the triangle on the far side of their closing edge (i, k), which
/// the angle at that edge depends on: O(n^4) for a loop of n corners. Empty
/// when the loop turns against `around` (the summed area normals of the faces
/// along it): that is a pocket behind the surface (the back of a lone face, a
/// tent of folded faces), and closing it would fold.
std::vector<std::array<int, 3>> min_dihedral_fill(const std::vector<Vec3>& loop, const std::vector<Vec3>& outside,
                                                  const Vec3& around, const std::vector<char>& is_edge) {
  if (turns_against(loop, around)) return {};
  const int n = static_cast<int>(loop.size());
  auto normal_of = [&](int i, int m, int k) { return Vec3((loop[m] - loop[i]).cross(loop[k] - loop[i])); };
  const double min_twice_area = smallest_fill_twice_area(loop);
  const auto un = static_cast<std::size_t>(n);
  auto diagonal_exists = [&](int i, int k) { return is_edge[static_cast<std::size_t>(i) * un + static_cast<std::size_t>(k)] != 0; };

  // best[(i, k, p)]: the sub-polygon i..k (k - i >= 2) closed by edge (i, k),
  // with the triangle (min(i, p) ... max(k, p)) of apex p beyond that edge;
  // p == n stands for the root, whose far side is the face across loop edge (n - 1, 0).
  struct Best {
    double worst = std::numeric_limits<double>::infinity();
    double area = std::numeric_limits<double>::infinity();
    int middle = -1;
  };
  std::vector<Best> best(un * un * (un + 1));
  auto at = [&](int i, int k, int p) -> Best& {
    return best[(static_cast<std::size_t>(i) * un + static_cast<std::size_t>(k)) * (un + 1) + static_cast<std::size_t>(p)];
  };
  constexpr double kTie = 1e-12;
  struct Candidate {
    int middle;
    Vec3 normal;  // area normal of (i, middle, k)
    double area;
  };
  std::vector<Candidate> triangles;
  triangles.reserve(un);
  for (int span = 2; span < n; ++span) {
    for (int i = 0; i + span < n; ++i) {
      const int k = i + span;
      const bool root = i == 0 && k == n - 1;
      if (!root && diagonal_exists(i, k)) continue;
      // The triangles (i, m, k) do not depend on the apex beyond: once per (i, k).
      triangles.clear();
      for (int m = i + 1; m < k; ++m) {
        const Vec3 normal = normal_of(i, m, k);
        const double twice_area = normal.norm();
        if (twice_area > min_twice_area) triangles.push_back({m, normal, 0.5 * twice_area});
      }
      for (int p = root ? n : 0; p <= n; ++p) {
        if (!root && (p >= i && p <= k)) continue;  // the apex lies outside i..k
        if (!root && p == n) continue;
        const Vec3 beyond = root ? outside[un - 1] : p < i ? normal_of(p, i, k) : normal_of(i, k, p);
        Best& b = at(i, k, p);
        for (const Candidate& t : triangles) {
          const int m = t.middle;
          const Vec3& normal = t.normal;
          double worst = bend(normal, beyond);
          double area = t.area;
          // Each side (a, c) of the triangle: a loop edge, whose far side is
          // the face across it, or a sub-polygon closed with this triangle's apex.
          auto add_side = [&](int a, int c, int apex) {
            if (c == a + 1) {
              worst = std::max(worst, bend(normal, outside[static_cast<std::size_t>(a)]));
            } else {
              const Best& inner = at(a, c, apex);
              worst = std::max(worst, inner.worst);
              area += inner.area;
            }
          };
          add_side(i, m, k);
          add_side(m, k, i);
          if (!std::isfinite(worst)) continue;
          if (worst < b.worst - kTie || (worst <= b.worst + kTie && area < b.area)) b = Best{worst, area, m};
        }
      }
    }
  }
  if (at(0, n - 1, n).middle < 0) return {};
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<int, 3>> pending{{0, n - 1, n}};  // i, k, apex beyond
  while (!pending.empty()) {
    const auto [i, k, p] = pending.back();
    pending.pop_back();
    if (k - i < 2) continue;
    const int m = at(i, k, p).middle;
    faces.push_back({i, m, k});
    pending.push_back({i, m, k});
    pending.push_back({m, k, i});
  }
  return faces;
}

/// The same weight (largest dihedral angle, then area) by Liepa's O(n^3)
/// recursion (Liepa 2003, Sec. 3.1): each sub-polygon i..k keeps its best
/// triangulation alone, and the angle across its closing edge (i, k) is
/// counted by the triangle that takes it as a side. That choice ignores the
/// triangle beyond, so the result can be worse than min_dihedral_fill's
/// exact optimum; it is for loops too long for the exact O(n^4) recursion.
/// The same inputs, conditions and result.
std::vector<std::array<int, 3>> min_dihedral_fill_cubic(const std::vector<Vec3>& loop,
                                                        const std::vector<Vec3>& outside, const Vec3& around,
                                                        const std::vector<char>& is_edge) {
  if (turns_against(loop, around)) return {};
  const int n = static_cast<int>(loop.size());
  auto normal_of = [&](int i, int m, int k) { return Vec3((loop[m] - loop[i]).cross(loop[k] - loop[i])); };
  const double min_twice_area = smallest_fill_twice_area(loop);
  const auto un = static_cast<std::size_t>(n);
  struct Best {
    double worst = std::numeric_limits<double>::infinity();
    double area = std::numeric_limits<double>::infinity();
    int middle = -1;
    Vec3 normal = Vec3::Zero();  // of the triangle (i, middle, k) closing i..k
  };
  std::vector<Best> best(un * un);
  auto at = [&](int i, int k) -> Best& { return best[static_cast<std::size_t>(i) * un + static_cast<std::size_t>(k)]; };
  constexpr double kTie = 1e-12;
  for (int span = 2; span < n; ++span) {
    for (int i = 0; i + span < n; ++i) {
      const int k = i + span;
      const bool root = i == 0 && k == n - 1;
      if (!root && is_edge[static_cast<std::size_t>(i) * un + static_cast<std::size_t>(k)] != 0) continue;
      Best& b = at(i, k);
      for (int m = i + 1; m < k; ++m) {
        const Vec3 normal = normal_of(i, m, k);
        const double twice_area = normal.norm();
        if (!(twice_area > min_twice_area)) continue;
        double worst = root ? bend(normal, outside[un - 1]) : 0.0;
        double area = 0.5 * twice_area;
        // Each side (a, c): a loop edge, whose far side is the face across
        // it, or a sub-polygon, whose closing triangle is across.
        auto add_side = [&](int a, int c) {
          if (c == a + 1) {
            worst = std::max(worst, bend(normal, outside[static_cast<std::size_t>(a)]));
          } else {
            const Best& inner = at(a, c);
            worst = std::max({worst, inner.worst, bend(normal, inner.normal)});
            area += inner.area;
          }
        };
        add_side(i, m);
        add_side(m, k);
        if (!std::isfinite(worst)) continue;
        if (worst < b.worst - kTie || (worst <= b.worst + kTie && area < b.area)) b = Best{worst, area, m, normal};
      }
    }
  }
  if (at(0, n - 1).middle < 0) return {};
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<int, 2>> pending{{0, n - 1}};
  while (!pending.empty()) {
    const auto [i, k] = pending.back();
    pending.pop_back();
    if (k - i < 2) continue;
    const int m = at(i, k).middle;
    faces.push_back({i, m, k});
    pending.push_back({i, m});
    pending.push_back({m, k});
  }
  return faces;
}

/// Loops of up to this many edges get the exact filling (O(n^4) time, O(n^3)
/// memory: 0.5 MB at 30), longer ones Liepa's cubic recursion.
constexpr int kExactFillEdges = 30;

/// One try at closing `loop`: the faces were added (filled), or not, with
/// the loop edges whose new face would turn against the face across them.
struct FillAttempt {
  bool filled = false;
  std::vector<int> turned_against;  ///< loop edge indices (corner i to i + 1)
  std::vector<Mesh::FaceHandle> added;  ///< the faces that went in (all of them when filled)
};

FillAttempt try_fill(Mesh& mesh, const std::vector<Mesh::HalfedgeHandle>& loop, const std::vector<Vec3>& point_normals,
                     std::size_t& faces_added) {
  FillAttempt attempt;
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
  if (loop.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return attempt;
  // A diagonal that is an edge already would make that edge non-manifold.
  const int n = static_cast<int>(corners.size());
  const auto un = static_cast<std::size_t>(n);
  std::vector<char> is_edge(un * un, 0);
  for (int a = 0; a < n; ++a)
    for (int b = a + 2; b < n; ++b)
      is_edge[static_cast<std::size_t>(a) * un + static_cast<std::size_t>(b)] =
          mesh.find_halfedge(corners[a], corners[b]).is_valid();  // an edge has both halfedges
  const std::vector<std::array<int, 3>> faces = n <= kExactFillEdges
                                                    ? min_dihedral_fill(points, outside, around, is_edge)
                                                    : min_dihedral_fill_cubic(points, outside, around, is_edge);
  if (faces.empty()) return attempt;
  std::vector<Vec3> face_normal(faces.size());  // area normals of the new faces
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const auto& f = faces[j];
    face_normal[j] = (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]]);
  }
  // Checked again on the result: a new face turned against the face across
  // its loop edge (a twisted loop) would be a fold of its own.
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const auto& f = faces[j];
    const Vec3& normal = face_normal[j];
    for (int e = 0; e < 3; ++e) {
      const int a = f[e], b = f[(e + 1) % 3];
      if ((b - a + n) % n == 1 && !(normal.dot(outside[a]) > 0.0)) attempt.turned_against.push_back(a);
    }
  }
  if (!attempt.turned_against.empty()) return attempt;
  // With point normals: no new face may face away from the surface the
  // points were sampled on (the mean of its corners' normals, each read with
  // the sign that agrees with the faces along the loop).
  if (!point_normals.empty()) {
    auto normal_at = [&](int i) { return point_normals[static_cast<std::size_t>(corners[static_cast<std::size_t>(i)].idx())]; };
    double agreement = 0.0;
    for (int i = 0; i < n; ++i) {
      const double dot = outside[static_cast<std::size_t>(i)].dot(normal_at(i) + normal_at((i + 1) % n));
      if (std::isfinite(dot)) agreement += dot;
    }
    const double sign = agreement < 0.0 ? -1.0 : 1.0;
    for (std::size_t j = 0; j < faces.size(); ++j) {
      const auto& f = faces[j];
      const double along = face_normal[j].dot(sign * (normal_at(f[0]) + normal_at(f[1]) + normal_at(f[2])));
      if (std::isfinite(along) && !(along > 0.0)) return attempt;
    }
  }
  omerr().disable();  // a refused face is counted, not printed
  for (const auto& f : faces) {
    const auto face = mesh.add_face(corners[f[0]], corners[f[1]], corners[f[2]]);
    if (face.is_valid()) attempt.added.push_back(face);
  }
  omerr().enable();
  faces_added += attempt.added.size();
  attempt.filled = attempt.added.size() == faces.size();
  return attempt;
}

/// The boundary loop through boundary halfedge `start`.
std::vector<Mesh::HalfedgeHandle> loop_from(const Mesh& mesh, Mesh::HalfedgeHandle start, std::size_t limit) {
  std::vector<Mesh::HalfedgeHandle> loop;
  auto h = start;
  do {
    loop.push_back(h);
    h = mesh.next_halfedge_handle(h);
  } while (h != start && loop.size() <= limit);
  return loop;
}

}  // namespace

HoleFillReport fill_holes(Mesh& mesh, std::size_t max_hole_edges, const std::vector<Vec3>& point_normals) {
  if (!point_normals.empty() && point_normals.size() != mesh.n_vertices())
    throw Error("fill_holes: one point normal per vertex needed");
  HoleFillReport report;
  // The loops first: filling changes the boundary.
  const std::vector<std::vector<Mesh::HalfedgeHandle>> loops = boundary_loops(mesh);
  report.boundary_loops = loops.size();

  // Loops whose best triangulation turns a face against the face across a
  // loop edge: that face is itself part of the fold around the hole. They are
  // retried once with those faces removed (the hole widened by them), and
  // the faces go back where the wider hole cannot be closed either.
  using Edge = std::array<Mesh::VertexHandle, 2>;  // from, to: a boundary halfedge of the loop
  struct Widening {
    std::vector<Edge> offending;   // loop edges whose face across is to go
    std::vector<Edge> loop_edges;  // to check that the hole is as it was, and to find the widened loop from
  };
  std::vector<Widening> widenings;
  for (const auto& loop : loops) {
    if (loop.size() > max_hole_edges) {
      ++report.holes_too_large;
      continue;
    }
    const FillAttempt attempt = try_fill(mesh, loop, point_normals, report.faces_added);
    if (attempt.filled) {
      ++report.holes_filled;
      continue;
    }
    ++report.holes_refused;
    if (attempt.turned_against.empty() || attempt.turned_against.size() == loop.size()) continue;
    Widening w;
    for (int e : attempt.turned_against) {
      const auto h = loop[static_cast<std::size_t>(e)];
      w.offending.push_back({mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)});
    }
    for (const auto h : loop) w.loop_edges.push_back({mesh.from_vertex_handle(h), mesh.to_vertex_handle(h)});
    widenings.push_back(std::move(w));
  }
  if (widenings.empty()) return report;

  mesh.request_face_status();
  mesh.request_edge_status();
  mesh.request_halfedge_status();
  mesh.request_vertex_status();
  for (const Widening& w : widenings) {
    // Only while the hole is still open as it was (an earlier widening may
    // have filled or changed it): every loop edge still on the boundary.
    auto on_boundary = [&](const Edge& edge) {
      const auto h = mesh.find_halfedge(edge[0], edge[1]);
      return h.is_valid() && mesh.is_boundary(h);
    };
    if (!std::all_of(w.loop_edges.begin(), w.loop_edges.end(), on_boundary)) continue;
    // The faces across the offending edges, each once. A face with an edge
    // on another boundary would merge this hole with that one (another hole
    // or the outer boundary): then this hole is not widened.
    std::vector<Mesh::FaceHandle> across;
    bool merges = false;
    for (const Edge& edge : w.offending) {
      const auto face = mesh.face_handle(mesh.opposite_halfedge_handle(mesh.find_halfedge(edge[0], edge[1])));
      if (!face.is_valid() || std::find(across.begin(), across.end(), face) != across.end()) continue;
      for (const auto h : mesh.fh_range(face)) {
        const auto v = mesh.from_vertex_handle(h), u = mesh.to_vertex_handle(h);
        const bool on_this_loop = std::any_of(w.loop_edges.begin(), w.loop_edges.end(),
                                              [&](const Edge& e) { return e[0] == u && e[1] == v; });
        if (!on_this_loop && mesh.is_boundary(mesh.opposite_halfedge_handle(h))) merges = true;
      }
      across.push_back(face);
    }
    if (merges || across.empty()) continue;
    std::vector<std::array<Mesh::VertexHandle, 3>> removed;
    for (const auto face : across) {
      std::array<Mesh::VertexHandle, 3> corners;
      int c = 0;
      for (const auto v : mesh.fv_range(face)) corners[static_cast<std::size_t>(c++)] = v;
      removed.push_back(corners);
      mesh.delete_face(face, /*delete_isolated_vertices=*/false);
    }
    // The widened loop runs through the loop edges that stayed and the
    // removed faces' own edges, now on the boundary.
    Mesh::HalfedgeHandle start;
    for (const auto& edge : w.loop_edges)
      if (!start.is_valid() && on_boundary(edge)) start = mesh.find_halfedge(edge[0], edge[1]);
    for (const auto& corners : removed)
      for (int c = 0; c < 3 && !start.is_valid(); ++c)
        if (on_boundary({corners[static_cast<std::size_t>(c)], corners[static_cast<std::size_t>((c + 1) % 3)]}))
          start = mesh.find_halfedge(corners[static_cast<std::size_t>(c)], corners[static_cast<std::size_t>((c + 1) % 3)]);
    std::vector<Mesh::HalfedgeHandle> loop;
    if (start.is_valid()) loop = loop_from(mesh, start, max_hole_edges);
    std::size_t added = 0;
    FillAttempt retry;
    if (!loop.empty() && loop.size() <= max_hole_edges) retry = try_fill(mesh, loop, point_normals, added);
    if (retry.filled) {
      --report.holes_refused;
      ++report.holes_filled;
      ++report.holes_widened;
      report.faces_added += added;
      report.faces_replaced += removed.size();
      continue;
    }
    // Undone: the faces of a partial fill out, the removed faces back in;
    // one that no longer fits is counted as replaced (it is gone).
    for (const auto face : retry.added) mesh.delete_face(face, /*delete_isolated_vertices=*/false);
    omerr().disable();
    for (const auto& corners : removed)
      if (!mesh.add_face(corners[0], corners[1], corners[2]).is_valid()) ++report.faces_replaced;
    omerr().enable();
  }
  // Deleted faces and edges out; no vertex was deleted, so vertex i stays vertex i.
  mesh.garbage_collection();
  mesh.release_face_status();
  mesh.release_edge_status();
  mesh.release_halfedge_status();
  mesh.release_vertex_status();
  return report;
}

}  // namespace gmnf

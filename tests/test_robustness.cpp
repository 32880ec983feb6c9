// Hostile input: a corpus of bad files generated here, each either handled
// (with the handling checked) or refused with one clear line naming the file,
// the element and the reason, by the library and by `gmnf info`. Also: the
// crashing inputs fuzzing found (tests/regressions/), and interrupted writes.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gmnf/core/error.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/report_check.hpp"
#include "gmnf/metrics/evaluate.hpp"
#include "gmnf/pipeline/pipeline.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- building bad files

template <typename T>
void append(std::string& bytes, T value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}

const std::vector<Vec3> kTetraPoints = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<Triangle> kTetraFaces = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};

std::string ply_header(const std::string& format, long long vertices, long long faces,
                       const std::string& vertex_type = "float") {
  std::string h = "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(vertices) + "\nproperty " +
                  vertex_type + " x\nproperty " + vertex_type + " y\nproperty " + vertex_type + " z\n";
  if (faces >= 0) h += "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\n";
  return h + "end_header\n";
}

std::string binary_ply(const std::vector<Vec3>& points, const std::vector<Triangle>& faces) {
  std::string b = ply_header("binary_little_endian", static_cast<long long>(points.size()),
                             static_cast<long long>(faces.size()));
  for (const Vec3& p : points)
    for (int k = 0; k < 3; ++k) append(b, static_cast<float>(p[k]));
  for (const Triangle& t : faces) {
    append(b, std::uint8_t(3));
    for (int i : t) append(b, std::int32_t(i));
  }
  return b;
}

std::string ascii_ply(const std::vector<std::string>& vertex_lines, const std::vector<std::string>& face_lines) {
  std::string b = ply_header("ascii", static_cast<long long>(vertex_lines.size()),
                             static_cast<long long>(face_lines.size()));
  for (const auto& l : vertex_lines) b += l + "\n";
  for (const auto& l : face_lines) b += l + "\n";
  return b;
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& triangles, std::uint32_t declared) {
  std::string b(80, ' ');
  append(b, declared);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) append(b, 0.0f);
    for (const Vec3& p : t)
      for (int k = 0; k < 3; ++k) append(b, static_cast<float>(p[k]));
    append(b, std::uint16_t(0));
  }
  return b;
}

std::vector<std::array<Vec3, 3>> tetra_corners() {
  std::vector<std::array<Vec3, 3>> c;
  for (const Triangle& t : kTetraFaces) c.push_back({kTetraPoints[t[0]], kTetraPoints[t[1]], kTetraPoints[t[2]]});
  return c;
}

std::string pcd_header(const std::string& data, long long width, long long height, long long points,
                       const std::string& fields = "x y z", const std::string& size = "4 4 4",
                       const std::string& type = "F F F") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
         "\nCOUNT 1 1 1\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " + data + "\n";
}

std::string binary_pcd(const std::vector<Vec3>& points) {
  std::string b = pcd_header("binary", static_cast<long long>(points.size()), 1, static_cast<long long>(points.size()));
  for (const Vec3& p : points)
    for (int k = 0; k < 3; ++k) append(b, static_cast<float>(p[k]));
  return b;
}

/// binary_compressed with LZF literal runs only (valid LZF), fields stored one after the other.
std::string compressed_pcd(const std::vector<Vec3>& points) {
  std::string raw;
  for (int k = 0; k < 3; ++k)
    for (const Vec3& p : points) append(raw, static_cast<float>(p[k]));
  std::string packed;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    packed.push_back(static_cast<char>(n - 1));
    packed.append(raw, i, n);
  }
  std::string b = pcd_header("binary_compressed", static_cast<long long>(points.size()), 1,
                             static_cast<long long>(points.size()));
  append(b, static_cast<std::uint32_t>(packed.size()));
  append(b, static_cast<std::uint32_t>(raw.size()));
  return b + packed;
}

std::string random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 random(seed);
  std::string b(n, '\0');
  for (char& c : b) c = static_cast<char>(random() & 0xff);
  return b;
}

std::string obj(const std::vector<Vec3>& points, const std::string& faces) {
  std::ostringstream s;
  s.precision(17);
  for (const Vec3& p : points) s << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  return s.str() + faces;
}

std::string cut(std::string bytes, std::size_t keep) {
  bytes.resize(std::min(keep, bytes.size()));
  return bytes;
}

// ---------------------------------------------------------------- the corpus

struct Outcome {
  MeshReadResult mesh;
  PointCloud cloud;
  bool is_cloud = false;
};

struct BadInput {
  std::string file;   ///< name, its extension selects the reader
  std::string bytes;  ///< content
  /// Refused: the element and a piece of the reason the error must name. Empty: must be read.
  std::string element;
  std::string reason;
  /// For inputs that are read: what the handling must be.
  std::function<void(const Outcome&)> check;
};

BadInput refused(std::string file, std::string bytes, std::string element, std::string reason) {
  return {std::move(file), std::move(bytes), std::move(element), std::move(reason), nullptr};
}
BadInput handled(std::string file, std::string bytes, std::function<void(const Outcome&)> check) {
  return {std::move(file), std::move(bytes), "", "", std::move(check)};
}

std::vector<BadInput> corpus() {
  std::vector<BadInput> c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  // Empty and junk files, every format.
  for (const char* ext : {"obj", "off", "stl", "ply", "pcd", "xyz"}) {
    c.push_back(refused(std::string("empty.") + ext, "", "", "empty file"));
    c.push_back(refused(std::string("random.") + ext, random_bytes(3000, 17), "", ""));
  }
  c.push_back(refused("blank.xyz", "\n  \n# only a comment\n", "", "no points"));
  c.push_back(handled("comments_only.obj", "# nothing here\n\n", [](const Outcome& o) {
    CHECK(o.mesh.mesh.n_vertices() == 0);  // an empty mesh, reported as such
  }));

  // Truncated binary files.
  const std::string ply = binary_ply(kTetraPoints, kTetraFaces);
  const std::size_t ply_header_size = ply_header("binary_little_endian", 4, 4).size();
  c.push_back(refused("cut_vertices.ply", cut(ply, ply_header_size + 20), "header", "more data"));
  c.push_back(refused("cut_faces.ply", cut(ply, ply.size() - 3), "face 3", "truncated"));
  c.push_back(refused("cut_header.ply", cut(ply, ply.find("property")), "header", "end_header"));
  const std::string stl = binary_stl(tetra_corners(), 4);
  c.push_back(refused("cut.stl", cut(stl, stl.size() - 10), "header", "claims 4 triangles"));
  c.push_back(refused("cut_short.stl", cut(stl, 60), "", "not an STL file"));
  const std::string pcd = binary_pcd(kTetraPoints);
  c.push_back(refused("cut.pcd", cut(pcd, pcd.size() - 5), "header", "truncated"));
  const std::string zpcd = compressed_pcd(kTetraPoints);
  c.push_back(refused("cut_compressed.pcd", cut(zpcd, zpcd.size() - 5), "header", "truncated"));
  c.push_back(refused("cut_compressed_sizes.pcd", cut(zpcd, zpcd.size() - 48 - 5), "header", "size fields"));
  const std::string ascii = ascii_ply({"0 0 0", "1 0 0", "0 1 0"}, {"3 0 1 2"});
  c.push_back(refused("cut_ascii.ply", cut(ascii, ascii.size() - 2), "face 0", "fewer values"));
  c.push_back(refused("cut.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n", "face 1", "file ends"));

  // Headers that lie about their counts: refused before anything is allocated.
  c.push_back(refused("two_billion.ply", ply_header("binary_little_endian", 2000000000, 1) + cut(ply, 200), "header",
                      "more data"));
  c.push_back(refused("two_billion_ascii.ply", ply_header("ascii", 2000000000, 0) + "0 0 0\n", "header", "more data"));
  c.push_back(refused("two_billion_faces.ply", ply_header("binary_little_endian", 3, 2000000000) + cut(ply, 36),
                      "header", "more data"));
  c.push_back(refused("huge_count.ply", ply_header("ascii", 5000000000LL, 0), "line 3", "out of range"));
  c.push_back(refused("no_property_element.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                                                 "property float y\nproperty float z\nelement junk 2000000000\nend_header\n",
                      "header", "no properties"));
  c.push_back(refused("long_list.ply",  // a face of 255 corners in 8 bytes
                      ply_header("binary_little_endian", 3, 1) + std::string(36, '\0') + "\xff" + std::string(8, '\0'),
                      "face 0", "truncated"));
  {
    std::string stl_lie = binary_stl(tetra_corners(), 2000000000);
    c.push_back(refused("two_billion.stl", stl_lie, "header", "claims 2000000000 triangles"));
  }
  c.push_back(refused("two_billion.pcd", pcd_header("binary", 2000000000, 1, 2000000000) + std::string(48, '\0'),
                      "header", "truncated"));
  c.push_back(refused("two_billion_ascii.pcd", pcd_header("ascii", 2000000000, 1, 2000000000) + "0 0 0\n", "header",
                      "more than the ascii data"));
  {
    std::string lie = pcd_header("binary_compressed", 1000000, 1000, 1000000000);
    append(lie, std::uint32_t(10));
    append(lie, std::uint32_t(4000000000u));
    c.push_back(refused("two_billion_compressed.pcd", lie + std::string(10, '\0'), "header", "points need"));
    std::string lie2 = pcd_header("binary_compressed", 100000000, 1, 100000000);
    append(lie2, std::uint32_t(10));
    append(lie2, std::uint32_t(1200000000u));
    c.push_back(refused("inflated_compressed.pcd", lie2 + std::string(10, '\0'), "header", "inconsistent"));
  }
  c.push_back(refused("points_mismatch.pcd", pcd_header("ascii", 2, 2, 5) + "0 0 0\n", "header", "WIDTH x HEIGHT"));
  c.push_back(refused("two_billion.off", "OFF\n2000000000 1 0\n0 0 0\n", "line 2", "more than the file can hold"));

  // Malformed headers.
  c.push_back(refused("no_type.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "header", "TYPE"));
  c.push_back(refused("size_mismatch.pcd", pcd_header("ascii", 1, 1, 1, "x y z", "4 4", "F F F") + "1 2 3\n", "header",
                      "SIZE"));
  c.push_back(refused("float_size2.pcd", pcd_header("ascii", 1, 1, 1, "x y z", "4 4 2", "F F F") + "1 2 3\n", "header",
                      "SIZE 4 or 8"));
  c.push_back(refused("no_xyz.pcd", pcd_header("ascii", 1, 1, 1, "a b c") + "1 2 3\n", "header", "x, y, z"));
  c.push_back(refused("bad_data.pcd", pcd_header("zip", 1, 1, 1) + "1 2 3\n", "line 11", "DATA"));
  c.push_back(refused("junk_header.pcd", "VERSION 0.7\n\x01\x02\x7f junk\nDATA ascii\n", "line 2",
                      "unknown PCD header line '\\x01\\x02\\x7f'"));
  c.push_back(refused("tab_line.pcd", "# .PCD\n\t\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\n"
                                      "DATA ascii\n1 2 3\n",
                      "line 2", "starts with a blank"));
  c.push_back(refused("indented.pcd", "VERSION 0.7\n FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
                      "line 2", "starts with a blank"));
  c.push_back(refused("header_after_data.pcd", pcd_header("binary", 1, 1, 1) + "\nFIELDS a\n" + std::string(12, '\0'),
                      "data", "starts like a header line"));
  c.push_back(refused("ascii_comment.pcd", pcd_header("ascii", 4, 1, 4) + "# a comment\n1 2 3\n4 5 6\n7 8 9\n10 11 12\n",
                      "line 12", "'#' in ASCII data"));
  c.push_back(refused("ascii_comment_later.pcd", pcd_header("ascii", 3, 1, 3) + "1 2 3\n4 5 6\n# late\n7 8 9\n",
                      "line 14", "'#' in ASCII data"));
  c.push_back(refused("header_after_vtab.pcd", pcd_header("binary", 1, 1, 1) + "\vFIELDS a\n" + std::string(12, '\0'),
                      "data", "starts like a header line"));
  c.push_back(refused("header_after_comment.pcd",
                      pcd_header("binary", 1, 1, 1) + "#\x01\x02\nFIELDS a\n" + std::string(12, '\0'), "data",
                      "starts like a header line"));
  c.push_back(refused("two_vertex.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                        "property float z\nelement vertex 1\nproperty float x\nproperty float y\n"
                                        "property float z\nend_header\n0 0 0\n0 0 0\n",
                      "header", "two vertex elements"));
  c.push_back(refused("no_z.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                  "end_header\n0 0\n",
                      "header", "lacks x, y or z"));
  c.push_back(refused("list_x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\n"
                                    "property float y\nproperty float z\nend_header\n1 0 0 0\n",
                      "header", "is a list"));
  c.push_back(refused("float_count.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                         "property float z\nelement face 0\nproperty list float int vertex_indices\n"
                                         "end_header\n0 0 0\n",
                      "line 8", "integer type"));
  c.push_back(refused("bad_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n", "line 2", "unknown PLY format"));
  c.push_back(refused("nul_header.ply", std::string("ply\nformat ascii 1.0\nel") + '\0' + "ment vertex 1\n", "line 3",
                      "unknown header keyword 'el\\x00ment'"));
  c.push_back(refused("face_first.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                                        "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                        "end_header\n3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n",
                      "header", "before the vertex element"));
  c.push_back(refused("stl_vertex_outside.stl", "solid x\nvertex 0 0 0\nendsolid\n", "line 2", "outside"));
  c.push_back(refused("stl_open_facet.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", "line 4",
                      "inside a facet"));
  c.push_back(refused("xyz_columns.xyz", "0 0 0\n1 1 1 0 0 1\n", "line 2", "expected 3 values"));
  c.push_back(refused("xyz_four.xyz", "0 0 0 1\n", "line 1", "found 4 values"));
  c.push_back(refused("obj_short_vertex.obj", "v 0 0\n", "line 1", "three coordinates"));
  c.push_back(refused("obj_word.obj", "v 0 0 zero\n", "line 1", "expected a number, found 'zero'"));
  c.push_back(refused("ply_word.ply", ascii_ply({"0 0 0", "1 zero 0", "0 1 0"}, {}), "vertex 1 (line 11)", "'zero'"));

  // NaN and Inf coordinates: meshes refuse them (naming the vertex), clouds keep and count them.
  auto nan_points = kTetraPoints;
  nan_points[2].y() = nan;
  auto inf_points = kTetraPoints;
  inf_points[3].z() = -inf;
  c.push_back(refused("nan.obj", obj(nan_points, "f 1 2 3\n"), "vertex 2", "non-finite"));
  c.push_back(refused("inf.obj", obj(inf_points, "f 1 2 3\n"), "vertex 3", "non-finite"));
  c.push_back(refused("overflow.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 1", "non-finite"));
  c.push_back(refused("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "vertex 1", "non-finite"));
  c.push_back(refused("nan.ply", binary_ply(nan_points, kTetraFaces), "vertex 2", "non-finite"));
  c.push_back(refused("inf_ascii.ply", ascii_ply({"0 0 0", "inf 0 0", "0 1 0"}, {"3 0 1 2"}), "vertex 1", "non-finite"));
  {
    auto corners = tetra_corners();
    corners[1][2].x() = nan;
    c.push_back(refused("nan.stl", binary_stl(corners, 4), "vertex", "non-finite"));
  }
  c.push_back(refused("inf_ascii.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                       "vertex 0 -inf 0\nendloop\nendfacet\nendsolid\n",
                      "vertex 2", "non-finite"));
  auto count_non_finite_is = [](std::size_t n) {
    return [n](const Outcome& o) {
      CHECK(o.is_cloud);
      CHECK(count_non_finite(o.cloud.points) == n);
    };
  };
  c.push_back(handled("nan.pcd", binary_pcd(nan_points), count_non_finite_is(1)));
  c.push_back(handled("inf_compressed.pcd", compressed_pcd(inf_points), count_non_finite_is(1)));
  c.push_back(handled("all_nan.pcd", binary_pcd({Vec3::Constant(nan), Vec3::Constant(nan)}), count_non_finite_is(2)));
  c.push_back(handled("nan.xyz", "0 0 0\nnan nan nan\n1 1 1\n", count_non_finite_is(1)));
  c.push_back(handled("nan_cloud.ply", ply_header("ascii", 2, -1) + "0 0 0\nnan 1 1\n", count_non_finite_is(1)));

  // Face indices out of range or repeated within a face.
  c.push_back(refused("index_high.obj", obj(kTetraPoints, "f 1 2 3\nf 1 2 9\n"), "line 6", "refers to vertex 9"));
  c.push_back(refused("index_zero.obj", obj(kTetraPoints, "f 0 1 2\n"), "line 5", "refers to vertex 0"));
  c.push_back(refused("index_negative.obj", obj(kTetraPoints, "f -1 -2 -9\n"), "line 5", "refers to vertex -9"));
  c.push_back(refused("index_high.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "line 6", "out of range"));
  c.push_back(refused("index_high.ply", binary_ply(kTetraPoints, {{0, 1, 2}, {0, 1, 4}}), "face 1", "out of range"));
  c.push_back(refused("index_negative.ply", binary_ply(kTetraPoints, {{0, -1, 2}}), "face 0", "out of range"));
  c.push_back(refused("index_fraction.ply", ascii_ply({"0 0 0", "1 0 0", "0 1 0"}, {"3 0 1.5 2"}), "face 0",
                      "not an integer"));
  c.push_back(refused("index_nan.ply", ascii_ply({"0 0 0", "1 0 0", "0 1 0"}, {"3 0 nan 2"}), "face 0", "out of range"));
  c.push_back(refused("length_nan.ply", ascii_ply({"0 0 0", "1 0 0", "0 1 0"}, {"nan 0 1 2"}), "face 0",
                      "list length"));
  c.push_back(handled("repeated_index.obj", obj(kTetraPoints, "f 1 1 2\nf 1 2 3\nf 1 2 2 3\n"), [](const Outcome& o) {
    CHECK(o.mesh.faces.faces_degenerate == 2);  // (1 1 2) and the first fan triangle (1 2 2) of the quad
    CHECK(o.mesh.faces.faces_duplicate == 1);   // the quad's second triangle repeats face 2
    CHECK(o.mesh.mesh.n_faces() == 1);
  }));
  c.push_back(handled("repeated_index.ply", binary_ply(kTetraPoints, {{3, 3, 3}, {0, 1, 2}}), [](const Outcome& o) {
    CHECK(o.mesh.faces.faces_degenerate == 1);
    CHECK(o.mesh.mesh.n_faces() == 1);
  }));
  c.push_back(handled("two_corner_face.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n3 0 1 2\n", [](const Outcome& o) {
    CHECK(o.mesh.file.faces_too_small == 1);
    CHECK(o.mesh.mesh.n_faces() == 1);
  }));

  // Non-manifold configurations: refused faces are counted, vertices are never duplicated.
  const std::vector<Vec3> fan_points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  c.push_back(handled("edge_fan.obj", obj(fan_points, "f 1 2 3\nf 2 1 4\nf 1 2 5\nf 2 1 6\n"), [](const Outcome& o) {
    CHECK(o.mesh.faces.faces_refused == 2);  // four faces on one edge: two fit
    CHECK(o.mesh.mesh.n_vertices() == 6);
  }));
  c.push_back(handled("flipped.obj", obj(kTetraPoints, "f 1 2 3\nf 1 2 4\n"), [](const Outcome& o) {
    // Same edge direction twice (inconsistent orientation): the second face is
    // turned to agree with the first (ties keep the first face's order), not refused.
    CHECK(o.mesh.faces.faces_refused == 0);
    CHECK(o.mesh.faces.faces_reoriented == 1);
    CHECK(o.mesh.mesh.n_faces() == 2);
  }));
  const std::vector<Vec3> bowtie = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, 1, 1}, {1, 0, 1}};
  c.push_back(handled("bowtie.obj", obj(bowtie, "f 1 2 3\nf 1 4 5\nf 1 6 7\n"), [](const Outcome& o) {
    const FaceInsertionReport& f = o.mesh.faces;
    CHECK(f.faces_added + f.faces_lost() == 3);  // a vertex shared by three separate fans: all counted
    CHECK(o.mesh.mesh.n_vertices() == 7);
  }));
  c.push_back(handled("duplicate_face.ply", binary_ply(kTetraPoints, {{0, 1, 2}, {2, 0, 1}, {0, 1, 2}}),
                      [](const Outcome& o) {
                        CHECK(o.mesh.faces.faces_duplicate == 2);
                        CHECK(o.mesh.mesh.n_faces() == 1);
                      }));

  // Small and degenerate geometry that must simply work.
  c.push_back(handled("single_triangle.stl", binary_stl({tetra_corners()[0]}, 1), [](const Outcome& o) {
    CHECK(o.mesh.mesh.n_faces() == 1);
    CHECK(o.mesh.mesh.n_vertices() == 3);
  }));
  c.push_back(handled("single_point.xyz", "1 2 3\n", [](const Outcome& o) { CHECK(o.cloud.size() == 1); }));
  c.push_back(handled("isolated.obj", obj(fan_points, "f 1 2 3\n"), [](const Outcome& o) {
    CHECK(o.mesh.mesh.n_vertices() == 6);
    CHECK(mesh_statistics(o.mesh.mesh).isolated_vertices == 3);
  }));
  c.push_back(handled("duplicate_vertices.obj", obj({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}}, "f 1 2 3\nf 4 3 2\n"),
                      [](const Outcome& o) {
                        CHECK(o.mesh.mesh.n_vertices() == 4);  // kept: no silent welding outside STL
                        CHECK(o.mesh.mesh.n_faces() == 2);
                      }));
  c.push_back(handled("zero_area.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n3 0 1 2\n3 0 3 1\n",
                      [](const Outcome& o) {
                        CHECK(o.mesh.faces.faces_zero_area == 1);
                        CHECK(o.mesh.mesh.n_faces() == 2);
                      }));
  c.push_back(handled("all_zero_area.stl", binary_stl({{Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)}}, 1),
                      [](const Outcome& o) {
                        CHECK(o.mesh.faces.faces_degenerate == 1);  // three welded corners: one vertex
                        CHECK(o.mesh.mesh.n_faces() == 0);
                      }));
  auto scaled = [](double s) {
    std::vector<Vec3> p;
    for (const Vec3& q : kTetraPoints) p.push_back(q * s);
    return p;
  };
  c.push_back(handled("huge.obj", obj(scaled(1e30), "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n"), [](const Outcome& o) {
    CHECK(o.mesh.mesh.n_faces() == 4);
    CHECK(mesh_statistics(o.mesh.mesh).mean_edge_length == Approx(1e30 * (3 + 3 * std::sqrt(2.0)) / 6));
  }));
  c.push_back(handled("tiny.ply", binary_ply(scaled(1e-30), kTetraFaces), [](const Outcome& o) {
    CHECK(o.mesh.faces.faces_zero_area == 0);  // 1e-60 areas are small, not zero
    CHECK(mesh_statistics(o.mesh.mesh).mean_edge_length > 0);
  }));
  c.push_back(refused("too_huge.obj", obj(scaled(1e200), "f 1 2 3\n"), "vertex 1", "beyond"));
  c.push_back(refused("too_huge.xyz", "0 0 0\n-1e39 0 0\n", "point 1", "beyond"));
  c.push_back(refused("too_huge.ply", ply_header("binary_little_endian", 3, -1, "double") +
                                          std::string(24, '\0') + std::string(7, '\0') + "\x7f" + std::string(40, '\0'),
                      "point 1", "beyond"));  // x of point 1 is the double 5.5e303
  c.push_back(handled("huge.pcd", binary_pcd(scaled(1e30)), count_non_finite_is(0)));
  c.push_back(handled("tiny.xyz", "1e-30 0 0\n0 1e-30 0\n0 0 1e-30\n",
                      count_non_finite_is(0)));
  c.push_back(handled("denormal.off", "OFF\n3 1 0\n0 0 0\n1e-310 0 0\n0 1e-400 0\n3 0 1 2\n", [](const Outcome& o) {
    CHECK(o.mesh.mesh.n_faces() == 1);
    CHECK(o.mesh.faces.faces_zero_area == 1);  // 1e-400 reads as 0
  }));

  // Texts that are valid but unusual.
  c.push_back(handled("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",
                      [](const Outcome& o) { CHECK(o.mesh.mesh.n_faces() == 1); }));
  c.push_back(handled("bom.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                      [](const Outcome& o) { CHECK(o.mesh.mesh.n_faces() == 1); }));
  c.push_back(handled("bom.xyz", "\xEF\xBB\xBF" "0 0 0\n1 1 1\n", [](const Outcome& o) { CHECK(o.cloud.size() == 2); }));
  c.push_back(handled("extra_element.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                           "element edge 1\nproperty int a\nproperty int b\nend_header\n0 0 0\n1 0 0\n"
                                           "0 1 0\n3 0 1 2\n0 1\n",
                      [](const Outcome& o) { CHECK(o.mesh.mesh.n_faces() == 1); }));
  return c;
}

bool is_cloud_extension(const fs::path& path) {
  const std::string ext = extension_of(path);
  return ext == "pcd" || ext == "xyz";
}

Outcome read_input(const fs::path& path) {
  Outcome o;
  o.is_cloud = is_cloud_extension(path) || (extension_of(path) == "ply" && is_cloud_file(path));
  if (o.is_cloud) o.cloud = read_cloud(path);
  else o.mesh = read_mesh(path);
  return o;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream s(text);
  for (std::string line; std::getline(s, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

/// True when `text` holds a token that prints a non-finite number.
bool mentions_non_finite(const std::string& text) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return std::tolower(ch); });
  for (const char* word : {"nan", "inf", "null"}) {
    for (std::size_t at = lower.find(word); at != std::string::npos; at = lower.find(word, at + 1)) {
      const bool starts = at == 0 || !std::isalpha(static_cast<unsigned char>(lower[at - 1]));
      const std::size_t end = at + std::strlen(word);
      const bool ends = end == lower.size() || !std::isalpha(static_cast<unsigned char>(lower[end]));
      if (starts && ends) return true;
    }
  }
  return false;
}

}  // namespace

TEST_CASE("every bad input is handled or refused with one clear line, by the library and by gmnf info",
          "[robustness]") {
  test::TempDir dir;
  const std::vector<BadInput> inputs = corpus();
  std::size_t refused_count = 0, handled_count = 0;
  for (const BadInput& input : inputs) {
    INFO("input " << input.file);
    const fs::path path = dir / input.file;
    {
      std::ofstream out(path, std::ios::binary);
      out << input.bytes;
    }
    const bool expect_error = !input.check;
    // The library.
    try {
      const Outcome outcome = read_input(path);
      CHECK_FALSE(expect_error);
      if (input.check) input.check(outcome);
      if (!outcome.is_cloud) {
        const FaceInsertionReport& f = outcome.mesh.faces;
        CHECK(f.faces_added + f.faces_lost() == f.faces_in);  // no face vanishes uncounted
        CHECK(outcome.mesh.mesh.n_vertices() == outcome.mesh.file.soup.positions.size());
        // What was read can be written again, to every format, with nothing non-finite.
        for (const char* ext : {"ply", "obj", "off", "stl"}) {
          const fs::path copy = dir / ("copy." + std::string(ext));
          write_mesh(outcome.mesh.mesh, copy);
          const MeshFileData back = read_mesh_file(copy);
          for (const Vec3& p : back.soup.positions) CHECK(p.allFinite());
        }
      }
      handled_count += 1;
    } catch (const Error& e) {
      INFO("error: " << e.what());
      CHECK(expect_error);
      CHECK(e.file() == path.string());
      if (!input.element.empty()) CHECK_THAT(e.element(), Catch::Contains(input.element));
      if (!input.reason.empty()) CHECK_THAT(e.reason(), Catch::Contains(input.reason));
      CHECK_FALSE(e.reason().empty());
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
      refused_count += 1;
    }

    // The command line: an exit code (never a signal), one line on failure, no NaN on success.
    std::string output;
    const int status = test::run_command(test::gmnf_binary() + " info '" + path.string() + "'", &output);
    INFO("gmnf info output: " << output);
    CHECK(status < 128);
    if (expect_error) {
      CHECK(status == 1);
      const std::vector<std::string> lines = lines_of(output);
      REQUIRE(lines.size() == 1);
      CHECK_THAT(lines[0], Catch::Contains(path.string()));
      if (!input.element.empty()) CHECK_THAT(lines[0], Catch::Contains(input.element));
    } else {
      CHECK(status == 0);
      CHECK_FALSE(mentions_non_finite(output.substr(output.find('\n') + 1)));  // after the file name
      std::string json;
      REQUIRE(test::run_command(test::gmnf_binary() + " info --json '" + path.string() + "'", &json) == 0);
      nlohmann::json parsed = nlohmann::json::parse(json);
      parsed.erase("file");
      CHECK_FALSE(mentions_non_finite(parsed.dump()));  // NaN would be written as null
    }
  }
  // The corpus, for the record (see the README's robustness section).
  WARN("bad inputs tried: " << inputs.size() << " (" << refused_count << " refused, " << handled_count << " handled)");
  CHECK(inputs.size() >= 90);
}

TEST_CASE("a PLY header claiming two billion vertices is refused without allocating them", "[robustness]") {
  test::TempDir dir;
  const fs::path path = dir / "lie.ply";
  {
    std::ofstream out(path, std::ios::binary);
    out << ply_header("binary_little_endian", 2000000000, -1) << std::string(64, '\0');
  }
  // The reader checks the declared size against the file before it reserves anything
  // (2e9 vertices of 24 bytes would be 48 GB).
  CHECK_THROWS_WITH(read_cloud(path), Catch::Contains("header declares more data"));
  CHECK_THROWS_WITH(read_mesh(path), Catch::Contains("header declares more data"));
}

TEST_CASE("the crashing inputs found by fuzzing stay fixed", "[robustness]") {
  const fs::path folder = fs::path(GMNF_SOURCE_DIR) / "tests" / "regressions";
  REQUIRE(fs::is_directory(folder));
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const fs::path path = entry.path();
    const std::string ext = extension_of(path);
    if (ext != "obj" && ext != "off" && ext != "stl" && ext != "ply" && ext != "pcd" && ext != "xyz") continue;
    INFO(path.string());
    ++files;
    // Each is read both ways; an Error is fine, a crash or any other exception is not.
    for (bool as_cloud : {false, true}) {
      try {
        if (as_cloud) read_cloud(path);
        else if (!is_cloud_extension(path)) read_mesh(path);
      } catch (const Error& e) {
        CHECK(std::string(e.what()).find('\n') == std::string::npos);
      }
    }
    std::string output;
    const int status = test::run_command(test::gmnf_binary() + " info '" + path.string() + "'", &output);
    INFO(output);
    CHECK(status < 128);
    if (status != 0) CHECK(lines_of(output).size() == 1);
  }
  CHECK(files > 0);
}

TEST_CASE("writers refuse non-finite values instead of writing garbage", "[robustness]") {
  test::TempDir dir;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TriangleSoup soup = test::tetrahedron();
  soup.positions[1].z() = nan;
  for (const char* ext : {"ply", "obj", "off", "stl"})
    CHECK_THROWS_WITH(write_mesh(soup, dir / ("m." + std::string(ext))),
                      Catch::Contains("vertex 1") && Catch::Contains("non-finite"));
  Mesh mesh = make_mesh(test::tetrahedron());
  mesh.set_point(Mesh::VertexHandle(2), {0.0, std::numeric_limits<double>::infinity(), 0.0});
  CHECK_THROWS_WITH(write_mesh(mesh, dir / "mesh.ply"), Catch::Contains("vertex 2"));

  PointCloud cloud;
  cloud.points = {{0, 0, 0}, {nan, nan, nan}, {1, 1, 1}};
  cloud.width = 3;
  CHECK_THROWS_WITH(write_cloud(cloud, dir / "c.ply"), Catch::Contains("point 1") && Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(write_cloud(cloud, dir / "c.xyz"), Catch::Contains("point 1"));
  write_cloud(cloud, dir / "c.pcd");  // PCD keeps missing points
  CHECK(count_non_finite(read_cloud(dir / "c.pcd").points) == 1);
  cloud.normals = {{0, 0, 1}, {nan, nan, nan}, {0, nan, 1}};
  CHECK_THROWS_WITH(write_cloud(cloud, dir / "n.pcd"), Catch::Contains("point 2") && Catch::Contains("normal"));
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.path())) left.push_back(entry.path().filename().string());
  CHECK(left == std::vector<std::string>{"c.pcd"});
}

// ---------------------------------------------------------------- interrupted writes

namespace {

/// Forks a child that installs the interrupt cleanup, starts an atomic write
/// of `target`, tells the parent, and waits; the parent sends `signal_number`.
/// Returns the child's wait status.
int interrupted_write(const fs::path& target, int signal_number) {
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(ready[0]);
    install_interrupt_cleanup();
    AtomicFile file(target, WriteOptions{});
    file.stream() << "ply\nformat ascii 1.0\n" << std::string(100000, 'x');
    file.stream().flush();
    const char byte = 1;
    if (::write(ready[1], &byte, 1) != 1) ::_exit(3);
    for (;;) ::pause();  // mid-write: the signal ends the process here
  }
  ::close(ready[1]);
  char byte = 0;
  const bool started = ::read(ready[0], &byte, 1) == 1;
  ::close(ready[0]);
  if (started) ::kill(child, signal_number);
  else ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(started);
  return status;
}

}  // namespace

TEST_CASE("SIGINT or SIGTERM during a write leaves no partial output file", "[robustness]") {
  for (int signal_number : {SIGTERM, SIGINT}) {
    INFO("signal " << signal_number);
    test::TempDir dir;
    // A new file: neither the target nor a temporary file remains.
    int status = interrupted_write(dir / "new.ply", signal_number);
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == signal_number);  // ends with the signal's status
    CHECK(fs::is_empty(dir.path()));
    // An existing file is left as it was.
    write_mesh(test::tetrahedron(), dir / "old.ply");
    const auto size = fs::file_size(dir / "old.ply");
    status = interrupted_write(dir / "old.ply", signal_number);
    CHECK(WIFSIGNALED(status));
    CHECK(fs::file_size(dir / "old.ply") == size);
    CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 1);
    CHECK(read_mesh(dir / "old.ply").mesh.n_faces() == 4);
  }
}

// ---------------------------------------------------------------- hostile pipeline YAML

namespace {

std::vector<Diagnostic> pipeline_problems(const std::string& yaml, const std::string& name = "hostile.yaml") {
  PipelineOptions options;
  options.use_environment = false;
  return Pipeline::from_string(yaml, options, name).validate();
}

std::string all_lines(const std::vector<Diagnostic>& problems) {
  std::string text;
  for (const Diagnostic& d : problems) text += d.to_string() + "\n";
  return text;
}

/// Some diagnostic is at `line` of hostile.yaml and mentions `text`; every one is a single line naming the file.
void require_problem(const std::vector<Diagnostic>& problems, int line, const std::string& text) {
  INFO(all_lines(problems));
  REQUIRE_FALSE(problems.empty());
  bool found = false;
  for (const Diagnostic& d : problems) {
    const std::string s = d.to_string();
    CHECK(s.find('\n') == std::string::npos);
    CHECK(s.rfind("hostile.yaml:", 0) == 0);
    if (d.line == line && s.find(text) != std::string::npos) found = true;
  }
  CHECK(found);
}

std::string repeat(const std::string& s, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

}  // namespace

TEST_CASE("hostile pipeline YAML: tabs, duplicate keys, NUL bytes, several documents", "[robustness][pipeline]") {
  require_problem(pipeline_problems("pipeline:\n\t- type: readers.generate\n"), 2, "tab character in indentation");
  require_problem(pipeline_problems("pipeline:\n  - type: readers.generate\n  \t  faces: 100\n"), 3, "tab character");
  require_problem(pipeline_problems("pipeline:\n  - type: readers.generate\n    faces: 100\n    faces: 200\n"), 4,
                  "duplicate key 'faces' (first at line 3)");
  require_problem(pipeline_problems("pipeline: []\npipeline: []\n"), 2, "duplicate key 'pipeline'");
  require_problem(pipeline_problems(std::string("pipeline:\n  - type: readers.generate\n    shape: fan") + '\0' +
                                    "disk\n"),
                  3, "NUL byte");
  // yaml-cpp reads only the first document: a second one is refused, not silently dropped.
  require_problem(pipeline_problems("pipeline:\n  - type: readers.generate\n---\npipeline:\n  - type: bogus\n"), 4,
                  "a second YAML document");
  CHECK(pipeline_problems("pipeline:\n  - type: readers.generate\n---\n").empty());  // an empty one is nothing
  // Text after a top-level flow collection: yaml-cpp ignores it (YAML::Load) or returns
  // empty documents forever (YAML::LoadAll; fuzz_pipeline's timeout): refused.
  require_problem(pipeline_problems("{pipeline: [{type: readers.generate}]}, x\n"), 1, "text after the end");
  require_problem(pipeline_problems("pipeline: [{type: readers.generate}]\n]\n"), 2, "");
  CHECK(pipeline_problems("\xEF\xBB\xBFpipeline:\n  - type: readers.generate\n").empty());  // BOM
  // A value with a newline or another control character still gives one line.
  require_problem(pipeline_problems("pipeline:\n  - type: \"readers.\\ngenerate\\x01\"\n"), 2,
                  "unknown stage type 'readers.\\ngenerate\\x01'");
}

TEST_CASE("hostile pipeline YAML: anchors and aliases, alias bombs", "[robustness][pipeline]") {
  // Handled: an alias of a scalar is its value.
  const std::string alias = "pipeline:\n  - type: readers.generate\n    faces: &n 300\n  - type: filters.noise\n    seed: *n\n";
  PipelineOptions options;
  options.use_environment = false;
  const Plan plan = Pipeline::from_string(alias, options, "hostile.yaml").plan();
  REQUIRE(plan.stages.size() == 2);
  CHECK(plan.to_json()[1]["options"]["seed"] == 300);
  // Handled: an alias of a whole stage is that stage again (two readers here).
  CHECK(pipeline_problems("pipeline:\n  - &r {type: readers.generate, tag: a}\n  - *r\n").size() == 1);  // tag twice
  // Refused: merge keys ('<<') are not YAML 1.2 and yaml-cpp 0.7 keeps them as a key.
  require_problem(pipeline_problems("o: &o {faces: 100}\npipeline:\n  - <<: *o\n    type: readers.generate\n"), 3,
                  "unknown option '<<'");
  // Billion laughs: ten levels of ten aliases each would be 10^10 nodes when walked
  // naively; each map and list is looked at once, so this ends at once with errors.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level)
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [" +
            repeat("*a" + std::to_string(level - 1) + ", ", 9) + "*a" + std::to_string(level - 1) + "]\n";
  bomb += "pipeline: *a9\n";
  require_problem(pipeline_problems(bomb), 1, "unknown top-level key 'a0'");
  require_problem(pipeline_problems(bomb), 9, "a stage is a map");  // an alias is where its anchor is
  // The same bomb as sweep values and as an option value: refused as values that are not single.
  require_problem(pipeline_problems(bomb.substr(0, bomb.rfind("pipeline")) +
                                    "sweep:\n  readers.generate.faces: *a9\npipeline:\n  - type: readers.generate\n"),
                  9, "must be a single value, not a list");
}

TEST_CASE("hostile pipeline YAML: deep nesting does not overflow the stack", "[robustness][pipeline]") {
  // yaml-cpp 0.7 (Debian 12) stops at a parser depth of 2000 (its DepthGuard: about
  // 500 nested lists or maps) instead of recursing on; a clear message here.
  require_problem(pipeline_problems("pipeline: " + repeat("[", 10000) + repeat("]", 10000) + "\n"), 1,
                  "nested too deeply (yaml-cpp's limit is about 500 levels)");
  require_problem(pipeline_problems("pipeline: " + repeat("{a: ", 10000) + "1" + repeat("}", 10000) + "\n"), 1,
                  "nested too deeply");
  std::string block = "pipeline:\n";
  for (int depth = 1; depth < 3000; ++depth) block += std::string(static_cast<std::size_t>(2 * depth), ' ') + "-\n";
  const std::vector<Diagnostic> problems = pipeline_problems(block);
  INFO(all_lines(problems));
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].line > 1);
  CHECK(problems[0].message.find("nested too deeply") != std::string::npos);
  // Within the limit: read, and refused for what it is.
  require_problem(pipeline_problems("pipeline: " + repeat("[", 400) + repeat("]", 400) + "\n"), 1, "a stage is a map");
}

TEST_CASE("hostile pipeline YAML: a wrong type for every option kind names the file, line and option",
          "[robustness][pipeline]") {
  const std::string yaml =
      "pipeline:\n"
      "  - type: readers.generate\n"
      "    faces: many\n"                    // 3: int, a word
      "    shape: [fandisk, cube]\n"         // 4: choice, a list
      "  - type: filters.noise\n"
      "    level: 1e400\n"                   // 6: double, overflow
      "    seed: 1.5\n"                      // 7: int, a fraction
      "    kind: gausian\n"                  // 8: choice, a typo
      "    fraction: {a: 1}\n"               // 9: double, a map
      "  - type: filters.noise\n"
      "    level: nan\n"                     // 11: double, NaN
      "    seed: 99999999999999999999\n"     // 12: int, out of range of 64 bits
      "    fraction: .inf\n"                 // 13: double, YAML infinity
      "  - type: writers.mesh\n"
      "    filename:\n"                      // 15: output file, no value
      "    overwrite: maybe\n"               // 16: bool, a word
      "    binary: 1\n"                      // 17: bool, a number
      "  - type: readers.mesh\n"
      "    filename: [a.ply]\n"              // 19: input file, a list
      "  - type: writers.mesh\n"
      "    inputs: {a: b}\n"                 // 21: inputs, a map
      "    filename: \"\"\n";                // 22: output file, empty
  const std::vector<Diagnostic> problems = pipeline_problems(yaml);
  require_problem(problems, 3, "expected an integer, got 'many'");
  require_problem(problems, 4, "must be a single value, not a list");
  require_problem(problems, 6, "expected a number, got '1e400'");
  require_problem(problems, 7, "expected an integer, got '1.5'");
  require_problem(problems, 8, "did you mean 'gaussian'?");
  require_problem(problems, 9, "must be a single value, not a map");
  require_problem(problems, 11, "expected a number, got 'nan'");
  require_problem(problems, 12, "expected an integer, got '99999999999999999999'");
  require_problem(problems, 13, "expected a number, got '.inf'");
  require_problem(problems, 15, "has no value");
  require_problem(problems, 16, "expected true or false, got 'maybe'");
  require_problem(problems, 17, "expected true or false, got '1'");
  require_problem(problems, 19, "must be a single value, not a list");
  require_problem(problems, 21, "must be a single value, not a map");
  require_problem(problems, 22, "expected a file name");
}

TEST_CASE("hostile pipeline YAML: sweeps too large to run and oversized includes are refused", "[robustness][pipeline]") {
  // 2^40 combinations: refused before one is allocated.
  std::string sweep = "sweep:\n";
  for (int axis = 0; axis < 40; ++axis) sweep += "  n" + std::to_string(axis) + ".seed: [1, 2]\n";
  sweep += "pipeline:\n  - type: readers.generate\n";
  for (int axis = 0; axis < 40; ++axis) sweep += "  - type: filters.noise\n    tag: n" + std::to_string(axis) + "\n";
  require_problem(pipeline_problems(sweep), 2, "combinations (the product of its list lengths); at most 1000");
  PipelineOptions options;
  options.use_environment = false;
  CHECK(Pipeline::from_string(sweep, options, "hostile.yaml").combinations() == (std::size_t(1) << 40));
  CHECK_THROWS_AS(Pipeline::from_string(sweep, options, "hostile.yaml").plan(), ValidationError);
  // 70 axes of 2 overflow 64 bits: still refused.
  std::string overflow = "sweep:\n";
  for (int axis = 0; axis < 70; ++axis) overflow += "  n" + std::to_string(axis) + ".seed: [1, 2]\n";
  overflow += "pipeline:\n  - type: readers.generate\n";
  for (int axis = 0; axis < 70; ++axis) overflow += "  - type: filters.noise\n    tag: n" + std::to_string(axis) + "\n";
  require_problem(pipeline_problems(overflow), 2, "too many combinations");

  test::TempDir dir;
  {
    std::ofstream big(dir / "big.yaml");
    big << "filters.guided:\n" << repeat("  # padding padding padding padding padding padding padding padding\n", 20000);
  }
  require_problem(pipeline_problems("include: " + (dir / "big.yaml").string() + "\npipeline:\n  - type: readers.generate\n"),
                  1, "larger than 1 MiB");
}

TEST_CASE("the pipeline inputs found by fuzzing stay fixed", "[robustness][pipeline]") {
  // The same path as tests/fuzz/fuzz_pipeline.cpp: parse, validate, plan when valid.
  const fs::path folder = fs::path(GMNF_SOURCE_DIR) / "tests" / "regressions";
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (extension_of(entry.path()) != "yaml") continue;
    INFO(entry.path().string());
    ++files;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    PipelineOptions options;
    options.use_environment = false;
    try {
      const Pipeline pipeline = Pipeline::from_string(text.str(), options, "fuzz.yaml");
      const std::vector<Diagnostic> problems = pipeline.validate();
      for (const Diagnostic& d : problems) CHECK(d.to_string().find('\n') == std::string::npos);
      if (problems.empty()) pipeline.plan();
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
  }
  CHECK(files > 0);
}

// ---------------------------------------------------------------- non-finite numbers in reports

TEST_CASE("report checks name the key path, or the line and column, of a non-finite number", "[robustness]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  nlohmann::json report = {{"pipeline", "p.yaml"}, {"metrics", {{"denoised", {{"d_mean", 0.5}}}}}};
  CHECK(first_non_finite(report).empty());
  CHECK_NOTHROW(check_finite_json(report, "report.json"));
  report["metrics"]["denoised"]["mean_angle_deg"] = nan;
  CHECK(first_non_finite(report) == "metrics.denoised.mean_angle_deg (nan)");
  CHECK_THROWS_WITH(check_finite_json(report, "report.json"),
                    "report.json: metrics.denoised.mean_angle_deg: not a finite number (nan); a report never holds NaN "
                    "or infinity");
  nlohmann::ordered_json ordered = {{"stages", {{{"seconds", 1.0}}, {{"seconds", -inf}}}}};
  CHECK(first_non_finite(ordered) == "stages[1].seconds (-inf)");
  CHECK(first_non_finite(nlohmann::json{{"undefined", nullptr}, {"n", 3}}).empty());  // null: documented undefined

  CHECK_NOTHROW(check_finite_table("a,b,c\n1,n/a,\n\"x, nan\",2,3\n", "t.csv", TableFormat::Csv));  // quoted text
  CHECK_THROWS_WITH(check_finite_table("a,b,c\n1,2,3\n4,-nan,6\n", "t.csv", TableFormat::Csv),
                    Catch::StartsWith("t.csv: line 3, column 'b': not a finite number (-nan)"));
  CHECK_THROWS_WITH(check_finite_table("a,b\n1,2,INF\n", "t.csv", TableFormat::Csv),
                    Catch::StartsWith("t.csv: line 2, column 3:"));
  const std::string markdown = "### T\n\ntext with nan in it\n\n| model | delta |\n| --- | ---: |\n| fandisk | **inf** |\n";
  CHECK_THROWS_WITH(check_finite_table(markdown, "t.md", TableFormat::Markdown),
                    Catch::StartsWith("t.md: line 7, column 'delta': not a finite number (**inf**)"));
  CHECK_NOTHROW(check_finite_table("| a | b |\n| --- | --- |\n| n/a | 1.5 |\n", "t.md", TableFormat::Markdown));
}

TEST_CASE("a report with a non-finite number is not written and leaves an existing file untouched",
          "[robustness]") {
  test::TempDir dir;
  const nlohmann::json bad = {{"metrics", {{"score", std::numeric_limits<double>::quiet_NaN()}}}};
  CHECK_THROWS_WITH(write_json_file(bad, dir / "new.json", WriteOptions{}), Catch::Contains("metrics.score"));
  CHECK_THROWS_WITH(write_table_file("a,b\n1,nan\n", dir / "new.csv", WriteOptions{}), Catch::Contains("column 'b'"));
  CHECK(fs::is_empty(dir.path()));
  write_json_file(nlohmann::json{{"score", 1.0}}, dir / "old.json", WriteOptions{});
  write_table_file("a,b\n1,2\n", dir / "old.csv", WriteOptions{});
  const auto json_size = fs::file_size(dir / "old.json"), csv_size = fs::file_size(dir / "old.csv");
  CHECK_THROWS(write_json_file(bad, dir / "old.json", WriteOptions{}));
  CHECK_THROWS(write_table_file("a,b\n1,inf\n", dir / "old.csv", WriteOptions{}));
  CHECK(fs::file_size(dir / "old.json") == json_size);
  CHECK(fs::file_size(dir / "old.csv") == csv_size);
  CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 2);  // no temporary left
}

namespace {

/// The global stages and test.nan: a mesh with metrics (or a parameter) that are NaN.
const StageRegistry& nan_registry() {
  static StageRegistry registry = [] {
    StageRegistry r = StageRegistry::global();
    StageSpec nan_stage;
    nan_stage.type = "test.nan";
    nan_stage.description = "metrics with a NaN";
    nan_stage.options = {choice_option("where", "metrics", {"metrics", "parameters", "none"}, "where the NaN goes")};
    nan_stage.inputs = {{"mesh", kMesh}};
    nan_stage.produces = kMesh | kMetrics;
    nan_stage.run = [](StageContext& ctx) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      Artifact a;
      a.mesh = ctx.input(0).mesh;
      const bool in_metrics = ctx.text("where") == "metrics";
      a.metrics = std::make_shared<const nlohmann::json>(nlohmann::json{{"faces", 4}, {"score", in_metrics ? nan : 1.0}});
      if (ctx.text("where") == "parameters") ctx.parameter("radius", nan);
      return a;
    };
    r.add(nan_stage);
    return r;
  }();
  return registry;
}

std::string pipeline_error(const std::string& yaml) {
  PipelineOptions options;
  options.registry = &nan_registry();
  options.use_environment = false;
  const Pipeline pipeline = Pipeline::from_string(yaml, options, "nan.yaml");
  INFO(all_lines(pipeline.validate()));
  REQUIRE(pipeline.validate().empty());
  try {
    pipeline.run();
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST_CASE("a pipeline stage with a non-finite metric fails before any table or report is written",
          "[robustness][pipeline]") {
  test::TempDir dir;
  const std::string mesh = (dir / "in.ply").string(), table = (dir / "table.csv").string();
  write_mesh(test::tetrahedron(), mesh);
  const std::string head = "pipeline:\n  - type: readers.mesh\n    filename: " + mesh + "\n  - type: test.nan\n";
  const std::string tail = "  - type: writers.report\n    filename: " + table + "\n    overwrite: true\n";
  CHECK(pipeline_error(head + tail) ==
        "nan.yaml: stage 2 (test.nan): metrics.score (nan) is not a finite number; a report never holds NaN or "
        "infinity");
  CHECK_FALSE(fs::exists(table));
  CHECK_THAT(pipeline_error(head + "    where: parameters\n" + tail),
             Catch::StartsWith("nan.yaml: stage 2 (test.nan): parameters.radius (nan) is not a finite number"));
  CHECK_FALSE(fs::exists(table));
  // An existing table is left as it was (the writer's overwrite: true notwithstanding).
  CHECK(pipeline_error(head + "    where: none\n" + tail).empty());
  const std::string good = [&] {
    std::ifstream in(table);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  CHECK(good == "stage,faces,score\ntest.nan#2,4,1\n");
  CHECK_FALSE(pipeline_error(head + tail).empty());
  std::ifstream in(table);
  std::stringstream again;
  again << in.rdbuf();
  CHECK(again.str() == good);
  CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 2);  // in.ply, table.csv
}

TEST_CASE("an undefined metric is null in JSON and n/a in text, never NaN", "[robustness]") {
  // Every face of the result collapsed to a point: no normal to compare, so the
  // mean angle is undefined (and so reported), while the distances are defined.
  TriangleSoup truth = test::tetrahedron();
  TriangleSoup result = truth;
  for (Vec3& p : result.positions) p = Vec3(0.25, 0.25, 0.25);
  const EvaluationReport report = evaluate(result, truth);
  CHECK(report.compared_faces == 0);
  std::map<std::string, SummaryValue> fields;
  for (const auto& [key, value] : summary_fields(report)) fields[key] = value;
  CHECK(std::holds_alternative<std::nullptr_t>(fields["mean_angle_deg"]));
  CHECK(std::holds_alternative<double>(fields["d_mean"]));

  test::TempDir dir;
  write_mesh(truth, dir / "truth.ply");
  write_mesh(result, dir / "result.obj");
  std::string output;
  const std::string command = test::gmnf_binary() + " evaluate '" + (dir / "result.obj").string() + "' --truth '" +
                              (dir / "truth.ply").string() + "'";
  REQUIRE(test::run_command(command + " --json 2>/dev/null", &output) == 0);
  const nlohmann::json json = nlohmann::json::parse(output);
  CHECK(json["mean_angle_deg"].is_null());
  CHECK(json["d_mean"].is_number());
  REQUIRE(test::run_command(command + " 2>/dev/null", &output) == 0);
  CHECK_THAT(output, Catch::Contains("mean angle (delta)    n/a"));
  CHECK_FALSE(mentions_non_finite(output.substr(output.find('\n') + 1)));
}

// Readers and writers: round trips of every format, refused faces, atomic
// writes, and PCD binary_compressed checked against a parser written here.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "gmnf/core/error.hpp"
#include "gmnf/io/atomic_file.hpp"
#include "gmnf/io/cloud_io.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/mesh_soup_io.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Files in `folder` (names only), to see that no temporary file was left behind.
std::vector<std::string> folder_entries(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A closed mesh with coordinates that need all 17 digits of a double.
TriangleSoup irregular_mesh() {
  TriangleSoup soup = test::tetrahedron();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (Vec3& p : soup.positions) p += Vec3(jitter(random), jitter(random), jitter(random)) / 3.0;
  soup.positions[0].x() = 1.0 / 3.0;
  soup.positions[1].y() = -std::sqrt(2.0) * 1e-7;
  soup.positions[2].z() = 12345.678901234567;
  return soup;
}

/// `p` rounded to float. Through a volatile: GCC 12.2's SLP vectorizer at -O2 drops
/// the double->float->double round trip of two adjacent components.
Vec3 as_float(const Vec3& p) {
  Vec3 q;
  for (int k = 0; k < 3; ++k) {
    volatile float rounded = static_cast<float>(p[k]);
    q[k] = rounded;
  }
  return q;
}

/// The written corners of each face, in order: compares faces independently of vertex numbering.
std::vector<std::array<Vec3, 3>> face_corners(const TriangleSoup& soup, bool to_float) {
  std::vector<std::array<Vec3, 3>> corners;
  for (const Triangle& t : soup.triangles) {
    std::array<Vec3, 3> c;
    for (int k = 0; k < 3; ++k) c[k] = to_float ? as_float(soup.positions[t[k]]) : soup.positions[t[k]];
    corners.push_back(c);
  }
  return corners;
}

// ---- A reference PCD reader for binary_compressed, independent of PCL ----

/// LZF decompression (the format PCL uses for DATA binary_compressed).
std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::size_t out_size) {
  auto require = [](bool ok) {
    if (!ok) throw std::runtime_error("reference LZF decoder: corrupt data");
  };
  std::vector<std::uint8_t> out;
  out.reserve(out_size);
  std::size_t i = 0;
  while (i < in_size) {
    const unsigned control = in[i++];
    if (control < 32) {  // literal run of control + 1 bytes
      const std::size_t length = control + 1;
      require(i + length <= in_size);
      out.insert(out.end(), in + i, in + i + length);
      i += length;
    } else {  // back reference
      std::size_t length = control >> 5;
      require(i < in_size);
      if (length == 7) length += in[i++];
      require(i < in_size);
      const std::size_t distance = ((control & 0x1f) << 8) + in[i++] + 1;
      require(distance <= out.size());
      std::size_t from = out.size() - distance;
      for (std::size_t k = 0; k < length + 2; ++k) out.push_back(out[from++]);
    }
  }
  REQUIRE(out.size() == out_size);
  return out;
}

struct ReferencePcd {
  std::size_t width = 0, height = 0, points = 0;
  std::vector<Vec3> xyz;
};

/// Minimal PCD reader: header, then DATA binary_compressed with float x y z.
ReferencePcd parse_compressed_pcd(const fs::path& path) {
  const std::string bytes = read_bytes(path);
  std::istringstream header(bytes);
  std::vector<std::string> fields;
  std::vector<std::size_t> sizes, counts;
  ReferencePcd pcd;
  std::string line;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "FIELDS") {
      for (std::string w; words >> w;) fields.push_back(w);
    } else if (key == "SIZE") {
      for (std::size_t w; words >> w;) sizes.push_back(w);
    } else if (key == "COUNT") {
      for (std::size_t w; words >> w;) counts.push_back(w);
    } else if (key == "WIDTH") {
      words >> pcd.width;
    } else if (key == "HEIGHT") {
      words >> pcd.height;
    } else if (key == "POINTS") {
      words >> pcd.points;
    } else if (key == "DATA") {
      std::string kind;
      words >> kind;
      REQUIRE(kind == "binary_compressed");
      break;
    }
  }
  if (counts.empty()) counts.assign(fields.size(), 1);
  REQUIRE(fields.size() == sizes.size());
  REQUIRE(fields.size() == counts.size());
  const std::size_t data_start = static_cast<std::size_t>(header.tellg());
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, bytes.data() + data_start, 4);
  std::memcpy(&uncompressed, bytes.data() + data_start + 4, 4);
  REQUIRE(data_start + 8 + compressed <= bytes.size());
  const std::vector<std::uint8_t> data =
      lzf_decompress(reinterpret_cast<const std::uint8_t*>(bytes.data()) + data_start + 8, compressed, uncompressed);
  // Compressed data is stored field by field: all x, then all y, ...
  std::map<std::string, std::size_t> field_start;
  std::size_t offset = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    field_start[fields[f]] = offset;
    offset += sizes[f] * counts[f] * pcd.points;
  }
  REQUIRE(offset == data.size());
  pcd.xyz.resize(pcd.points);
  for (std::size_t i = 0; i < pcd.points; ++i)
    for (int k = 0; k < 3; ++k) {
      float v;
      std::memcpy(&v, data.data() + field_start[std::string(1, char('x' + k))] + 4 * i, 4);
      pcd.xyz[i][k] = v;
    }
  return pcd;
}

/// A binary_compressed PCD written by hand: LZF literal runs only (valid LZF).
void write_compressed_pcd(const fs::path& path, const std::vector<Vec3>& points) {
  std::string raw;
  for (int k = 0; k < 3; ++k)
    for (const Vec3& p : points) {
      const float v = static_cast<float>(p[k]);
      raw.append(reinterpret_cast<const char*>(&v), 4);
    }
  std::string packed;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    packed.push_back(static_cast<char>(n - 1));
    packed.append(raw, i, n);
  }
  std::ostringstream out;
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << points.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points.size() << "\nDATA binary_compressed\n";
  std::string text = out.str();
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(packed.size()), static_cast<std::uint32_t>(raw.size())};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  text += packed;
  write_text(path, text);
}

}  // namespace

// ---------------------------------------------------------------- meshes

TEST_CASE("every mesh format round-trips positions at the written precision and the same faces", "[io]") {
  test::TempDir dir;
  const TriangleSoup soup = irregular_mesh();
  struct Case {
    std::string file;
    bool binary;
    bool float_precision;  // STL stores floats
    std::string format;
  };
  const std::vector<Case> cases = {{"m.obj", true, false, "obj"},          {"m.off", true, false, "off"},
                                   {"m.ply", true, false, "ply-binary"},   {"a.ply", false, false, "ply-ascii"},
                                   {"m.stl", true, true, "stl-binary"},    {"a.stl", false, false, "stl-ascii"}};
  for (const Case& c : cases) {
    SECTION(c.file) {
      WriteOptions options;
      options.binary = c.binary;
      write_mesh(soup, dir / c.file, options);
      const MeshReadResult read = read_mesh(dir / c.file);
      CHECK(read.file.format == c.format);
      CHECK(read.faces.faces_lost() == 0);
      CHECK(read.mesh.n_faces() == soup.triangles.size());
      const TriangleSoup back = to_soup(read.mesh);
      REQUIRE(back.positions.size() == soup.positions.size());
      if (c.format.rfind("stl", 0) != 0) {
        // Vertex order is kept by every format but STL (which stores corners).
        for (std::size_t v = 0; v < soup.positions.size(); ++v) CHECK(back.positions[v] == soup.positions[v]);
        CHECK(back.triangles == soup.triangles);
      }
      CHECK(face_corners(back, false) == face_corners(soup, c.float_precision));
    }
  }
}

TEST_CASE("text mesh formats honour a lower precision", "[io]") {
  test::TempDir dir;
  TriangleSoup soup = test::tetrahedron();
  soup.positions[0] = {1.0 / 3.0, 2.0 / 3.0, 0.1};
  WriteOptions options;
  options.precision = 6;
  write_mesh(soup, dir / "m.obj", options);
  const MeshFileData data = read_mesh_file(dir / "m.obj");
  CHECK(data.soup.positions[0].x() == 0.333333);
  CHECK(data.soup.positions[0].y() == 0.666667);
  CHECK(data.soup.positions[0].z() == 0.1);
}

TEST_CASE("OBJ polygons, slash forms and negative indices", "[io]") {
  test::TempDir dir;
  write_text(dir / "q.obj",
             "# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
             "f 1/1/1 2/1/1 3//1 4\nv 2 0 0\nf -4 -1 -3\n");
  const MeshFileData data = read_mesh_file(dir / "q.obj");
  CHECK(data.polygons_in == 2);
  CHECK(data.polygons_triangulated == 1);
  REQUIRE(data.soup.triangles.size() == 3);
  CHECK(data.soup.triangles[0] == Triangle{0, 1, 2});
  CHECK(data.soup.triangles[1] == Triangle{0, 2, 3});
  CHECK(data.soup.triangles[2] == Triangle{1, 4, 2});
  // The same through the checked reader (a '+' sign makes the fast path hand
  // the file over): negative indices count back from the vertices read so far there too.
  write_text(dir / "plus.obj",
             "v +0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nv 2 0 0\nf -4 -1 -3\n");
  const MeshFileData checked = read_mesh_file(dir / "plus.obj");
  REQUIRE(checked.soup.triangles.size() == 3);
  CHECK(checked.soup.triangles[2] == Triangle{1, 4, 2});
}

TEST_CASE("PLY big-endian float is read, and OFF with comments and colour columns gives its positions and faces",
          "[io]") {
  test::TempDir dir;
  std::string ply = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto put_be = [&ply](const void* value, std::size_t size) {
    const char* bytes = static_cast<const char*>(value);
    for (std::size_t i = size; i-- > 0;) ply.push_back(bytes[i]);
  };
  const float coords[9] = {0, 0, 0, 1.5f, 0, 0, 0, 2.25f, -1};
  for (float c : coords) put_be(&c, 4);
  ply.push_back(3);
  for (std::int32_t i : {0, 1, 2}) put_be(&i, 4);
  write_text(dir / "be.ply", ply);
  const MeshFileData be = read_mesh_file(dir / "be.ply");
  REQUIRE(be.soup.positions.size() == 3);
  CHECK(be.soup.positions[1] == Vec3(1.5, 0, 0));
  CHECK(be.soup.positions[2] == Vec3(0, 2.25, -1));
  CHECK(be.soup.triangles == std::vector<Triangle>{{0, 1, 2}});

  write_text(dir / "c.off", "COFF # coloured\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n# comment\n"
                            "1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3 200 200 200\n");
  const MeshFileData off = read_mesh_file(dir / "c.off");
  REQUIRE(off.soup.positions.size() == 4);
  CHECK(off.soup.positions[1] == Vec3(1, 0, 0));  // the colour columns are skipped, not read as coordinates
  CHECK(off.soup.positions[3] == Vec3(0, 1, 0));
  CHECK(off.vertex_colors.empty());  // the OFF reader keeps no colours (PLY does)
  CHECK(off.soup.triangles.size() == 2);
  CHECK(off.polygons_triangulated == 1);
}

TEST_CASE("a non-manifold face in a file is read and counted as refused", "[io]") {
  test::TempDir dir;
  // Edge 1-2 is shared by three faces: the third cannot be added.
  write_text(dir / "fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  const MeshReadResult read = read_mesh(dir / "fin.obj");
  CHECK(read.faces.faces_in == 3);
  CHECK(read.faces.faces_refused == 1);
  CHECK(read.faces.faces_added == 2);
  REQUIRE(read.faces.refused_examples.size() == 1);
  CHECK(read.faces.refused_examples[0] == 2);
  CHECK(read.mesh.n_vertices() == 5);  // the vertex count is the file's
  CHECK(read.mesh.n_faces() == 2);
}

TEST_CASE("faces wound against their neighbours are turned to agree, not refused", "[io]") {
  // A closed cube whose faces an exporter wrote with either corner order:
  // OpenMesh alone refused the faces that run a shared edge the same way as
  // a neighbour, leaving holes. Each part keeps the order most of its faces had.
  const TriangleSoup cube = test::cube(4);
  for (const double share : {0.3, 0.7}) {
    TriangleSoup scrambled = cube;
    std::mt19937 rng(9);
    std::size_t turned = 0;
    for (Triangle& t : scrambled.triangles)
      if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) < share) std::swap(t[1], t[2]), ++turned;
    INFO("share " << share << ": " << turned << " of " << cube.triangles.size() << " faces turned");
    const bool minority = 2 * turned < cube.triangles.size();
    REQUIRE(minority == (share < 0.5));
    test::TempDir dir;
    write_mesh(scrambled, dir / "mixed.obj");
    // read_mesh_soup (gmnf denoise), read_mesh (gmnf info, readers.mesh) and
    // read_oriented_mesh_file (gmnf evaluate, compare, noise, render) agree.
    for (int reader = 0; reader < 3; ++reader) {
      INFO("reader " << reader);
      TriangleSoup read;
      FaceInsertionReport faces;
      if (reader == 0) {
        const MeshSoupReadResult r = read_mesh_soup(dir / "mixed.obj");
        read = r.soup, faces = r.faces;
      } else if (reader == 1) {
        const MeshReadResult r = read_mesh(dir / "mixed.obj");
        read = to_soup(r.mesh), faces = r.faces;
      } else {
        const MeshFileData r = read_oriented_mesh_file(dir / "mixed.obj");
        read = r.soup, faces.faces_reoriented = r.faces_reoriented;
      }
      CHECK(faces.faces_refused == 0);
      CHECK(faces.faces_reoriented == (minority ? turned : cube.triangles.size() - turned));
      REQUIRE(read.triangles.size() == cube.triangles.size());
      // The cube's own orders, or all of them reversed when most faces were turned.
      for (std::size_t f = 0; f < cube.triangles.size(); ++f) {
        Triangle expected = cube.triangles[f];
        if (!minority) std::swap(expected[1], expected[2]);
        const Triangle& t = read.triangles[f];
        const bool same_cycle = (t[0] == expected[0] && t[1] == expected[1] && t[2] == expected[2]) ||
                                (t[0] == expected[1] && t[1] == expected[2] && t[2] == expected[0]) ||
                                (t[0] == expected[2] && t[1] == expected[0] && t[2] == expected[1]);
        CHECK(same_cycle);
      }
    }
  }
}

TEST_CASE("binary STL welds identical corners into shared vertices", "[io]") {
  test::TempDir dir;
  write_mesh(test::grid(3), dir / "g.stl");
  const MeshFileData data = read_mesh_file(dir / "g.stl");
  CHECK(data.soup.positions.size() == 16);
  CHECK(data.soup.triangles.size() == 18);
  CHECK(data.vertices_welded == 18 * 3 - 16);
}

TEST_CASE("STL welding numbers vertices in order of first use, -0 as +0, ascii and binary alike", "[io]") {
  test::TempDir dir;
  // Two triangles sharing the edge (1,0,0)-(0,1,0); the second names the
  // origin as (-0, 0, -0), which is the same corner.
  write_text(dir / "z.stl",
             "solid z\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 0\nendloop\nendfacet\n"
             "facet normal 0 0 1\nouter loop\nvertex 0 1 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n"
             "facet normal 0 0 1\nouter loop\nvertex -0 0 -0\nvertex 0 -1 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid z\n");
  const MeshFileData ascii = read_mesh_file(dir / "z.stl");
  REQUIRE(ascii.soup.positions.size() == 5);
  CHECK(ascii.soup.positions[0] == Vec3(1, 0, 0));
  CHECK(ascii.soup.positions[1] == Vec3(0, 1, 0));
  CHECK(ascii.soup.positions[2] == Vec3(0, 0, 0));
  CHECK(ascii.soup.positions[3] == Vec3(1, 1, 0));
  CHECK(ascii.soup.positions[4] == Vec3(0, -1, 0));
  CHECK(ascii.soup.triangles == std::vector<Triangle>{{0, 1, 2}, {1, 0, 3}, {2, 4, 0}});
  CHECK(ascii.vertices_welded == 4);
  // The same three faces as binary STL (float32 corners, -0.0f with its sign bit).
  {
    std::string bytes(80, ' ');
    auto put = [&bytes](auto value) { bytes.append(reinterpret_cast<const char*>(&value), sizeof value); };
    put(std::uint32_t{3});
    const float corners[3][9] = {{1, 0, 0, 0, 1, 0, 0, 0, 0}, {0, 1, 0, 1, 0, 0, 1, 1, 0}, {-0.0f, 0, -0.0f, 0, -1, 0, 1, 0, 0}};
    for (const auto& face : corners) {
      for (int k = 0; k < 3; ++k) put(0.0f);
      for (float c : face) put(c);
      put(std::uint16_t{0});
    }
    write_text(dir / "zb.stl", bytes);
  }
  const MeshFileData binary = read_mesh_file(dir / "zb.stl");
  CHECK(binary.format == "stl-binary");
  CHECK(binary.soup.positions == ascii.soup.positions);
  CHECK(binary.soup.triangles == ascii.soup.triangles);
  CHECK(binary.vertices_welded == 4);

  // A mesh large enough to grow the ascii table several times: both forms
  // weld to the writer's vertices, in the writer's order of first use.
  const TriangleSoup grid = test::grid(30);
  for (bool binary : {true, false}) {
    WriteOptions options;
    options.binary = binary;
    const fs::path path = dir / (binary ? "b.stl" : "a.stl");
    write_mesh(grid, path, options);
    const MeshFileData data = read_mesh_file(path);
    INFO((binary ? "binary" : "ascii"));
    REQUIRE(data.soup.triangles.size() == grid.triangles.size());
    CHECK(data.soup.positions.size() == grid.positions.size());
    std::vector<int> first_use;  // the grid's vertices in order of first use
    std::vector<bool> seen(grid.positions.size(), false);
    for (const Triangle& t : grid.triangles)
      for (int v : t)
        if (!seen[static_cast<std::size_t>(v)]) {
          seen[static_cast<std::size_t>(v)] = true;
          first_use.push_back(v);
        }
    REQUIRE(first_use.size() == data.soup.positions.size());
    for (std::size_t i = 0; i < first_use.size(); ++i)
      CHECK((data.soup.positions[i] - grid.positions[static_cast<std::size_t>(first_use[i])]).norm() < 1e-6);
    std::vector<int> welded_index(grid.positions.size(), -1);
    for (std::size_t i = 0; i < first_use.size(); ++i) welded_index[static_cast<std::size_t>(first_use[i])] = static_cast<int>(i);
    for (std::size_t f = 0; f < grid.triangles.size(); ++f)
      for (std::size_t k = 0; k < 3; ++k)
        CHECK(data.soup.triangles[f][k] == welded_index[static_cast<std::size_t>(grid.triangles[f][k])]);
  }
}

// ---------------------------------------------------------------- clouds

TEST_CASE("every cloud format round-trips positions at the written precision", "[io]") {
  test::TempDir dir;
  PointCloud cloud;
  std::mt19937 random(11);
  std::normal_distribution<double> normal(0.0, 3.0);
  for (int i = 0; i < 50; ++i) {
    cloud.points.emplace_back(normal(random), normal(random) * 1e-3, normal(random) * 1e4);
    cloud.normals.push_back(Vec3(normal(random), normal(random), normal(random)).normalized());
  }
  cloud.width = 50;
  PointCloud bare = cloud;
  bare.normals.clear();

  struct Case {
    std::string file;
    bool binary;
    bool float_precision;
    bool with_normals;
  };
  for (const Case& c : {Case{"c.pcd", true, true, true}, Case{"a.pcd", false, true, true},
                        Case{"c.ply", true, false, true}, Case{"a.ply", false, false, false},
                        Case{"n.xyz", false, false, true}, Case{"p.xyz", false, false, false}}) {
    SECTION(c.file) {
      WriteOptions options;
      options.binary = c.binary;
      const PointCloud& written = c.with_normals ? cloud : bare;
      write_cloud(written, dir / c.file, options);
      CHECK(is_cloud_file(dir / c.file));
      const PointCloud back = read_cloud(dir / c.file);
      REQUIRE(back.size() == written.size());
      CHECK(back.has_normals() == c.with_normals);
      for (std::size_t i = 0; i < back.size(); ++i) {
        const Vec3 expected = c.float_precision ? as_float(written.points[i]) : written.points[i];
        CHECK(back.points[i] == expected);
        if (c.with_normals) {
          const Vec3 n = c.float_precision ? as_float(written.normals[i]) : written.normals[i];
          CHECK(back.normals[i] == n);
        }
      }
    }
  }
}

TEST_CASE("organized clouds keep their grid and non-finite points through PCD", "[io]") {
  test::TempDir dir;
  PointCloud cloud;
  cloud.width = 4;
  cloud.height = 3;
  for (int i = 0; i < 12; ++i) cloud.points.emplace_back(i, 2 * i, 0.5);
  cloud.points[5] = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  write_cloud(cloud, dir / "o.pcd");
  const PointCloud back = read_cloud(dir / "o.pcd");
  CHECK(back.width == 4);
  CHECK(back.height == 3);
  CHECK(back.organized());
  CHECK(count_non_finite(back.points) == 1);
  CHECK(std::isnan(back.points[5].x()));
  CHECK(back.points[11] == Vec3(11, 22, 0.5));
}

TEST_CASE("binary PCD data whose first byte is '#' is data and not a comment", "[io]") {
  // PCL skips comment lines after DATA but its data start right after the
  // DATA line either way; only a header keyword there is refused.
  test::TempDir dir;
  PointCloud cloud;
  const std::uint32_t bits = 0x3f800023u;  // little-endian, its first byte is '#' (0x23)
  float x = 0.0f;
  std::memcpy(&x, &bits, sizeof x);
  for (int i = 0; i < 5; ++i) cloud.points.emplace_back(i == 0 ? x : i, 2.0 * i, -1.0);
  write_cloud(cloud, dir / "hash.pcd");
  std::ifstream in(dir / "hash.pcd", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t data = text.find("DATA binary\n");
  REQUIRE(data != std::string::npos);
  REQUIRE(text[data + 12] == '#');
  const PointCloud back = read_cloud(dir / "hash.pcd");
  REQUIRE(back.points.size() == 5);
  CHECK(back.points[0] == Vec3(static_cast<double>(x), 0.0, -1.0));
  CHECK(back.points[4] == Vec3(4, 8, -1));
}

TEST_CASE("a PLY file with faces is not a cloud, a vertex-only one is", "[io]") {
  test::TempDir dir;
  write_mesh(test::tetrahedron(), dir / "mesh.ply");
  CHECK_FALSE(is_cloud_file(dir / "mesh.ply"));
  PointCloud cloud;
  cloud.points = test::tetrahedron().positions;
  write_cloud(cloud, dir / "cloud.ply");
  CHECK(is_cloud_file(dir / "cloud.ply"));
  CHECK_THROWS_AS(read_mesh(dir / "cloud.ply"), Error);
}

TEST_CASE("PCD binary_compressed written by hand (LZF literal runs) is read", "[io]") {
  test::TempDir dir;
  std::vector<Vec3> points;
  for (int i = 0; i < 37; ++i) points.emplace_back(0.25 * i, -1.0 * i, 1000.0 + i);
  write_compressed_pcd(dir / "lzf.pcd", points);
  const ReferencePcd reference = parse_compressed_pcd(dir / "lzf.pcd");  // checks the test's own writer
  REQUIRE(reference.xyz == points);
  const PointCloud cloud = read_cloud(dir / "lzf.pcd");
  CHECK(cloud.points == points);
  CHECK_FALSE(cloud.organized());
}

TEST_CASE("PCD binary_compressed scans match a reference LZF parser", "[io][shared]") {
  GMNF_REQUIRE_SHARED_DATA();
  for (const char* name : {"milk.pcd", "table_scene_mug_stereo_textured.pcd"}) {
    const fs::path path = test::shared_data() / "scans" / name;
    const ReferencePcd reference = parse_compressed_pcd(path);
    const PointCloud cloud = read_cloud(path);
    REQUIRE(cloud.size() == reference.points);
    CHECK(std::size_t(cloud.width) * cloud.height == reference.points);
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Vec3& a = cloud.points[i];
      const Vec3& b = reference.xyz[i];
      const bool same = a.allFinite() == b.allFinite() && (!a.allFinite() || a == b);
      if (!same) ++mismatches;
    }
    CHECK(mismatches == 0);
  }
  CHECK(read_cloud(test::shared_data() / "scans" / "milk.pcd").size() == 13704);
}

// ---------------------------------------------------------------- atomic writes

TEST_CASE("an input file is never overwritten", "[io]") {
  test::TempDir dir;
  write_mesh(test::tetrahedron(), dir / "in.obj");
  const std::string before = read_bytes(dir / "in.obj");
  read_mesh(dir / "in.obj");  // registers the input
  CHECK(is_registered_input(dir / "in.obj"));
  CHECK(is_registered_input(dir.path() / "." / "in.obj"));  // the same file by another spelling
  CHECK_THROWS_WITH(write_mesh(test::grid(2), dir / "in.obj"), Catch::Contains("input file"));
  CHECK(read_bytes(dir / "in.obj") == before);

  PointCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 1, 1}};
  write_cloud(cloud, dir / "in.xyz");
  read_cloud(dir / "in.xyz");
  CHECK_THROWS_WITH(write_cloud(cloud, dir / "in.xyz"), Catch::Contains("input file"));
  CHECK(folder_entries(dir.path()) == std::vector<std::string>{"in.obj", "in.xyz"});
}

TEST_CASE("overwrite=false refuses an existing file", "[io]") {
  test::TempDir dir;
  write_mesh(test::tetrahedron(), dir / "out.ply");
  const std::string before = read_bytes(dir / "out.ply");
  WriteOptions options;
  options.overwrite = false;
  CHECK_THROWS_WITH(write_mesh(test::grid(2), dir / "out.ply", options), Catch::Contains("exists"));
  CHECK(read_bytes(dir / "out.ply") == before);
  write_mesh(test::grid(2), dir / "new.ply", options);  // a new file is fine
  CHECK(fs::exists(dir / "new.ply"));
  options.overwrite = true;
  write_mesh(test::grid(2), dir / "out.ply", options);
  CHECK(read_bytes(dir / "out.ply") != before);
}

TEST_CASE("a failed write leaves no temporary file and the old target intact", "[io]") {
  test::TempDir dir;
  write_mesh(test::tetrahedron(), dir / "t.ply");
  const std::string before = read_bytes(dir / "t.ply");

  SECTION("non-finite data is refused before anything is written") {
    TriangleSoup bad = test::grid(2);
    bad.positions[4].y() = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(write_mesh(bad, dir / "t.ply"), Catch::Contains("vertex 4") && Catch::Contains("non-finite"));
  }
  SECTION("an exception in the middle of writing") {
    try {
      AtomicFile file(dir / "t.ply", WriteOptions{});
      file.stream() << "partial";
      CHECK(fs::exists(file.temp_path()));
      throw std::runtime_error("simulated failure");
    } catch (const std::runtime_error&) {
    }
  }
  SECTION("the rename fails") {
    fs::path temp;
    {
      AtomicFile file(dir / "late", WriteOptions{});
      temp = file.temp_path();
      file.stream() << "data";
      fs::create_directories(dir / "late" / "blocker");  // a non-empty folder appears at the target
      CHECK_THROWS_AS(file.commit(), Error);
    }
    CHECK_FALSE(fs::exists(temp));
    CHECK(fs::is_directory(dir / "late" / "blocker"));
    fs::remove_all(dir / "late");
  }
  SECTION("the folder does not exist") {
    CHECK_THROWS_WITH(write_mesh(test::grid(1), dir / "no" / "such.ply"), Catch::Contains("folder does not exist"));
  }
  CHECK(read_bytes(dir / "t.ply") == before);
  CHECK(folder_entries(dir.path()) == std::vector<std::string>{"t.ply"});
}

TEST_CASE("the reader errors name the file, the element and the reason", "[io]") {
  test::TempDir dir;
  write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 zero\n");
  try {
    read_mesh(dir / "bad.obj");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.file() == (dir / "bad.obj").string());
    CHECK(e.element() == "line 3");
    CHECK_THAT(e.reason(), Catch::Contains("zero"));
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
  }
  CHECK_THROWS_WITH(read_mesh(dir / "missing.obj"), Catch::Contains("missing.obj") && Catch::Contains("no such file"));
  CHECK_THROWS_WITH(read_mesh(dir / "x.abc"), Catch::Contains("unknown mesh format"));
}

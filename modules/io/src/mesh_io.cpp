#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/mesh_soup_io.hpp"

#include <algorithm>
#include <charconv>
#include <string_view>
#include <type_traits>

#include <Eigen/Geometry>  // cross()
#include <cctype>
#include <cstdio>
#include <cstring>

#include "detail/text.hpp"
#include "gmnf/core/clean_soup.hpp"
#include "gmnf/core/orientation_repair.hpp"

namespace fs = std::filesystem;

namespace gmnf {

std::string extension_of(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

MeshFileData read_mesh_file(const fs::path& path) {
  const std::string ext = extension_of(path);
  if (ext == "obj") return detail::read_obj(path);
  if (ext == "off") return detail::read_off(path);
  if (ext == "stl") return detail::read_stl(path);
  if (ext == "ply") {
    detail::PlyData ply = detail::read_ply(path);
    if (!ply.has_face_element)
      throw Error("PLY file has no face element (a point cloud? read it as a cloud)", path.string());
    detail::check_finite_vertices(ply.mesh, path.string());
    return std::move(ply.mesh);
  }
  throw Error("unknown mesh format '." + ext + "' (expected .obj, .ply, .off or .stl)", path.string());
}

MeshFileData read_oriented_mesh_file(const fs::path& path) {
  MeshFileData file = read_mesh_file(path);
  file.faces_reoriented = make_orderings_consistent(file.soup);
  return file;
}

MeshReadResult read_mesh(const fs::path& path) {
  MeshReadResult result;
  result.file = read_oriented_mesh_file(path);
  try {
    make_mesh_into(result.file.soup, result.mesh, &result.faces);  // `result.mesh = make_mesh(...)` would copy it
    result.faces.faces_reoriented = result.file.faces_reoriented;
  } catch (const Error& e) {
    throw Error(e.reason(), path.string(), e.element());
  }
  register_input(path);
  return result;
}

MeshSoupReadResult read_mesh_soup(const fs::path& path) {
  MeshSoupReadResult result;
  MeshFileData file = read_mesh_file(path);
  result.format = std::move(file.format);
  try {
    result.soup = make_clean_soup(std::move(file.soup), &result.faces);
  } catch (const Error& e) {
    throw Error(e.reason(), path.string(), e.element());
  }
  register_input(path);
  return result;
}

namespace {

void require_writable_data(const TriangleSoup& soup, const fs::path& path) {
  for (std::size_t v = 0; v < soup.positions.size(); ++v)
    if (!soup.positions[v].allFinite())
      throw Error("refusing to write a non-finite coordinate", path.string(), "vertex " + std::to_string(v));
  const int n = static_cast<int>(soup.positions.size());
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || i >= n) throw Error("vertex index out of range", path.string(), "face " + std::to_string(f));
}

// Bytes collected in a buffer and written to the stream in large blocks (one
// ostream call per value cost more than formatting the value).
class BlockWriter {
 public:
  explicit BlockWriter(std::ostream& out) : out_(out) { buffer_.reserve(kBlock + 256); }
  ~BlockWriter() { flush(); }
  BlockWriter(const BlockWriter&) = delete;
  BlockWriter& operator=(const BlockWriter&) = delete;

  template <typename T>
  void put(T value) {  // the bytes of `value` (little-endian machines: binary PLY and STL)
    const auto* bytes = reinterpret_cast<const char*>(&value);
    buffer_.append(bytes, sizeof value);
    maybe_flush();
  }
  BlockWriter& operator<<(std::string_view text) {
    buffer_.append(text);
    maybe_flush();
    return *this;
  }
  BlockWriter& operator<<(char c) {
    buffer_.push_back(c);
    maybe_flush();
    return *this;
  }
  template <typename Integer, typename = std::enable_if_t<std::is_integral_v<Integer>>>
  BlockWriter& operator<<(Integer value) {
    char text[24];
    const auto result = std::to_chars(text, text + sizeof text, value);
    return *this << std::string_view(text, static_cast<std::size_t>(result.ptr - text));
  }
  /// `value` as printf's "%.*g" with `precision` (to_chars promises the same text).
  void number(double value, int precision) {
    char text[64];
    const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::general, precision);
    if (result.ec != std::errc()) {  // cannot happen for precision <= 40; printf as before
      const int n = std::snprintf(text, sizeof text, "%.*g", precision, value);
      *this << std::string_view(text, static_cast<std::size_t>(std::max(n, 0)));
      return;
    }
    *this << std::string_view(text, static_cast<std::size_t>(result.ptr - text));
  }
  void numbers(const Vec3& p, int precision) {
    number(p.x(), precision);
    *this << ' ';
    number(p.y(), precision);
    *this << ' ';
    number(p.z(), precision);
  }
  void flush() {
    if (!buffer_.empty()) out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  static constexpr std::size_t kBlock = 1 << 20;
  void maybe_flush() {
    if (buffer_.size() >= kBlock) flush();
  }
  std::ostream& out_;
  std::string buffer_;
};

void write_ply(const TriangleSoup& soup, std::ostream& stream, const WriteOptions& options,
               const MeshAttributes& attributes) {
  BlockWriter out(stream);
  const bool colors = attributes.vertex_colors && attributes.vertex_colors->size() == soup.positions.size();
  out << "ply\nformat " << (options.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment written by gmnf\n"
      << "element vertex " << soup.positions.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << soup.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  if (options.binary) {
    for (std::size_t v = 0; v < soup.positions.size(); ++v) {
      const Vec3& p = soup.positions[v];
      out.put(p.x());
      out.put(p.y());
      out.put(p.z());
      if (colors)
        for (std::uint8_t c : (*attributes.vertex_colors)[v]) out.put(c);
    }
    for (const Triangle& t : soup.triangles) {
      out.put(static_cast<std::uint8_t>(3));
      for (int i : t) out.put(static_cast<std::int32_t>(i));
    }
  } else {
    for (std::size_t v = 0; v < soup.positions.size(); ++v) {
      out.numbers(soup.positions[v], options.precision);
      if (colors)
        for (std::uint8_t c : (*attributes.vertex_colors)[v]) out << ' ' << static_cast<int>(c);
      out << '\n';
    }
    for (const Triangle& t : soup.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  }
}

void write_obj(const TriangleSoup& soup, std::ostream& stream, const WriteOptions& options) {
  BlockWriter out(stream);
  out << "# written by gmnf\n";
  for (const Vec3& p : soup.positions) {
    out << "v ";
    out.numbers(p, options.precision);
    out << '\n';
  }
  for (const Triangle& t : soup.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

void write_off(const TriangleSoup& soup, std::ostream& stream, const WriteOptions& options) {
  BlockWriter out(stream);
  out << "OFF\n" << soup.positions.size() << ' ' << soup.triangles.size() << " 0\n";
  for (const Vec3& p : soup.positions) {
    out.numbers(p, options.precision);
    out << '\n';
  }
  for (const Triangle& t : soup.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

// Binary STL: 50-byte records (normal, three corners as float32, a zero
// attribute word) packed into a block of records and written a block at a time.
void write_stl_binary(const TriangleSoup& soup, std::ostream& stream) {
  char header[84] = {};
  std::snprintf(header, 80, "binary STL written by gmnf");
  const auto count = static_cast<std::uint32_t>(soup.triangles.size());
  std::memcpy(header + 80, &count, 4);
  stream.write(header, sizeof header);
  constexpr std::size_t kRecord = 50, kBlockRecords = 1 << 14;
  std::vector<char> block(kRecord * std::min<std::size_t>(kBlockRecords, soup.triangles.size()));
  for (std::size_t first = 0; first < soup.triangles.size(); first += kBlockRecords) {
    const std::size_t last = std::min(soup.triangles.size(), first + kBlockRecords);
    char* record = block.data();
    for (std::size_t f = first; f < last; ++f, record += kRecord) {
      const Triangle& t = soup.triangles[f];
      const Vec3& a = soup.positions[static_cast<std::size_t>(t[0])];
      const Vec3& b = soup.positions[static_cast<std::size_t>(t[1])];
      const Vec3& c = soup.positions[static_cast<std::size_t>(t[2])];
      Vec3 n = (b - a).cross(c - a);
      const double length = n.norm();
      if (length > 0) n /= length;
      const float values[12] = {float(n.x()), float(n.y()), float(n.z()), float(a.x()), float(a.y()), float(a.z()),
                                float(b.x()), float(b.y()), float(b.z()), float(c.x()), float(c.y()), float(c.z())};
      std::memcpy(record, values, sizeof values);
      record[48] = record[49] = 0;
    }
    stream.write(block.data(), static_cast<std::streamsize>(kRecord * (last - first)));
  }
}

void write_stl(const TriangleSoup& soup, std::ostream& stream, const WriteOptions& options) {
  if (options.binary) {
    write_stl_binary(soup, stream);
    return;
  }
  BlockWriter out(stream);
  out << "solid gmnf\n";
  for (const Triangle& t : soup.triangles) {
    const Vec3& a = soup.positions[t[0]];
    const Vec3& b = soup.positions[t[1]];
    const Vec3& c = soup.positions[t[2]];
    Vec3 n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    out << "facet normal ";
    out.numbers(n, 9);
    out << "\n outer loop\n";
    for (const Vec3* p : {&a, &b, &c}) {
      out << "  vertex ";
      out.numbers(*p, options.precision);
      out << '\n';
    }
    out << " endloop\nendfacet\n";
  }
  out << "endsolid gmnf\n";
}

}  // namespace

void write_mesh(const TriangleSoup& soup, const fs::path& path, const WriteOptions& options,
                const MeshAttributes& attributes) {
  const std::string ext = extension_of(path);
  if (ext != "ply" && ext != "obj" && ext != "off" && ext != "stl")
    throw Error("unknown mesh format '." + ext + "' (expected .ply, .obj, .off or .stl)", path.string());
  require_writable_data(soup, path);
  AtomicFile file(path, options);
  std::ostream& out = file.stream();
  if (ext == "ply") write_ply(soup, out, options, attributes);
  else if (ext == "obj") write_obj(soup, out, options);
  else if (ext == "off") write_off(soup, out, options);
  else write_stl(soup, out, options);
  file.commit();
}

void write_mesh(const Mesh& mesh, const fs::path& path, const WriteOptions& options, const MeshAttributes& attributes) {
  write_mesh(to_soup(mesh), path, options, attributes);
}

}  // namespace gmnf

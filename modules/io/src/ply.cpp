// PLY (Turk 1994): ascii, binary_little_endian and binary_big_endian. Reads
// the vertex element (x y z, optional nx ny nz and red green blue) and the face
// element (vertex_indices or vertex_index); other elements are skipped.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "detail/text.hpp"

namespace gmnf::detail {
namespace {

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parse_scalar(std::string_view s, Scalar& out) {
  if (s == "char" || s == "int8") out = Scalar::Int8;
  else if (s == "uchar" || s == "uint8") out = Scalar::UInt8;
  else if (s == "short" || s == "int16") out = Scalar::Int16;
  else if (s == "ushort" || s == "uint16") out = Scalar::UInt16;
  else if (s == "int" || s == "int32") out = Scalar::Int32;
  else if (s == "uint" || s == "uint32") out = Scalar::UInt32;
  else if (s == "float" || s == "float32") out = Scalar::Float32;
  else if (s == "double" || s == "float64") out = Scalar::Float64;
  else return false;
  return true;
}

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::Int8: case Scalar::UInt8: return 1;
    case Scalar::Int16: case Scalar::UInt16: return 2;
    case Scalar::Int32: case Scalar::UInt32: case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
  }
  return 1;
}

struct Property {
  std::string name;
  bool is_list = false;
  Scalar count_type = Scalar::UInt8;
  Scalar value_type = Scalar::Float32;
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

enum class Encoding { Ascii, BinaryLittle, BinaryBig };

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
  std::size_t lines = 0;
};

Header parse_header(std::string_view bytes, const std::string& name) {
  Header header;
  if (bytes.compare(0, 3, "ply") != 0) throw Error("not a PLY file (no 'ply' magic)", name, "line 1");
  LineCursor cursor(bytes);
  std::string_view line;
  std::vector<std::string_view> tokens;
  bool have_format = false;
  while (true) {
    if (!cursor.next(line)) throw Error("header has no end_header", name, "header");
    split_blanks(line, tokens);
    const std::string element = line_element(cursor.line_number());
    if (cursor.line_number() == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") throw Error("not a PLY file (no 'ply' magic)", name, element);
      continue;
    }
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    if (tokens[0] == "end_header") break;
    if (tokens[0] == "format") {
      if (tokens.size() < 2) throw Error("format line without an encoding", name, element);
      if (tokens[1] == "ascii") header.encoding = Encoding::Ascii;
      else if (tokens[1] == "binary_little_endian") header.encoding = Encoding::BinaryLittle;
      else if (tokens[1] == "binary_big_endian") header.encoding = Encoding::BinaryBig;
      else throw Error("unknown PLY format '" + printable(tokens[1]) + "'", name, element);
      have_format = true;
    } else if (tokens[0] == "element") {
      if (tokens.size() != 3) throw Error("expected 'element NAME COUNT'", name, element);
      Element e;
      e.name = printable(tokens[1], 64);
      e.count = parse_integer(tokens[2], name, element);
      if (e.count < 0 || e.count > std::numeric_limits<int>::max())
        throw Error("element count " + printable(tokens[2]) + " out of range", name, element);
      header.elements.push_back(e);
    } else if (tokens[0] == "property") {
      if (header.elements.empty()) throw Error("property before any element", name, element);
      Property p;
      if (tokens.size() == 5 && tokens[1] == "list") {
        p.is_list = true;
        if (!parse_scalar(tokens[2], p.count_type) || !parse_scalar(tokens[3], p.value_type))
          throw Error("unknown list property type", name, element);
        if (p.count_type == Scalar::Float32 || p.count_type == Scalar::Float64)
          throw Error("list count type must be an integer type", name, element);
        p.name = printable(tokens[4], 64);
      } else if (tokens.size() == 3) {
        if (!parse_scalar(tokens[1], p.value_type))
          throw Error("unknown property type '" + printable(tokens[1]) + "'", name, element);
        p.name = printable(tokens[2], 64);
      } else {
        throw Error("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'", name, element);
      }
      header.elements.back().properties.push_back(p);
    } else {
      throw Error("unknown header keyword '" + printable(tokens[0]) + "'", name, element);
    }
  }
  if (!have_format) throw Error("header has no format line", name, "header");
  header.data_offset = cursor.offset();
  header.lines = cursor.line_number();
  return header;
}

// One binary scalar at p (host byte order) as a double.
double scalar_at(const char* p, Scalar type) {
  switch (type) {
    case Scalar::Int8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case Scalar::UInt8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case Scalar::Int16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case Scalar::UInt16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case Scalar::Int32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case Scalar::UInt32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case Scalar::Float32: { float v; std::memcpy(&v, p, 4); return v; }
    case Scalar::Float64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  return 0.0;
}

// Sequential reader of the data section, ascii or binary, naming the element on failure.
class DataReader {
 public:
  DataReader(std::string_view bytes, const Header& header, const std::string& name)
      : bytes_(bytes), pos_(header.data_offset), encoding_(header.encoding), name_(name), line_(header.lines) {}

  void set_element(const std::string& element, long long index) {
    element_ = &element;
    index_ = index;
    if (encoding_ == Encoding::Ascii) next_ascii_line();
  }
  void end_element() {
    if (encoding_ == Encoding::Ascii && token_ < tokens_.size())
      fail("more values than the header declares");
  }

  double read(Scalar type) {
    if (encoding_ == Encoding::Ascii) {
      if (token_ >= tokens_.size()) fail("fewer values than the header declares");
      return parse_double(tokens_[token_++], name_, [this] { return where(); });
    }
    const std::size_t size = scalar_size(type);
    if (pos_ + size > bytes_.size()) fail("file ends early (truncated)");
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    if (encoding_ == Encoding::BinaryBig)
      for (std::size_t i = 0; i < size / 2; ++i) std::swap(raw[i], raw[size - 1 - i]);
    return scalar_at(reinterpret_cast<const char*>(raw), type);
  }

  std::size_t remaining() const { return bytes_.size() - pos_; }

  [[noreturn]] void fail(const std::string& reason) const { throw Error(reason, name_, where()); }

 private:
  std::string where() const {
    std::string s = *element_ + " " + std::to_string(index_);
    if (encoding_ == Encoding::Ascii) s += " (line " + std::to_string(line_) + ")";
    return s;
  }
  void next_ascii_line() {
    std::string_view line;
    do {
      if (pos_ >= bytes_.size()) fail("file ends early (truncated)");
      const std::size_t end = bytes_.find('\n', pos_);
      const std::size_t stop = end == std::string::npos ? bytes_.size() : end;
      line = bytes_.substr(pos_, stop - pos_);
      pos_ = end == std::string::npos ? bytes_.size() : end + 1;
      ++line_;
      split_blanks(line, tokens_);
    } while (tokens_.empty());
    token_ = 0;
  }

  std::string_view bytes_;
  std::size_t pos_;
  Encoding encoding_;
  const std::string& name_;
  const std::string* element_ = nullptr;
  long long index_ = 0;
  std::size_t line_;
  std::vector<std::string_view> tokens_;
  std::size_t token_ = 0;
};

std::size_t minimum_record_size(const Element& e, Encoding encoding) {
  // An ascii value takes at least one character and one separator.
  if (encoding == Encoding::Ascii) return 2 * e.properties.size();
  std::size_t size = 0;
  for (const Property& p : e.properties) size += p.is_list ? scalar_size(p.count_type) : scalar_size(p.value_type);
  return size;
}

std::string format_value(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

int find_property(const Element& e, std::initializer_list<const char*> names) {
  for (std::size_t i = 0; i < e.properties.size(); ++i)
    for (const char* n : names)
      if (e.properties[i].name == n) return static_cast<int>(i);
  return -1;
}

// The layout both fast paths read: a vertex element of scalar properties,
// then a face element whose only property is the vertex index list.
struct VertexColumns {
  int x, y, z, nx, ny, nz, red, green, blue;  ///< property indices; -1 for an absent optional one
};

bool is_vertex_face_layout(const Header& header, Encoding encoding, VertexColumns& columns) {
  if (header.encoding != encoding || header.elements.size() != 2) return false;
  const Element& ve = header.elements[0];
  const Element& fe = header.elements[1];
  if (ve.name != "vertex" || fe.name != "face" || fe.properties.size() != 1) return false;
  const Property& list = fe.properties[0];
  if (!list.is_list || (list.name != "vertex_indices" && list.name != "vertex_index")) return false;
  for (const Property& p : ve.properties)
    if (p.is_list) return false;
  columns = {find_property(ve, {"x"}),           find_property(ve, {"y"}),
             find_property(ve, {"z"}),           find_property(ve, {"nx", "normal_x"}),
             find_property(ve, {"ny", "normal_y"}), find_property(ve, {"nz", "normal_z"}),
             find_property(ve, {"red", "r"}),    find_property(ve, {"green", "g"}),
             find_property(ve, {"blue", "b"})};
  return columns.x >= 0 && columns.y >= 0 && columns.z >= 0;
}

// The fast path of read_ply for the usual binary little-endian layout: a
// vertex element of scalar properties, then a face element whose only
// property is the vertex index list. Reads records at fixed offsets instead
// of value by value. Returns false, having decided nothing, at the first
// thing it does not handle exactly as the checked reader would (another
// layout, a bad length or index, a truncated file); read_ply then reads the
// file with the checked reader, whose errors name the element.
bool read_ply_binary_fast(std::string_view bytes, const Header& header, PlyData& result) {
  VertexColumns columns;
  if (!is_vertex_face_layout(header, Encoding::BinaryLittle, columns)) return false;
  const Element& ve = header.elements[0];
  const Element& fe = header.elements[1];
  const Property& list = fe.properties[0];
  if (list.value_type != Scalar::Int32 && list.value_type != Scalar::UInt32) return false;
  std::vector<std::size_t> offset(ve.properties.size());
  std::size_t record = 0;
  for (std::size_t k = 0; k < ve.properties.size(); ++k) {
    offset[k] = record;
    record += scalar_size(ve.properties[k].value_type);
  }
  const auto [ix, iy, iz, inx, iny, inz, ir, ig, ib] = columns;
  const std::size_t vertices = static_cast<std::size_t>(ve.count);
  std::size_t pos = header.data_offset;
  if (record == 0 || (bytes.size() - pos) / record < vertices) return false;
  MeshFileData& data = result.mesh;
  for (const Property& p : ve.properties) result.vertex_properties.push_back(p.name);
  data.soup.positions.resize(vertices);
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  const bool colors = ir >= 0 && ig >= 0 && ib >= 0;
  if (normals) data.vertex_normals.resize(vertices);
  if (colors) data.vertex_colors.resize(vertices);
  auto value = [&](const char* at, int k) {
    return scalar_at(at + offset[static_cast<std::size_t>(k)], ve.properties[static_cast<std::size_t>(k)].value_type);
  };
  const bool xyz_doubles = ve.properties[static_cast<std::size_t>(ix)].value_type == Scalar::Float64 &&
                           ve.properties[static_cast<std::size_t>(iy)].value_type == Scalar::Float64 &&
                           ve.properties[static_cast<std::size_t>(iz)].value_type == Scalar::Float64 &&
                           offset[static_cast<std::size_t>(iy)] == offset[static_cast<std::size_t>(ix)] + 8 &&
                           offset[static_cast<std::size_t>(iz)] == offset[static_cast<std::size_t>(ix)] + 16;
  const char* base = bytes.data() + pos;
  for (std::size_t i = 0; i < vertices; ++i) {
    const char* at = base + i * record;
    if (xyz_doubles) {
      std::memcpy(data.soup.positions[i].data(), at + offset[static_cast<std::size_t>(ix)], 24);
    } else {
      data.soup.positions[i] = Vec3(value(at, ix), value(at, iy), value(at, iz));
    }
    if (normals) data.vertex_normals[i] = Vec3(value(at, inx), value(at, iny), value(at, inz));
    if (colors) {
      auto channel = [&](int k) {
        const Scalar t = ve.properties[static_cast<std::size_t>(k)].value_type;
        double c = value(at, k);
        if (t == Scalar::Float32 || t == Scalar::Float64) c *= 255.0;
        return static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, c)));
      };
      data.vertex_colors[i] = {channel(ir), channel(ig), channel(ib)};
    }
  }
  pos += vertices * record;

  result.has_face_element = true;
  const std::size_t faces = static_cast<std::size_t>(fe.count);
  data.soup.triangles.reserve(faces);
  const std::size_t count_size = scalar_size(list.count_type);
  const double vertex_count = static_cast<double>(vertices);
  std::vector<int> corners;
  for (std::size_t f = 0; f < faces; ++f) {
    if (bytes.size() - pos < count_size) return false;
    const double n = scalar_at(bytes.data() + pos, list.count_type);
    pos += count_size;
    if (!(n >= 0 && n <= 1e6)) return false;
    const std::size_t length = static_cast<std::size_t>(n);
    if ((bytes.size() - pos) / 4 < length) return false;
    corners.resize(length);
    for (std::size_t c = 0; c < length; ++c) {
      const double index = scalar_at(bytes.data() + pos + 4 * c, list.value_type);
      if (!(index >= 0 && index < vertex_count)) return false;
      corners[c] = static_cast<int>(index);
    }
    pos += 4 * length;
    add_polygon(data, corners);
  }
  return true;
}

// The ascii counterpart of read_ply_binary_fast: the same layout (vertex
// element of scalars, then a face element with only the index list), values
// parsed straight from the text, one non-empty line per element. Returns
// false at the first thing the checked reader would treat otherwise.
bool read_ply_ascii_fast(std::string_view bytes, const Header& header, PlyData& result) {
  VertexColumns columns;
  if (!is_vertex_face_layout(header, Encoding::Ascii, columns)) return false;
  const Element& ve = header.elements[0];
  const Element& fe = header.elements[1];
  const auto [ix, iy, iz, inx, iny, inz, ir, ig, ib] = columns;
  const char* p = bytes.data() + header.data_offset;
  const char* const end = bytes.data() + bytes.size();
  // The next line with a value on it; false at the end of the file.
  auto next_line = [&](const char*& line, const char*& line_end) {
    while (p < end) {
      line_end = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!line_end) line_end = end;
      line = p;
      p = line_end < end ? line_end + 1 : end;
      const char* q = line;
      while (q < line_end && is_blank(*q)) ++q;
      if (q < line_end) {
        line = q;
        return true;
      }
    }
    return false;
  };
  // The next value of the line; false when there is none or it is not a plain number.
  auto number = [](const char*& q, const char* line_end, double& value) {
    while (q < line_end && is_blank(*q)) ++q;
    if (q == line_end || *q == '+') return false;
    const auto parsed = std::from_chars(q, line_end, value);
    if (parsed.ec != std::errc() || (parsed.ptr < line_end && !is_blank(*parsed.ptr))) return false;
    q = parsed.ptr;
    return true;
  };
  auto at_line_end = [](const char* q, const char* line_end) {
    while (q < line_end && is_blank(*q)) ++q;
    return q == line_end;
  };
  MeshFileData& data = result.mesh;
  const std::size_t vertices = static_cast<std::size_t>(ve.count);
  for (const Property& prop : ve.properties) result.vertex_properties.push_back(prop.name);
  data.soup.positions.resize(vertices);
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  const bool colors = ir >= 0 && ig >= 0 && ib >= 0;
  if (normals) data.vertex_normals.resize(vertices);
  if (colors) data.vertex_colors.resize(vertices);
  std::vector<double> values(ve.properties.size());
  const char* line = nullptr;
  const char* line_end = nullptr;
  for (std::size_t i = 0; i < vertices; ++i) {
    if (!next_line(line, line_end)) return false;
    const char* q = line;
    for (double& v : values)
      if (!number(q, line_end, v)) return false;
    if (!at_line_end(q, line_end)) return false;
    auto value = [&](int k) { return values[static_cast<std::size_t>(k)]; };
    data.soup.positions[i] = Vec3(value(ix), value(iy), value(iz));
    if (normals) data.vertex_normals[i] = Vec3(value(inx), value(iny), value(inz));
    if (colors) {
      auto channel = [&](int k) {
        const Scalar t = ve.properties[static_cast<std::size_t>(k)].value_type;
        double c = value(k);
        if (t == Scalar::Float32 || t == Scalar::Float64) c *= 255.0;
        return static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, c)));
      };
      data.vertex_colors[i] = {channel(ir), channel(ig), channel(ib)};
    }
  }
  result.has_face_element = true;
  const std::size_t faces = static_cast<std::size_t>(fe.count);
  data.soup.triangles.reserve(faces);
  const double vertex_count = static_cast<double>(vertices);
  std::vector<int> corners;
  for (std::size_t f = 0; f < faces; ++f) {
    if (!next_line(line, line_end)) return false;
    const char* q = line;
    double n = 0;
    if (!number(q, line_end, n) || !(n >= 0 && n <= 1e6 && n == std::floor(n))) return false;
    corners.resize(static_cast<std::size_t>(n));
    for (int& corner : corners) {
      double index = 0;
      if (!number(q, line_end, index) || !(index >= 0 && index < vertex_count) || index != std::floor(index))
        return false;
      corner = static_cast<int>(index);
    }
    if (!at_line_end(q, line_end)) return false;
    add_polygon(data, corners);
  }
  return true;
}

}  // namespace

PlyData read_ply(const std::filesystem::path& path) {
  const std::string name = path.string();
  const FileBytes file(path);
  const std::string_view bytes = file.view();
  const Header header = parse_header(bytes, name);
  PlyData result;
  MeshFileData& data = result.mesh;
  data.format = header.encoding == Encoding::Ascii ? "ply-ascii" : "ply-binary";

  // A header that lies about its counts must not make us allocate: check the
  // smallest size the declared elements need against the bytes that follow.
  {
    const std::size_t available = bytes.size() - header.data_offset;
    long double needed = 0;
    for (const Element& e : header.elements)
      needed += static_cast<long double>(minimum_record_size(e, header.encoding)) * e.count;
    if (needed > available)
      throw Error("header declares more data (at least " + std::to_string(static_cast<unsigned long long>(needed)) +
                      " bytes) than the file holds (" + std::to_string(available) + " bytes)",
                  name, "header");
  }

  for (const Element& e : header.elements)
    if (e.count > 0 && e.properties.empty())
      throw Error("element '" + e.name + "' has no properties", name, "header");

  if (read_ply_binary_fast(bytes, header, result) || read_ply_ascii_fast(bytes, header, result)) return result;
  result = PlyData();
  data.format = header.encoding == Encoding::Ascii ? "ply-ascii" : "ply-binary";

  DataReader reader(bytes, header, name);
  long long vertex_count = -1;
  std::vector<int> corners;
  for (const Element& e : header.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ig = -1, ib = -1, iface = -1;
    if (is_vertex) {
      if (vertex_count >= 0) throw Error("two vertex elements", name, "header");
      ix = find_property(e, {"x"});
      iy = find_property(e, {"y"});
      iz = find_property(e, {"z"});
      if (ix < 0 || iy < 0 || iz < 0) throw Error("vertex element lacks x, y or z", name, "header");
      for (int k : {ix, iy, iz})
        if (e.properties[static_cast<std::size_t>(k)].is_list)
          throw Error("vertex property '" + e.properties[static_cast<std::size_t>(k)].name + "' is a list", name,
                      "header");
      inx = find_property(e, {"nx", "normal_x"});
      iny = find_property(e, {"ny", "normal_y"});
      inz = find_property(e, {"nz", "normal_z"});
      ir = find_property(e, {"red", "r"});
      ig = find_property(e, {"green", "g"});
      ib = find_property(e, {"blue", "b"});
      for (const Property& p : e.properties) result.vertex_properties.push_back(p.name);
      vertex_count = e.count;
      data.soup.positions.resize(static_cast<std::size_t>(e.count));
      if (inx >= 0 && iny >= 0 && inz >= 0) data.vertex_normals.resize(static_cast<std::size_t>(e.count));
      if (ir >= 0 && ig >= 0 && ib >= 0) data.vertex_colors.resize(static_cast<std::size_t>(e.count));
    }
    if (is_face) {
      result.has_face_element = true;
      iface = find_property(e, {"vertex_indices", "vertex_index"});
      if (iface < 0 || !e.properties[static_cast<std::size_t>(iface)].is_list)
        throw Error("face element lacks a vertex_indices list", name, "header");
      if (vertex_count < 0) throw Error("face element before the vertex element", name, "header");
      data.soup.triangles.reserve(static_cast<std::size_t>(e.count));
    }
    std::vector<double> values(e.properties.size(), 0.0);
    for (long long i = 0; i < e.count; ++i) {
      reader.set_element(e.name, i);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (!p.is_list) {
          values[k] = reader.read(p.value_type);
          continue;
        }
        const double n = reader.read(p.count_type);
        // Written as negations so that NaN (possible in ascii files) fails too.
        if (!(n >= 0 && n <= 1e6 && n == std::floor(n))) reader.fail("list length " + format_value(n) + " out of range");
        const int length = static_cast<int>(n);
        if (static_cast<int>(k) == iface) {
          corners.clear();
          for (int c = 0; c < length; ++c) {
            const double index = reader.read(p.value_type);
            if (!(index >= 0 && index < static_cast<double>(vertex_count)))
              reader.fail("vertex index " + format_value(index) + " out of range [0, " + std::to_string(vertex_count) +
                          ")");
            if (index != std::floor(index)) reader.fail("vertex index " + format_value(index) + " is not an integer");
            corners.push_back(static_cast<int>(index));
          }
          add_polygon(data, corners);
        } else {
          for (int c = 0; c < length; ++c) reader.read(p.value_type);
        }
      }
      reader.end_element();
      if (is_vertex) {
        auto value = [&](int idx) { return values[static_cast<std::size_t>(idx)]; };
        data.soup.positions[static_cast<std::size_t>(i)] = Vec3(value(ix), value(iy), value(iz));
        if (!data.vertex_normals.empty())
          data.vertex_normals[static_cast<std::size_t>(i)] = Vec3(value(inx), value(iny), value(inz));
        if (!data.vertex_colors.empty()) {
          auto channel = [&](int idx) {
            const Scalar t = e.properties[static_cast<std::size_t>(idx)].value_type;
            double c = value(idx);
            if (t == Scalar::Float32 || t == Scalar::Float64) c *= 255.0;
            return static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, c)));
          };
          data.vertex_colors[static_cast<std::size_t>(i)] = {channel(ir), channel(ig), channel(ib)};
        }
      }
    }
  }
  if (vertex_count < 0) throw Error("no vertex element", name, "header");
  return result;
}

std::size_t ply_declared_faces(const std::filesystem::path& path) {
  require_nonempty_file(path);
  // The header is at the start; 1 MiB is far more than any header needs.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open", path.string());
  std::string bytes(1 << 20, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.empty()) throw Error("empty file", path.string());
  const Header header = parse_header(bytes, path.string());
  for (const Element& e : header.elements)
    if (e.name == "face") return static_cast<std::size_t>(e.count);
  return 0;
}

}  // namespace gmnf::detail

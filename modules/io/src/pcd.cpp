// PCD files through PCL's reader (in libgmnf_pcl_plugin.so, loaded on first
// use), then copied field by field into a plain PointCloud.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "gmnf/core/pcl_plugin.hpp"

#include "detail/pcd.hpp"
#include "detail/text.hpp"

namespace gmnf::detail {
namespace {

// PCL's datatype codes (pcl::PCLPointField).
enum : std::uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

double field_value(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case kInt8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case kUint8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case kInt16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case kUint16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case kInt32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case kUint32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case kFloat32: { float v; std::memcpy(&v, p, 4); return v; }
    case kFloat64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return 0.0;
  }
}

std::size_t datatype_size(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kFloat64: return 8;
    default: return 4;
  }
}

/// True when the header has a VIEWPOINT line (PCL fills in a default otherwise).
bool header_states_viewpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int i = 0; i < 64 && std::getline(in, line); ++i) {
    if (line.rfind("VIEWPOINT", 0) == 0) return true;
    if (line.rfind("DATA", 0) == 0) break;
  }
  return false;
}

// PCL's reader trusts its header: a missing TYPE line or a POINTS count
// larger than the data crashes it or makes it allocate what the header claims.
// So the header is checked here first, strictly, against the bytes that follow.
void check_pcd_header(const std::string& bytes, const std::string& name) {
  LineCursor cursor(bytes);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::vector<std::string> seen;
  std::size_t fields = 0;
  std::vector<long long> sizes, counts;
  std::vector<char> types;
  long long width = -1, height = -1, points = -1;
  std::string data;
  auto require = [&](bool ok, const std::string& reason) {
    if (!ok) throw Error(reason, name, line_element(cursor.line_number()));
  };
  auto integers = [&](std::vector<long long>& out) {
    out.clear();
    for (std::size_t k = 1; k < tokens.size(); ++k)
      out.push_back(parse_integer(tokens[k], name, line_element(cursor.line_number())));
  };
  while (data.empty()) {
    if (!cursor.next(line)) throw Error("header has no DATA line", name, "header");
    split_blanks(line, tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string keyword = printable(tokens[0]);
    require(std::find(seen.begin(), seen.end(), keyword) == seen.end(), "header line " + keyword + " repeated");
    seen.push_back(keyword);
    if (keyword == "VERSION") {
      continue;
    } else if (keyword == "FIELDS" || keyword == "COLUMNS") {
      fields = tokens.size() - 1;
      require(fields > 0 && fields <= 1024, "FIELDS must name 1 to 1024 fields");
    } else if (keyword == "SIZE") {
      integers(sizes);
      for (long long v : sizes) require(v == 1 || v == 2 || v == 4 || v == 8, "SIZE values must be 1, 2, 4 or 8");
    } else if (keyword == "TYPE") {
      types.clear();
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        require(tokens[k] == "F" || tokens[k] == "I" || tokens[k] == "U", "TYPE values must be F, I or U");
        types.push_back(tokens[k][0]);
      }
    } else if (keyword == "COUNT") {
      integers(counts);
      for (long long v : counts) require(v >= 1 && v <= 1000000, "COUNT values must be 1 to 1000000");
    } else if (keyword == "WIDTH" || keyword == "HEIGHT" || keyword == "POINTS") {
      require(tokens.size() == 2, keyword + " needs one number");
      const long long v = parse_integer(tokens[1], name, line_element(cursor.line_number()));
      require(v >= 0 && v <= std::numeric_limits<std::uint32_t>::max(), keyword + " out of range");
      (keyword == "WIDTH" ? width : keyword == "HEIGHT" ? height : points) = v;
    } else if (keyword == "VIEWPOINT") {
      require(tokens.size() == 8, "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const double v = parse_double(tokens[k], name, line_element(cursor.line_number()));
        require(std::isfinite(v), "VIEWPOINT values must be finite");
      }
    } else if (keyword == "DATA") {
      require(tokens.size() == 2 && (tokens[1] == "ascii" || tokens[1] == "binary" || tokens[1] == "binary_compressed"),
              "DATA must be ascii, binary or binary_compressed");
      data = std::string(tokens[1]);
    } else {
      require(false, "unknown PCD header line '" + keyword + "'");
    }
  }
  // PCL splits header lines at blanks and crashes (fuzzing found it) or fails on
  // a line that starts with one, e.g. a line holding only a tab.
  {
    std::size_t number = 1;
    for (std::size_t start = 0; start < cursor.offset(); ++number) {
      const char first = bytes[start];
      if (first == ' ' || first == '\t' || first == '\r' || first == '\v' || first == '\f')
        throw Error("PCD header line starts with a blank", name, line_element(number));
      const std::size_t end = bytes.find('\n', start);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  // PCL goes on parsing header lines after DATA (skipping empty ones and
  // comments) while they start like one: data bytes that read as "FIELDS..."
  // redefine the cloud and crash it (fuzzing found it). Such data is refused
  // here. For binary data a comment ('#') changes nothing: PCL's data still
  // start right after the DATA line, so binary data whose first byte is '#'
  // (one file in about 256: gmnf's own scans of a torus, seed 1, were
  // refused) is read as it is, and only the lines after it are checked, as
  // PCL reads them. ASCII data has no comments: PCL reads a '#' line there as
  // a point of zeros and drops the last point, so it is refused.
  if (data == "ascii") {
    const std::size_t hash = bytes.find('#', cursor.offset());
    if (hash != std::string::npos)
      throw Error("a '#' in ASCII data (PCL would read its line as a point of zeros)", name,
                  line_element(cursor.line_number() + 1 +
                               static_cast<std::size_t>(std::count(bytes.begin() + static_cast<std::ptrdiff_t>(cursor.offset()),
                                                                   bytes.begin() + static_cast<std::ptrdiff_t>(hash), '\n'))));
  }
  {
    LineCursor after(bytes, cursor.offset());
    std::string_view next;
    while (after.next(next)) {
      // PCL trims blanks first (isspace: also \v and \f): data bytes that
      // are blanks then a keyword read as a header line; blanks then anything
      // else are data (binary floats often start with a byte such as 0x0d).
      const std::size_t text = next.find_first_not_of(" \t\r\v\f");
      if (text == std::string_view::npos) continue;
      next.remove_prefix(text);
      if (next[0] == '#') continue;  // binary data only: ASCII with a '#' was refused above
      bool header_like = false;
      for (const char* keyword : {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT",
                                  "VIEWPOINT", "POINTS", "DATA"})
        if (next.substr(0, std::strlen(keyword)) == keyword) header_like = true;
      if (header_like)
        throw Error("data after the DATA line starts like a header line (" + printable(next.substr(0, 12)) + ")", name,
                    "data");
      break;
    }
  }
  auto require_header = [&](bool ok, const std::string& reason) {
    if (!ok) throw Error(reason, name, "header");
  };
  require_header(fields > 0, "DATA before FIELDS");
  require_header(sizes.size() == fields, "SIZE must give one value per field");
  require_header(types.size() == fields, "TYPE must give one value per field");
  if (counts.empty()) counts.assign(fields, 1);
  require_header(counts.size() == fields, "COUNT must give one value per field");
  for (std::size_t f = 0; f < fields; ++f)
    require_header(types[f] != 'F' || sizes[f] == 4 || sizes[f] == 8, "a float field (TYPE F) must have SIZE 4 or 8");
  require_header(width >= 0, "no WIDTH line");
  if (height < 0) height = 1;
  const long long grid = width * height;
  if (points < 0) points = grid;
  require_header(points == grid, "POINTS " + std::to_string(points) + " differs from WIDTH x HEIGHT = " + std::to_string(grid));

  long long values_per_point = 0, point_step = 0;
  for (std::size_t f = 0; f < fields; ++f) {
    values_per_point += counts[f];
    point_step += counts[f] * sizes[f];
  }
  const long long available = static_cast<long long>(bytes.size() - cursor.offset());
  // Each bound keeps the reader from allocating beyond what the file can hold.
  const long double needed = static_cast<long double>(points) * point_step;
  if (data == "ascii") {
    if (static_cast<long double>(points) * values_per_point * 2 > available + 1)
      throw Error("header declares " + std::to_string(points) + " points, more than the ascii data can hold", name,
                  "header");
  } else if (data == "binary") {
    if (needed > available)
      throw Error("header declares " + std::to_string(points) + " points of " + std::to_string(point_step) +
                      " bytes, but only " + std::to_string(available) + " bytes of data follow (truncated?)",
                  name, "header");
  } else {
    if (available < 8) throw Error("binary_compressed data lacks its size fields (truncated)", name, "header");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + cursor.offset(), 4);
    std::memcpy(&uncompressed, bytes.data() + cursor.offset() + 4, 4);
    if (compressed > available - 8)
      throw Error("binary_compressed data claims " + std::to_string(compressed) + " bytes, but only " +
                      std::to_string(available - 8) + " follow (truncated?)",
                  name, "header");
    if (static_cast<long double>(uncompressed) != needed)
      throw Error("binary_compressed data holds " + std::to_string(uncompressed) + " bytes, but " +
                      std::to_string(points) + " points need " + std::to_string(static_cast<long long>(needed)),
                  name, "header");
    // LZF expands at most 264 bytes from 3 (a back reference): a larger claim is corrupt.
    if (static_cast<long double>(uncompressed) > 88.0L * compressed + 8)
      throw Error("binary_compressed sizes are inconsistent (corrupt data)", name, "header");
  }
}

}  // namespace

PointCloud read_pcd(const std::filesystem::path& path) {
  const std::string name = path.string();
  check_pcd_header(read_file_bytes(path), name);

  pcl_plugin::PcdBlob blob;
  std::string error;
  if (!pcl_plugin::functions().read_pcd(name, blob, error)) throw Error(error, name);

  const std::size_t count = std::size_t(blob.width) * blob.height;
  if (blob.point_step == 0 || blob.data.size() < count * blob.point_step)
    throw Error("PCD data holds fewer points than WIDTH x HEIGHT = " + std::to_string(count), name, "header");

  PointCloud cloud;
  cloud.width = blob.width;
  cloud.height = blob.height;
  cloud.viewpoint.origin = Vec3(blob.origin[0], blob.origin[1], blob.origin[2]);
  cloud.viewpoint.orientation =
      Eigen::Quaterniond(blob.orientation[0], blob.orientation[1], blob.orientation[2], blob.orientation[3]);
  // PCL writes its default pose when nothing is known: that line states nothing.
  const bool stated = header_states_viewpoint(path);
  cloud.default_viewpoint_line = stated && is_default_viewpoint(cloud.viewpoint);
  cloud.has_viewpoint = stated && !cloud.default_viewpoint_line;
  const pcl_plugin::PcdField* x = nullptr;
  const pcl_plugin::PcdField* y = nullptr;
  const pcl_plugin::PcdField* z = nullptr;
  const pcl_plugin::PcdField* nx = nullptr;
  const pcl_plugin::PcdField* ny = nullptr;
  const pcl_plugin::PcdField* nz = nullptr;
  const pcl_plugin::PcdField* rgb = nullptr;
  const pcl_plugin::PcdField* intensity = nullptr;
  for (const auto& f : blob.fields) {
    cloud.fields.push_back(f.name);
    if (f.offset + datatype_size(f.datatype) > blob.point_step)
      throw Error("field '" + f.name + "' lies outside the point record", name, "header");
    if (f.name == "x") x = &f;
    else if (f.name == "y") y = &f;
    else if (f.name == "z") z = &f;
    else if (f.name == "normal_x") nx = &f;
    else if (f.name == "normal_y") ny = &f;
    else if (f.name == "normal_z") nz = &f;
    else if (f.name == "rgb" || f.name == "rgba") rgb = &f;
    else if (f.name == "intensity") intensity = &f;
  }
  if (!x || !y || !z) throw Error("PCD file lacks one of the fields x, y, z", name, "header");

  cloud.points.resize(count);
  if (nx && ny && nz) cloud.normals.resize(count);
  if (rgb && datatype_size(rgb->datatype) == 4) cloud.colors.resize(count);
  if (intensity) cloud.intensity.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t* record = blob.data.data() + i * blob.point_step;
    cloud.points[i] = Vec3(field_value(record + x->offset, x->datatype), field_value(record + y->offset, y->datatype),
                           field_value(record + z->offset, z->datatype));
    if (!cloud.normals.empty())
      cloud.normals[i] = Vec3(field_value(record + nx->offset, nx->datatype),
                              field_value(record + ny->offset, ny->datatype),
                              field_value(record + nz->offset, nz->datatype));
    if (!cloud.colors.empty()) {
      std::uint32_t packed;
      std::memcpy(&packed, record + rgb->offset, 4);  // rgb is stored as the bits of a float or uint32
      cloud.colors[i] = packed & 0x00FFFFFFu;
    }
    if (!cloud.intensity.empty())
      cloud.intensity[i] = static_cast<float>(field_value(record + intensity->offset, intensity->datatype));
  }
  return cloud;
}

}  // namespace gmnf::detail

#pragma once
// Small helpers shared by the readers: whole-file reads, line cursors and
// number parsing that name the file and line on failure.
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "gmnf/core/error.hpp"
#include "gmnf/io/mesh_io.hpp"

namespace gmnf::detail {

/// Throws a clear error when `path` is missing, a folder, or empty.
void require_nonempty_file(const std::filesystem::path& path);

/// The whole file; throws for a missing, unreadable or empty file.
std::string read_file_bytes(const std::filesystem::path& path);

/// The whole file, memory-mapped read-only (no copy; falls back to reading
/// it into memory where mapping fails). Same errors as read_file_bytes.
class FileBytes {
 public:
  explicit FileBytes(const std::filesystem::path& path);
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  std::string_view view() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  void* mapping_ = nullptr;
  std::string copy_;
};

/// A separator between the tokens of a line: space, tab or carriage return.
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// Where the text of a text format starts: after a UTF-8 byte order mark, if any.
inline std::size_t text_start(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
}

/// Splits `line` at blanks (spaces, tabs, CR) into `tokens` (views into `line`).
void split_blanks(std::string_view line, std::vector<std::string_view>& tokens);

/// Iterates the lines of a text buffer, counting them from 1.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text, std::size_t offset = 0) : text_(text), pos_(offset) {}
  /// Next line without its line break; false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end == std::string_view::npos ? text_.size() : end + 1;
    ++line_number_;
    return true;
  }
  std::size_t line_number() const { return line_number_; }
  std::size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
};

/// `text` fit for a one-line message: at most `limit` characters, bytes that
/// are not printable ASCII shown as \xNN (files may hold binary junk).
inline std::string printable(std::string_view text, std::size_t limit = 32) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == limit) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

inline std::string line_element(std::size_t line) { return "line " + std::to_string(line); }

/// The element text of an error: a string, or a callable that makes one (so
/// that hot loops format "line N" only when something is wrong).
template <typename ElementText>
std::string element_text(const ElementText& element) {
  if constexpr (std::is_invocable_v<const ElementText&>) return element();
  else return std::string(element);
}

/// Parses a floating-point token; throws naming `file` and `element`.
template <typename ElementText>
double parse_double(std::string_view token, const std::string& file, const ElementText& element) {
  double value = 0.0;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec == std::errc::result_out_of_range) {
    // from_chars reports denormals and overflow as out of range; strtod saturates as users expect.
    value = std::strtod(std::string(token).c_str(), nullptr);
  } else if (result.ec != std::errc() || result.ptr != end) {
    throw Error("expected a number, found '" + printable(token) + "'", file, element_text(element));
  }
  return value;
}

/// Parses an integer token; throws naming `file` and `element`.
template <typename ElementText>
long long parse_integer(std::string_view token, const std::string& file, const ElementText& element) {
  long long value = 0;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end)
    throw Error("expected an integer, found '" + printable(token) + "'", file, element_text(element));
  return value;
}

/// Adds polygon `corners` to `data` as a triangle fan, counting what it did.
void add_polygon(MeshFileData& data, const std::vector<int>& corners);

/// Throws when a vertex has a non-finite coordinate (meshes only; clouds keep them)
/// or one beyond kMaxCoordinate.
void check_finite_vertices(const MeshFileData& data, const std::string& file);

/// Largest coordinate magnitude read: the float range. Beyond it, products of
/// four coordinates (squared triangle areas, Eq. 1 weights) overflow a double.
constexpr double kMaxCoordinate = 1e38;
/// Throws naming `what` i ("vertex 3", "point 3") for a finite coordinate beyond kMaxCoordinate.
void check_coordinate_range(const std::vector<Vec3>& points, const std::string& file, const std::string& what);

// Readers of the individual formats (polygon soup).
MeshFileData read_obj(const std::filesystem::path& path);
MeshFileData read_off(const std::filesystem::path& path);
MeshFileData read_stl(const std::filesystem::path& path);

/// PLY: vertices (x y z, optional nx ny nz, red green blue) and optional faces.
struct PlyData {
  MeshFileData mesh;
  bool has_face_element = false;
  std::vector<std::string> vertex_properties;
};
PlyData read_ply(const std::filesystem::path& path);
/// Reads only the PLY header: the number of faces it declares (0 when none).
std::size_t ply_declared_faces(const std::filesystem::path& path);

}  // namespace gmnf::detail

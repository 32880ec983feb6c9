#include "detail/text.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace gmnf::detail {

void require_nonempty_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("no such file", name);
  if (std::filesystem::is_directory(path, ec)) throw Error("is a directory, not a file", name);
  if (std::filesystem::file_size(path, ec) == 0 && !ec) throw Error("empty file", name);
}

std::string read_file_bytes(const std::filesystem::path& path) {
  const std::string name = path.string();
  require_nonempty_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(std::string("cannot open: ") + std::strerror(errno), name);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size <= 0) throw Error("empty file", name);
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in.read(bytes.data(), size)) throw Error("read failed", name);
  return bytes;
}

FileBytes::FileBytes(const std::filesystem::path& path) {
  const std::string name = path.string();
  require_nonempty_file(path);
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(std::string("cannot open: ") + std::strerror(errno), name);
  struct stat info {};
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode) && info.st_size > 0) {
    const auto size = static_cast<std::size_t>(info.st_size);
    void* mapping = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (mapping != MAP_FAILED) {
      ::madvise(mapping, size, MADV_SEQUENTIAL);
      mapping_ = mapping;
      data_ = static_cast<const char*>(mapping);
      size_ = size;
    }
  }
  ::close(fd);
  if (!mapping_) {  // not a regular file (a pipe, /dev/stdin) or mmap refused
    copy_ = read_file_bytes(path);
    data_ = copy_.data();
    size_ = copy_.size();
  }
}

FileBytes::~FileBytes() {
  if (mapping_) ::munmap(mapping_, size_);
}

void split_blanks(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n) {
    while (i < n && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < n && !is_blank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

void add_polygon(MeshFileData& data, const std::vector<int>& corners) {
  ++data.polygons_in;
  if (corners.size() < 3) {
    ++data.faces_too_small;
    return;
  }
  if (corners.size() > 3) ++data.polygons_triangulated;
  for (std::size_t k = 1; k + 1 < corners.size(); ++k)
    data.soup.triangles.push_back({corners[0], corners[k], corners[k + 1]});
}

void check_finite_vertices(const MeshFileData& data, const std::string& file) {
  for (std::size_t v = 0; v < data.soup.positions.size(); ++v)
    if (!data.soup.positions[v].allFinite())
      throw Error("non-finite coordinate (NaN or Inf)", file, "vertex " + std::to_string(v));
  check_coordinate_range(data.soup.positions, file, "vertex");
}

void check_coordinate_range(const std::vector<Vec3>& points, const std::string& file, const std::string& what) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;  // clouds keep their missing points; meshes refuse them earlier
    const double largest = points[i].cwiseAbs().maxCoeff();
    if (largest > kMaxCoordinate) {
      char value[32];
      std::snprintf(value, sizeof value, "%.6g", largest);
      throw Error(std::string("coordinate ") + value + " beyond +-1e38 (squared areas would overflow)", file,
                  what + " " + std::to_string(i));
    }
  }
}

}  // namespace gmnf::detail

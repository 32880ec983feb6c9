#pragma once
/// An 8-bit RGB image and its PNG encoding (libpng; 8-bit RGB, not interlaced).
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "gmnf/io/atomic_file.hpp"

namespace gmnf {

using Rgb = std::array<std::uint8_t, 3>;

/// Row-major, top row first, three bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  Image(int w, int h, Rgb fill = {255, 255, 255});
  Rgb at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  void set(int x, int y, Rgb c) {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    rgb[i] = c[0];
    rgb[i + 1] = c[1];
    rgb[i + 2] = c[2];
  }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

/// The PNG file of `image` in memory. Throws gmnf::Error for an empty image.
std::vector<std::uint8_t> encode_png(const Image& image);
/// Reads a PNG (any bit depth and colour type libpng can expand to 8-bit RGB;
/// alpha is composited over white). Throws gmnf::Error naming `name` when the
/// bytes are not a PNG.
Image decode_png(const std::vector<std::uint8_t>& bytes, const std::string& name = "PNG data");
/// Writes `image` as PNG atomically (temporary file, then rename).
void write_png(const Image& image, const std::filesystem::path& path, const WriteOptions& options = {});
/// Reads a PNG file; throws gmnf::Error naming the file.
Image read_png(const std::filesystem::path& path);

}  // namespace gmnf

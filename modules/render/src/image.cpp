#include "gmnf/render/image.hpp"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "gmnf/core/error.hpp"

namespace gmnf {

Image::Image(int w, int h, Rgb fill)
    : width(w), height(h), rgb(3 * static_cast<std::size_t>(std::max(0, w)) * std::max(0, h)) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) std::copy(fill.begin(), fill.end(), rgb.begin() + i);
}

namespace {

struct PngErrorText {
  std::string message;
};

void on_png_error(png_structp png, png_const_charp message) {
  static_cast<PngErrorText*>(png_get_error_ptr(png))->message = message;
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

void append_bytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}
void no_flush(png_structp) {}

struct ReadCursor {
  const std::vector<std::uint8_t>* bytes;
  std::size_t offset;
};
void read_bytes(png_structp png, png_bytep data, png_size_t size) {
  auto* cursor = static_cast<ReadCursor*>(png_get_io_ptr(png));
  if (cursor->offset + size > cursor->bytes->size()) png_error(png, "the data ends inside the image");
  std::memcpy(data, cursor->bytes->data() + cursor->offset, size);
  cursor->offset += size;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != 3u * image.width * image.height)
    throw Error("cannot encode an empty image as PNG");
  std::vector<std::uint8_t> out;
  PngErrorText error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (!png) throw Error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  std::vector<png_const_bytep> rows(image.height);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("libpng: " + error.message);
  }
  png_set_write_fn(png, &out, append_bytes, no_flush);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  for (int y = 0; y < image.height; ++y) rows[y] = image.rgb.data() + 3 * static_cast<std::size_t>(y) * image.width;
  png_write_info(png, info);
  png_write_rows(png, const_cast<png_bytepp>(rows.data()), image.height);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

Image decode_png(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) throw Error("not a PNG file (bad signature)", name);
  PngErrorText error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (!png) throw Error("libpng: out of memory", name);
  png_infop info = png_create_info_struct(png);
  ReadCursor cursor{&bytes, 0};
  // Buffers live behind a pointer set before setjmp: objects of this frame
  // changed between setjmp and longjmp would have indeterminate values.
  struct Buffers {
    std::vector<png_bytep> rows;
    std::vector<std::uint8_t> rgba;
  };
  const auto buffers = std::make_unique<Buffers>();
  std::vector<png_bytep>& rows = buffers->rows;
  std::vector<std::uint8_t>& rgba = buffers->rgba;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error("invalid PNG: " + error.message, name);
  }
  png_set_read_fn(png, &cursor, read_bytes);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info)), h = static_cast<int>(png_get_image_height(png, info));
  rgba.resize(4 * static_cast<std::size_t>(w) * h);
  rows.resize(h);
  for (int y = 0; y < h; ++y) rows[y] = rgba.data() + 4 * static_cast<std::size_t>(y) * w;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  Image image(w, h);
  for (std::size_t i = 0, n = static_cast<std::size_t>(w) * h; i < n; ++i) {
    const unsigned a = rgba[4 * i + 3];
    for (int k = 0; k < 3; ++k)  // over white
      image.rgb[3 * i + k] = static_cast<std::uint8_t>((rgba[4 * i + k] * a + 255 * (255 - a) + 127) / 255);
  }
  return image;
}

void write_png(const Image& image, const std::filesystem::path& path, const WriteOptions& options) {
  const std::vector<std::uint8_t> bytes = encode_png(image);
  AtomicFile file(path, options);
  file.stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

Image read_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open the file", path.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_png(bytes, path.string());
}

}  // namespace gmnf

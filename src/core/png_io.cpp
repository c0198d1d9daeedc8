#include "occamview/core/png_io.h"

#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "occamview/core/error.h"
#include "occamview/core/file_io.h"

namespace occamview {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void pngErrorFn(png_structp png, png_const_charp msg) {
  auto* what = static_cast<std::string*>(png_get_error_ptr(png));
  *what = msg;
  png_longjmp(png, 1);
}
void pngWarnFn(png_structp, png_const_charp) {}

void writePngRaw(const std::string& path, int width, int height, int channels, int bit_depth, const std::uint8_t* rows_be,
                 std::size_t row_bytes) {
  const std::string tmp = uniqueTempPath(path);
  {
    FilePtr f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw IoError("cannot open " + tmp + " for writing");
    std::string err;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, pngErrorFn, pngWarnFn);
    png_infop info = png_create_info_struct(png);
    std::vector<png_bytep> rows(height);
    for (int v = 0; v < height; ++v) rows[v] = const_cast<png_bytep>(rows_be + v * row_bytes);
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      f.reset();
      std::filesystem::remove(tmp);
      throw IoError("writing " + path + ": " + err);
    }
    png_init_io(png, f.get());
    png_set_IHDR(png, info, width, height, bit_depth, channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 3);
    png_write_info(png, info);
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(f.get()) != 0) {
      f.reset();
      std::filesystem::remove(tmp);
      throw IoError("writing " + path + ": disk write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw IoError("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
}

struct Decoded {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  std::vector<std::uint8_t> bytes;  // rows as stored (16-bit big-endian)
};

Decoded readPngRaw(const std::string& path) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw IoError("cannot open " + path);
  std::uint8_t sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0) {
    throw FormatError(path + ": not a PNG file");
  }
  std::string err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, pngErrorFn, pngWarnFn);
  png_infop info = png_create_info_struct(png);
  Decoded d;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw FormatError(path + ": " + err);
  }
  png_init_io(png, f.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const int color = png_get_color_type(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if (color & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  png_read_update_info(png, info);
  d.width = static_cast<int>(png_get_image_width(png, info));
  d.height = static_cast<int>(png_get_image_height(png, info));
  d.channels = png_get_channels(png, info);
  d.bit_depth = png_get_bit_depth(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  d.bytes.resize(row_bytes * d.height);
  rows.resize(d.height);
  for (int v = 0; v < d.height; ++v) rows[v] = d.bytes.data() + v * row_bytes;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return d;
}

}  // namespace

void writePng8(const std::string& path, const Image<std::uint8_t>& image) {
  if (image.channels() != 1 && image.channels() != 3) {
    throw ConfigError("writePng8 " + path + ": channels " + std::to_string(image.channels()) + " must be 1 or 3");
  }
  writePngRaw(path, image.width(), image.height(), image.channels(), 8, image.data(),
              static_cast<std::size_t>(image.width()) * image.channels());
}

void writePng16(const std::string& path, const Image<std::uint16_t>& image) {
  if (image.channels() != 1) throw ConfigError("writePng16 " + path + ": needs 1 channel");
  std::vector<std::uint8_t> be(image.size() * 2);
  for (std::size_t i = 0; i < image.size(); ++i) {
    be[2 * i] = static_cast<std::uint8_t>(image.data()[i] >> 8);
    be[2 * i + 1] = static_cast<std::uint8_t>(image.data()[i] & 0xff);
  }
  writePngRaw(path, image.width(), image.height(), 1, 16, be.data(), static_cast<std::size_t>(image.width()) * 2);
}

Image<std::uint8_t> readPng8(const std::string& path) {
  Decoded d = readPngRaw(path);
  if (d.bit_depth != 8) {
    throw FormatError(path + ": bit depth " + std::to_string(d.bit_depth) + ", expected 8");
  }
  Image<std::uint8_t> img(d.width, d.height, d.channels);
  std::copy(d.bytes.begin(), d.bytes.end(), img.data());
  return img;
}

Image<std::uint16_t> readPng16(const std::string& path) {
  Decoded d = readPngRaw(path);
  if (d.bit_depth != 16 || d.channels != 1) {
    throw FormatError(path + ": " + std::to_string(d.channels) + " channel(s) of " + std::to_string(d.bit_depth) +
                      " bit, expected 1 channel of 16 bit");
  }
  Image<std::uint16_t> img(d.width, d.height, 1);
  for (std::size_t i = 0; i < img.size(); ++i) {
    img.data()[i] = static_cast<std::uint16_t>((d.bytes[2 * i] << 8) | d.bytes[2 * i + 1]);
  }
  return img;
}

Image<std::uint16_t> depthToUnits(const DepthImage& depth, double units_per_metre) {
  Image<std::uint16_t> out(depth.width(), depth.height(), 1);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const float d = depth.data()[i];
    const double v = d > 0.f ? std::round(static_cast<double>(d) * units_per_metre) : 0.0;
    out.data()[i] = static_cast<std::uint16_t>(std::min(v, 65535.0));
  }
  return out;
}

Image<std::uint16_t> depthToMillimetres(const DepthImage& depth) { return depthToUnits(depth, 1000.0); }

ImageRgb8 colorizeInstances(const InstanceImage& instance) {
  ImageRgb8 out(instance.width(), instance.height(), 3);
  for (std::size_t i = 0; i < instance.size(); ++i) {
    const std::int32_t id = instance.data()[i];
    if (id < 0) continue;
    std::uint32_t h = static_cast<std::uint32_t>(id) * 2654435761u;
    h ^= h >> 15;
    out.data()[3 * i + 0] = static_cast<std::uint8_t>(64 + (h & 0xbf));
    out.data()[3 * i + 1] = static_cast<std::uint8_t>(64 + ((h >> 8) & 0xbf));
    out.data()[3 * i + 2] = static_cast<std::uint8_t>(64 + ((h >> 16) & 0xbf));
  }
  return out;
}

}  // namespace occamview

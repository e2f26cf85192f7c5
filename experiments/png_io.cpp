#include "experiments/png_io.h"

#include <png.h>

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace experiments {
namespace {

struct File {
  std::FILE* f;
  ~File() {
    if (f) std::fclose(f);
  }
};

[[noreturn]] void pngError(png_structp png, png_const_charp msg) {
  throw std::runtime_error(*static_cast<std::string*>(png_get_error_ptr(png)) + ": " + msg);
}
void pngWarning(png_structp, png_const_charp) {}

void write(const std::string& path, int width, int height, int color_type, int depth,
           int bytes_per_row, const uint8_t* data, bool swap16) {
  File file{std::fopen(path.c_str(), "wb")};
  if (!file.f) throw std::runtime_error(path + ": cannot write image");
  std::string where = path;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &where, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) throw std::runtime_error(path + ": libpng initialisation failed");
  struct Guard {
    png_structp* p;
    png_infop* i;
    ~Guard() { png_destroy_write_struct(p, i); }
  } guard{&png, &info};
  png_init_io(png, file.f);
  png_set_IHDR(png, info, width, height, depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (swap16) png_set_swap(png);  // our samples are little-endian, PNG's big-endian
  for (int r = 0; r < height; ++r)
    png_write_row(png, const_cast<png_bytep>(data + static_cast<size_t>(r) * bytes_per_row));
  png_write_end(png, nullptr);
}

}  // namespace

void writePng8(const std::string& path, int width, int height, int channels,
               const uint8_t* pixels) {
  if (channels != 1 && channels != 3) throw std::invalid_argument(path + ": 1 or 3 channels");
  write(path, width, height, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, 8,
        width * channels, pixels, false);
}

void writePng16(const std::string& path, int width, int height, const uint16_t* pixels) {
  write(path, width, height, PNG_COLOR_TYPE_GRAY, 16, width * 2,
        reinterpret_cast<const uint8_t*>(pixels), true);
}

namespace {

// An open PNG for reading, its header read; the destructor frees libpng's state.
struct PngReader {
  File file;
  std::string where;
  png_structp png = nullptr;
  png_infop info = nullptr;
  explicit PngReader(const std::string& path) : file{std::fopen(path.c_str(), "rb")}, where(path) {
    if (!file.f) throw std::runtime_error(path + ": cannot open image");
    unsigned char sig[8];
    if (std::fread(sig, 1, 8, file.f) != 8 || png_sig_cmp(sig, 0, 8))
      throw std::runtime_error(path + ": not a PNG file");
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &where, pngError, pngWarning);
    info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
      png_destroy_read_struct(&png, &info, nullptr);
      throw std::runtime_error(path + ": libpng initialisation failed");
    }
    try {  // pngError throws, and a throwing constructor runs no destructor
      png_init_io(png, file.f);
      png_set_sig_bytes(png, 8);
      png_read_info(png, info);
    } catch (...) {
      png_destroy_read_struct(&png, &info, nullptr);
      throw;
    }
  }
  ~PngReader() { png_destroy_read_struct(&png, &info, nullptr); }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
};

}  // namespace

PngImage readPng(const std::string& path) {
  PngReader r(path);
  png_structp png = r.png;
  png_infop info = r.info;
  png_set_strip_16(png);
  png_set_packing(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
    png_set_expand_gray_1_2_4_to_8(png);
  png_read_update_info(png, info);
  PngImage img;
  img.width = static_cast<int>(png_get_image_width(png, info));
  img.height = static_cast<int>(png_get_image_height(png, info));
  img.channels = png_get_channels(png, info);
  const size_t row = png_get_rowbytes(png, info);
  img.pixels.resize(row * img.height);
  for (int r2 = 0; r2 < img.height; ++r2) png_read_row(png, img.pixels.data() + row * r2, nullptr);
  png_read_end(png, nullptr);
  return img;
}

std::vector<uint16_t> readPng16(const std::string& path, int& width, int& height) {
  PngReader r(path);
  png_structp png = r.png;
  png_infop info = r.info;
  if (png_get_color_type(png, info) != PNG_COLOR_TYPE_GRAY || png_get_bit_depth(png, info) != 16)
    throw std::runtime_error(path + ": expected a 16-bit grey PNG (a depth image)");
  png_set_swap(png);  // PNG stores big-endian samples
  png_read_update_info(png, info);
  width = static_cast<int>(png_get_image_width(png, info));
  height = static_cast<int>(png_get_image_height(png, info));
  std::vector<uint16_t> px(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row)
    png_read_row(png, reinterpret_cast<png_bytep>(px.data() + static_cast<size_t>(row) * width), nullptr);
  png_read_end(png, nullptr);
  return px;
}

}  // namespace experiments

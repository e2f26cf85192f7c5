// PNG files through libpng (8-bit grey, RGB, or 16-bit grey).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace experiments {

/// Writes an 8-bit image with 1 (grey) or 3 (RGB) channels, row-major; throws naming the path.
void writePng8(const std::string& path, int width, int height, int channels,
               const uint8_t* pixels);

/// Writes a 16-bit grey image, row-major; throws naming the path.
void writePng16(const std::string& path, int width, int height, const uint16_t* pixels);

/// An image read from a PNG: 8-bit samples (16-bit files are reduced to 8 bits).
struct PngImage {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;
};

/// Reads a PNG (grey, grey+alpha, RGB or RGBA; palette expanded); throws naming the path.
PngImage readPng(const std::string& path);

/// Reads a 16-bit grey PNG (a depth image) exactly; anything else throws naming the path.
std::vector<uint16_t> readPng16(const std::string& path, int& width, int& height);

}  // namespace experiments

// A top-down observation of the workspace: colour, height above the table, segmentation.
#pragma once

#include <cstdint>
#include <vector>

namespace sim {

/// Images of size x size pixels, row-major, row following x and column following y.
struct Observation {
  int size = 0;
  std::vector<uint8_t> color;   ///< RGB8, size * size * 3
  std::vector<float> height;    ///< height above the table, metres, size * size
  std::vector<uint8_t> mask;    ///< object id + 1 (0 = none, 1 = the target), size * size

  float heightAt(int row, int col) const { return height[row * size + col]; }
  uint8_t maskAt(int row, int col) const { return mask[row * size + col]; }
  /// Number of pixels showing object `object` (0 = target).
  int pixelCount(int object) const;
};

}  // namespace sim

// The tabletop workspace and the image grid laid over it.
//
// Convention (the paper's): a top-down orthographic image whose ROW index follows +x and
// whose COLUMN index follows +y of the robot base frame. Pixel (r, c) covers
// x in [x_min + r * res, x_min + (r + 1) * res) and y in [y_min + c * res, y_min + (c + 1) * res);
// its centre is the world point that pixelToWorld returns.
#pragma once

#include <cmath>

namespace sim {

/// The workspace square and the image resolution.
struct Workspace {
  double x_min = 0.276;  ///< metres, robot base frame
  double x_max = 0.724;  ///< metres
  double y_min = -0.224; ///< metres
  double y_max = 0.224;  ///< metres
  double resolution = 0.002;  ///< metres per pixel
  int size = 224;             ///< image side in pixels ((x_max - x_min) / resolution)

  /// True when (x, y) lies inside the square (edges included).
  bool contains(double x, double y) const {
    return x >= x_min && x <= x_max && y >= y_min && y <= y_max;
  }
};

/// A pixel of the workspace image: row follows x, column follows y.
struct Pixel {
  int row = 0;
  int col = 0;
  bool operator==(const Pixel& o) const { return row == o.row && col == o.col; }
};

/// The pixel that contains world point (x, y); may lie outside [0, size).
inline Pixel worldToPixel(const Workspace& ws, double x, double y) {
  return {static_cast<int>(std::floor((x - ws.x_min) / ws.resolution)),
          static_cast<int>(std::floor((y - ws.y_min) / ws.resolution))};
}

/// The world point (x, y) at the centre of pixel p.
inline void pixelToWorld(const Workspace& ws, Pixel p, double& x, double& y) {
  x = ws.x_min + (p.row + 0.5) * ws.resolution;
  y = ws.y_min + (p.col + 0.5) * ws.resolution;
}

/// True when p lies inside the image.
inline bool inImage(const Workspace& ws, Pixel p) {
  return p.row >= 0 && p.row < ws.size && p.col >= 0 && p.col < ws.size;
}

}  // namespace sim

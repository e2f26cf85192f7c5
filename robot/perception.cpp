#include "robot/perception.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace robot {

Heightmap heightmapFromRgbd(const RgbdFrame& f, const CameraPose& pose, const sim::Workspace& ws, double table_z,
                            double depth_factor) {
  const Intrinsics& k = f.intrinsics;
  const size_t npx = static_cast<size_t>(k.width) * k.height;
  if (f.depth.size() != npx || f.color.size() != 3 * npx)
    throw std::invalid_argument("RGB-D frame: colour and depth must both be " + std::to_string(k.width) + " x " +
                                std::to_string(k.height));
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = pose.R[i];
  const Eigen::Vector3d t(pose.t[0], pose.t[1], pose.t[2]);
  Heightmap h;
  h.size = ws.size;
  const size_t n = static_cast<size_t>(ws.size) * ws.size;
  h.height.assign(n, 0.0f);
  h.color.assign(3 * n, 0);
  h.seen.assign(n, 0);
  std::vector<float> best(n, -std::numeric_limits<float>::infinity());
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const size_t i = static_cast<size_t>(v) * k.width + u;
      if (!f.depth[i]) continue;
      const double z = f.depth[i] * k.depth_scale * depth_factor;
      const Eigen::Vector3d pc((u + 0.5 - k.cx) * z / k.fx, (v + 0.5 - k.cy) * z / k.fy, z);
      const Eigen::Vector3d pb = R * pc + t;
      const sim::Pixel p = sim::worldToPixel(ws, pb.x(), pb.y());
      if (!sim::inImage(ws, p)) continue;
      const size_t j = static_cast<size_t>(p.row) * ws.size + p.col;
      const float above = static_cast<float>(pb.z() - table_z);
      if (above <= best[j]) continue;
      best[j] = above;
      h.seen[j] = 1;
      h.height[j] = std::max(0.0f, above);
      for (int c = 0; c < 3; ++c) h.color[3 * j + c] = f.color[3 * i + c];
    }
  return h;
}

void fillHoles(Heightmap& h, int radius) {
  const int n = h.size;
  const Heightmap src = h;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const size_t j = static_cast<size_t>(r) * n + c;
      if (src.seen[j]) continue;
      float low = std::numeric_limits<float>::infinity();
      size_t from = j;
      for (int dr = -radius; dr <= radius; ++dr)
        for (int dc = -radius; dc <= radius; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || rr >= n || cc < 0 || cc >= n) continue;
          const size_t k = static_cast<size_t>(rr) * n + cc;
          if (src.seen[k] && src.height[k] < low) low = src.height[k], from = k;
        }
      if (!std::isfinite(low)) continue;
      h.height[j] = low;
      for (int ch = 0; ch < 3; ++ch) h.color[3 * j + ch] = src.color[3 * from + ch];
      h.seen[j] = 1;
    }
}

}  // namespace robot

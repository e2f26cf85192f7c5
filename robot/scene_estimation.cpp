#include "robot/scene_estimation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace robot {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool inside(const sim::Polygon& poly, double x, double y) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0]) in = !in;
  }
  return in;
}

// Rotational symmetry order of a footprint (1, 2, 4, or 0 for a circle).
int symmetry(sim::ShapeType s) {
  switch (s) {
    case sim::ShapeType::Cube: return 4;
    case sim::ShapeType::Cylinder: return 0;
    case sim::ShapeType::Rect:
    case sim::ShapeType::HalfCube: return 2;
    default: return 1;
  }
}

}  // namespace

double yawError(sim::ShapeType shape, double a, double b) {
  const int k = symmetry(shape);
  if (k == 0) return 0.0;
  const double period = 2 * kPi / k;
  const double d = std::remainder(b - a, period);
  return std::abs(d);
}

std::vector<Segment> segment(const Heightmap& h, const EstimationConfig& cfg) {
  const int n = h.size;
  std::vector<int> label(static_cast<size_t>(n) * n, -1);
  std::vector<Segment> out;
  auto obj = [&](int i) { return h.seen[i] && h.height[i] > cfg.min_height; };
  auto dist = [&](int i, int j) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += std::pow(double(h.color[3 * i + c]) - h.color[3 * j + c], 2);
    return std::sqrt(d);
  };
  std::vector<int> stack;
  for (int start = 0; start < n * n; ++start) {
    if (!obj(start) || label[start] >= 0) continue;
    Segment s;
    const int id = static_cast<int>(out.size());
    stack = {start};
    label[start] = id;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      s.cells.push_back(i);
      const int r = i / n, c = i % n;
      const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= n || q[1] < 0 || q[1] >= n) continue;
        const int j = q[0] * n + q[1];
        if (label[j] >= 0 || !obj(j) || dist(i, j) > cfg.colour_distance) continue;
        label[j] = id;
        stack.push_back(j);
      }
    }
    for (int i : s.cells)
      for (int c = 0; c < 3; ++c) s.rgb[c] += h.color[3 * i + c] / 255.0 / s.cells.size();
    out.push_back(std::move(s));
  }
  out.erase(std::remove_if(out.begin(), out.end(), [&](const Segment& s) { return static_cast<int>(s.cells.size()) < cfg.min_cells; }),
            out.end());
  std::sort(out.begin(), out.end(), [](const Segment& a, const Segment& b) { return a.cells.size() > b.cells.size(); });
  return out;
}

FittedObject fitSegment(const Segment& s, const sim::Workspace& ws, const EstimationConfig& cfg) {
  const int n = ws.size;
  double cx = 0, cy = 0;
  int r0 = n, r1 = -1, c0 = n, c1 = -1;
  std::vector<uint8_t> in(static_cast<size_t>(n) * n, 0);
  for (int i : s.cells) {
    const int r = i / n, c = i % n;
    in[i] = 1;
    double x, y;
    sim::pixelToWorld(ws, {r, c}, x, y);
    cx += x / s.cells.size(), cy += y / s.cells.size();
    r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, c), c1 = std::max(c1, c);
  }
  FittedObject best;
  best.rgb = s.rgb;
  const int margin = 8;
  // IoU of a shape placed at (x, y, yaw) with the segment, over the segment's box plus a margin.
  auto iou = [&](const sim::ShapeGeometry& g, double x, double y, double yaw) {
    const double c = std::cos(yaw), si = std::sin(yaw);
    int both = 0, shape = 0;
    for (int r = std::max(0, r0 - margin); r <= std::min(n - 1, r1 + margin); ++r)
      for (int col = std::max(0, c0 - margin); col <= std::min(n - 1, c1 + margin); ++col) {
        double px, py;
        sim::pixelToWorld(ws, {r, col}, px, py);
        const double dx = px - x, dy = py - y;
        const bool on = inside(g.outline, c * dx + si * dy, -si * dx + c * dy);
        shape += on;
        both += on && in[r * n + col];
      }
    const int uni = shape + static_cast<int>(s.cells.size()) - both;
    return uni ? static_cast<double>(both) / uni : 0.0;
  };
  const double step = cfg.yaw_step_deg * kPi / 180;
  for (sim::ShapeType type : cfg.shapes) {
    const sim::ShapeGeometry& g = sim::shapeGeometry(type);
    const int k = symmetry(type);
    const double span = k == 0 ? step : 2 * kPi / k;
    for (double yaw = 0; yaw < span - 1e-9; yaw += step) {
      // The footprint's centroid onto the segment's.
      const double c = std::cos(yaw), si = std::sin(yaw);
      const double x = cx - (c * g.centroid[0] - si * g.centroid[1]);
      const double y = cy - (si * g.centroid[0] + c * g.centroid[1]);
      const double v = iou(g, x, y, yaw);
      if (v > best.iou) best.iou = v, best.shape = type, best.x = x, best.y = y, best.yaw = yaw;
    }
  }
  // Refine the winner: position in quarter cells, yaw in tenth steps.
  const sim::ShapeGeometry& g = sim::shapeGeometry(best.shape);
  for (double scale : {0.5, 0.25}) {
    const double d = ws.resolution * scale * 2, dy = step * scale;
    bool moved = true;
    for (int it = 0; it < 20 && moved; ++it) {
      moved = false;
      for (const auto& o : std::vector<std::array<double, 3>>{{d, 0, 0}, {-d, 0, 0}, {0, d, 0}, {0, -d, 0}, {0, 0, dy}, {0, 0, -dy}}) {
        const double v = iou(g, best.x + o[0], best.y + o[1], best.yaw + o[2]);
        if (v > best.iou + 1e-9) best.iou = v, best.x += o[0], best.y += o[1], best.yaw += o[2], moved = true;
      }
    }
  }
  best.yaw = std::remainder(best.yaw, 2 * kPi);
  return best;
}

sim::Scene estimateScene(const Heightmap& h, const sim::Workspace& ws, const EstimationConfig& cfg) {
  const std::vector<Segment> segs = segment(h, cfg);
  if (segs.empty()) throw std::runtime_error("scene estimation: nothing stands on the table");
  std::vector<FittedObject> fits;
  for (const Segment& s : segs) fits.push_back(fitSegment(s, ws, cfg));
  // The target: the colour nearest the target's (tops are shaded uniformly, so compare hue by
  // normalised colour).
  auto norm = [](const std::array<double, 3>& c) {
    const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + 1e-9;
    return std::array<double, 3>{c[0] / l, c[1] / l, c[2] / l};
  };
  const auto t = norm(cfg.target_rgb);
  size_t ti = 0;
  double td = 1e9;
  for (size_t i = 0; i < fits.size(); ++i) {
    const auto c = norm(fits[i].rgb);
    const double d = std::pow(c[0] - t[0], 2) + std::pow(c[1] - t[1], 2) + std::pow(c[2] - t[2], 2);
    if (d < td) td = d, ti = i;
  }
  std::swap(fits[0], fits[ti]);
  sim::Scene scene;
  scene.name = "perceived";
  for (const FittedObject& f : fits) {
    sim::ObjectSpec o;
    o.shape = f.shape;
    o.rgb = f.rgb;
    o.position = {f.x, f.y, sim::shapeGeometry(f.shape).half_extents[2]};
    o.rpy = {0, 0, f.yaw};
    scene.objects.push_back(o);
  }
  return scene;
}

}  // namespace robot

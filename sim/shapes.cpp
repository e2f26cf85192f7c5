#include "sim/shapes.h"

#include <cmath>
#include <mutex>

namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight = 0.045;
constexpr int kCircleSegments = 96;

const char* const kNames[kNumShapes] = {"cube",     "rect",    "half-cube",    "triangle",
                                        "cylinder", "concave", "half-cylinder"};

Polygon box(double hx, double hy) { return {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}; }

Polygon circle(double cx, double cy, double r, double a0, double a1, int segments) {
  Polygon p;
  for (int i = 0; i <= segments; ++i) {
    double a = a0 + (a1 - a0) * i / segments;
    p.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  return p;
}

// Second moments of a CCW polygon about the origin: {area, cx, cy, int x^2 dA, int y^2 dA}.
std::array<double, 5> polygonMoments(const Polygon& p) {
  double a = 0, cx = 0, cy = 0, ixx = 0, iyy = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    double c = u[0] * v[1] - v[0] * u[1];
    a += c;
    cx += (u[0] + v[0]) * c;
    cy += (u[1] + v[1]) * c;
    ixx += (u[0] * u[0] + u[0] * v[0] + v[0] * v[0]) * c;
    iyy += (u[1] * u[1] + u[1] * v[1] + v[1] * v[1]) * c;
  }
  a *= 0.5;
  return {a, cx / (6 * a), cy / (6 * a), ixx / 12, iyy / 12};
}

// Closed prism mesh: top and bottom faces from the convex parts (fans), sides from the outline.
Mesh extrude(const Polygon& outline, const std::vector<Polygon>& parts, double h) {
  Mesh m;
  const float zt = static_cast<float>(h / 2), zb = static_cast<float>(-h / 2);
  auto vertex = [&m](const Vec2& p, float z) {
    m.vertices.push_back({static_cast<float>(p[0]), static_cast<float>(p[1]), z});
    return static_cast<int>(m.vertices.size()) - 1;
  };
  for (const Polygon& part : parts) {
    std::vector<int> top, bottom;
    for (const Vec2& p : part) {
      top.push_back(vertex(p, zt));
      bottom.push_back(vertex(p, zb));
    }
    for (size_t i = 1; i + 1 < part.size(); ++i) {
      m.triangles.push_back({top[0], top[i], top[i + 1]});
      m.triangles.push_back({bottom[0], bottom[i + 1], bottom[i]});
    }
  }
  for (size_t i = 0; i < outline.size(); ++i) {
    const Vec2& u = outline[i];
    const Vec2& v = outline[(i + 1) % outline.size()];
    int a = vertex(u, zb), b = vertex(v, zb), c = vertex(v, zt), d = vertex(u, zt);
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  }
  return m;
}

ShapeGeometry build(ShapeType type) {
  ShapeGeometry g;
  g.type = type;
  g.height = kHeight;
  double exact_area = 0;
  switch (type) {
    case ShapeType::Cube:
    case ShapeType::Rect:
    case ShapeType::HalfCube: {
      double hx = type == ShapeType::HalfCube ? 0.01125 : 0.0225;
      double hy = type == ShapeType::Rect ? 0.045 : 0.0225;
      g.outline = box(hx, hy);
      g.convex_parts = {g.outline};
      g.is_box = true;
      exact_area = 4 * hx * hy;
      break;
    }
    case ShapeType::Triangle:
      g.outline = {{-0.0225, 0.0}, {0.0225, -0.045}, {0.0225, 0.045}};
      g.convex_parts = {g.outline};
      exact_area = 0.045 * 0.090 / 2;
      break;
    case ShapeType::Cylinder: {
      g.outline = circle(0, 0, 0.022, 0, 2 * kPi, kCircleSegments);
      g.outline.pop_back();
      g.convex_parts = {g.outline};
      g.is_cylinder = true;
      g.radius = 0.022;
      exact_area = kPi * 0.022 * 0.022;
      break;
    }
    case ShapeType::HalfCylinder: {
      // Half disc of radius 0.022 centred at (0, -0.011), flat side at y = -0.011.
      g.outline = circle(0, -0.011, 0.022, 0, kPi, kCircleSegments / 2);
      g.convex_parts = {g.outline};
      exact_area = kPi * 0.022 * 0.022 / 2;
      break;
    }
    case ShapeType::Concave: {
      // 0.090 x 0.045 box with a round notch in its +y face: a half disc of radius 0.0246
      // centred on the face, so 0.0492 wide there and 0.0246 deep (bottom at y = -0.0021).
      const double hx = 0.045, hy = 0.0225, r = 0.0246;
      auto arc = [&](double x) { return hy - std::sqrt(std::max(0.0, r * r - x * x)); };
      // Convex pieces: one per chord of the arc (the arc is concave from the material's
      // side, so no piece can hold two chords); the end pieces take the legs too. Rendering
      // follows the arc with 24 chords, collision with 6 (0.8 mm sag, 4x cheaper contacts).
      auto pieces = [&](int strips) {
        std::vector<double> xs;
        for (int i = 0; i <= strips; ++i) xs.push_back(-r * std::cos(kPi * i / strips));
        std::vector<Polygon> out;
        for (int i = 0; i < strips; ++i) {
          Polygon piece = {{i == 0 ? -hx : xs[i], -hy}, {i == strips - 1 ? hx : xs[i + 1], -hy}};
          if (i == strips - 1) piece.push_back({hx, hy});
          piece.push_back({xs[i + 1], arc(xs[i + 1])});
          piece.push_back({xs[i], arc(xs[i])});
          if (i == 0) piece.push_back({-hx, hy});
          out.push_back(piece);
        }
        return out;
      };
      g.convex_parts = pieces(24);
      g.collision_parts = pieces(6);
      g.outline = {{-hx, -hy}, {hx, -hy}, {hx, hy}};
      for (int i = 24; i >= 0; --i) {
        const double x = -r * std::cos(kPi * i / 24);
        g.outline.push_back({x, arc(x)});
      }
      g.outline.push_back({-hx, hy});
      exact_area = 4 * hx * hy - kPi * r * r / 2;
      break;
    }
  }
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const Vec2& p : g.outline) {
    x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
    y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
  }
  if (g.collision_parts.empty()) g.collision_parts = g.convex_parts;
  g.half_extents = {(x1 - x0) / 2, (y1 - y0) / 2, kHeight / 2};
  g.area = exact_area;
  // Mass properties from the polygonal outline (uniform density prism).
  auto mo = polygonMoments(g.outline);
  g.centroid = {mo[1], mo[2]};
  double sxx = mo[3] / mo[0] - mo[1] * mo[1];
  double syy = mo[4] / mo[0] - mo[2] * mo[2];
  double hz2 = kHeight * kHeight / 12;
  g.unit_inertia = {syy + hz2, sxx + hz2, sxx + syy};
  g.mesh = extrude(g.outline, g.convex_parts, kHeight);
  return g;
}

}  // namespace

const char* shapeName(ShapeType type) { return kNames[static_cast<int>(type)]; }

std::optional<ShapeType> parseShapeName(const std::string& name) {
  std::string n = name;
  const std::string ext = ".urdf";
  if (n.size() > ext.size() && n.compare(n.size() - ext.size(), ext.size(), ext) == 0)
    n.resize(n.size() - ext.size());
  for (int i = 0; i < kNumShapes; ++i)
    if (n == kNames[i]) return static_cast<ShapeType>(i);
  return std::nullopt;
}

std::string validShapeNames() {
  std::string s;
  for (int i = 0; i < kNumShapes; ++i) s += (i ? ", " : "") + std::string(kNames[i]);
  return s;
}

const ShapeGeometry& shapeGeometry(ShapeType type) {
  static std::once_flag once;
  static std::array<ShapeGeometry, kNumShapes> table;
  std::call_once(once, [] {
    for (int i = 0; i < kNumShapes; ++i) table[i] = build(static_cast<ShapeType>(i));
  });
  return table[static_cast<int>(type)];
}

double polygonArea(const Polygon& poly) { return polygonMoments(poly)[0]; }

}  // namespace sim

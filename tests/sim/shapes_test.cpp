#include "sim/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/renderer.h"
#include "sim/state.h"

namespace sim {
namespace {

TEST(Shapes, NamesRoundTrip) {
  for (int i = 0; i < kNumShapes; ++i) {
    const auto t = static_cast<ShapeType>(i);
    EXPECT_EQ(parseShapeName(shapeName(t)), t);
    EXPECT_EQ(parseShapeName(std::string(shapeName(t)) + ".urdf"), t);
  }
  EXPECT_FALSE(parseShapeName("sphere"));
}

TEST(Shapes, PublishedDimensions) {
  EXPECT_NEAR(shapeGeometry(ShapeType::Cube).area, 0.045 * 0.045, 1e-12);
  EXPECT_NEAR(shapeGeometry(ShapeType::Rect).area, 0.045 * 0.090, 1e-12);
  EXPECT_NEAR(shapeGeometry(ShapeType::HalfCube).area, 0.0225 * 0.045, 1e-12);
  EXPECT_NEAR(shapeGeometry(ShapeType::Triangle).area, 0.045 * 0.090 / 2, 1e-12);
  EXPECT_NEAR(shapeGeometry(ShapeType::Cylinder).area, M_PI * 0.022 * 0.022, 1e-12);
  EXPECT_NEAR(shapeGeometry(ShapeType::HalfCylinder).area, M_PI * 0.022 * 0.022 / 2, 1e-12);
  // The arch: box minus a half disc notch of radius 0.0246.
  EXPECT_NEAR(shapeGeometry(ShapeType::Concave).area, 0.09 * 0.045 - M_PI * 0.0246 * 0.0246 / 2, 1e-12);
  for (int i = 0; i < kNumShapes; ++i) {
    const auto& g = shapeGeometry(static_cast<ShapeType>(i));
    EXPECT_DOUBLE_EQ(g.height, 0.045);
    EXPECT_NEAR(g.half_extents[2], 0.0225, 1e-12);
  }
  EXPECT_NEAR(shapeGeometry(ShapeType::Concave).half_extents[0], 0.045, 1e-9);
  EXPECT_NEAR(shapeGeometry(ShapeType::HalfCylinder).half_extents[1], 0.011, 1e-9);
}

TEST(Shapes, ConvexPartsCoverTheOutline) {
  for (int i = 0; i < kNumShapes; ++i) {
    const auto& g = shapeGeometry(static_cast<ShapeType>(i));
    double sum = 0;
    for (const Polygon& p : g.convex_parts) {
      const double a = polygonArea(p);
      EXPECT_GT(a, 0) << shapeName(g.type) << ": parts must be counter-clockwise";
      sum += a;
    }
    EXPECT_NEAR(sum, polygonArea(g.outline), 1e-9) << shapeName(g.type);
  }
}

TEST(Shapes, CubeInertiaIsAUniformBlocks) {
  const auto& g = shapeGeometry(ShapeType::Cube);
  const double expect = (0.045 * 0.045 + 0.045 * 0.045) / 12;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(g.unit_inertia[k], expect, 1e-9);
  const auto& t = shapeGeometry(ShapeType::Triangle);
  EXPECT_NEAR(t.centroid[0], 0.0075, 1e-9);  // (0.0225 + 0.0225 - 0.0225) / 3
  EXPECT_NEAR(t.centroid[1], 0.0, 1e-12);
}

// The render of each shape covers its area: within 2% on average over placements (random
// sub-pixel offsets and yaws), and each single render within half a pixel along the outline.
TEST(Shapes, RenderedFootprintMatchesGeometry) {
  Renderer renderer;
  const double res = 0.002, px_area = res * res;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < kNumShapes; ++i) {
    const ShapeGeometry& g = shapeGeometry(static_cast<ShapeType>(i));
    double perimeter = 0;
    for (size_t k = 0; k < g.outline.size(); ++k) {
      const Vec2& a = g.outline[k];
      const Vec2& b = g.outline[(k + 1) % g.outline.size()];
      perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
    }
    double sum = 0;
    const int n = 32;
    for (int k = 0; k < n; ++k) {
      auto scene = std::make_shared<Scene>();
      ObjectSpec o;
      o.shape = g.type;
      o.position = {0.5 + u(rng) * res, u(rng) * res, 0.0225};
      o.rpy = {0, 0, u(rng) * 2 * M_PI};
      scene->objects = {o};
      const double pixels = renderer.render(stateFromScene(scene)).pixelCount(0);
      EXPECT_LE(std::abs(pixels - g.area / px_area), 0.5 * perimeter / res + 2) << shapeName(g.type);
      sum += pixels * px_area;
    }
    EXPECT_NEAR(sum / n / g.area, 1.0, 0.02) << shapeName(g.type);
  }
}

}  // namespace
}  // namespace sim

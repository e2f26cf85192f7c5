#include "sim/renderer.h"

#include <gtest/gtest.h>

#include "tests/sim/test_scenes.h"

namespace sim {
namespace {

using testing::object;

TEST(Renderer, HeightMaskAndColourOfACube) {
  Renderer r;
  auto sc = testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Rect, 0.6, 0.1)});
  const Observation o = r.render(stateFromScene(sc));
  ASSERT_EQ(o.size, 224);
  const Workspace ws;
  const Pixel c = worldToPixel(ws, 0.5, 0.0);
  EXPECT_EQ(o.maskAt(c.row, c.col), 1);  // the target is id 1
  EXPECT_NEAR(o.heightAt(c.row, c.col), 0.045, 1e-5);
  EXPECT_EQ(o.color[(c.row * 224 + c.col) * 3 + 2], static_cast<uint8_t>(0.7 * 255 + 0.5));
  const Pixel d = worldToPixel(ws, 0.6, 0.1);
  EXPECT_EQ(o.maskAt(d.row, d.col), 2);
  EXPECT_EQ(o.maskAt(0, 0), 0);
  EXPECT_EQ(o.heightAt(0, 0), 0.0f);
  // Row follows x: a point 0.03 m further in x than the cube is off it.
  const Pixel e = worldToPixel(ws, 0.53, 0.0);
  EXPECT_EQ(o.maskAt(e.row, e.col), 0);
}

TEST(Renderer, AStandingRectIsTallerAndNarrower) {
  Renderer r;
  // Rolled by pi/2 about x: 0.090 tall, footprint 0.045 x 0.045.
  auto sc = testing::scene({object(ShapeType::Rect, 0.5, 0.0, 0, M_PI / 2)});
  const State s = stateFromScene(sc);
  EXPECT_NEAR(s.pose(0).z, 0.045, 1e-6);
  const Observation o = r.render(s);
  const Pixel c = worldToPixel(Workspace{}, 0.5, 0.0);
  EXPECT_NEAR(o.heightAt(c.row, c.col), 0.090, 1e-5);
  // 0.045 m = 22.5 px: 22 or 23 pixel centres per side.
  EXPECT_GE(o.pixelCount(0), 22 * 22);
  EXPECT_LE(o.pixelCount(0), 23 * 23);
}

TEST(Renderer, HigherSurfaceWins) {
  // Two objects overlapping in plan view (a rect standing above a cube's footprint is not
  // physical, but the z-buffer must keep the higher surface).
  Renderer r;
  auto sc = testing::scene({object(ShapeType::Cube, 0.5, 0.0), object(ShapeType::Rect, 0.5, 0.0, 0, M_PI / 2)});
  const Observation o = r.render(stateFromScene(sc));
  const Pixel c = worldToPixel(Workspace{}, 0.5, 0.0);
  EXPECT_EQ(o.maskAt(c.row, c.col), 2);
}

}  // namespace
}  // namespace sim

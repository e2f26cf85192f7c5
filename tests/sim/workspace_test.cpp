#include "sim/workspace.h"

#include <gtest/gtest.h>

namespace sim {
namespace {

TEST(Workspace, PixelWorldPixelRoundTrip) {
  const Workspace ws;
  EXPECT_EQ(ws.size, static_cast<int>((ws.x_max - ws.x_min) / ws.resolution + 0.5));
  for (int r = 0; r < ws.size; ++r)
    for (int c = 0; c < ws.size; ++c) {
      double x, y;
      pixelToWorld(ws, {r, c}, x, y);
      EXPECT_TRUE(ws.contains(x, y));
      EXPECT_EQ(worldToPixel(ws, x, y), (Pixel{r, c}));
    }
}

TEST(Workspace, RowFollowsXColumnFollowsY) {
  const Workspace ws;
  EXPECT_EQ(worldToPixel(ws, 0.276 + 0.0001, -0.224 + 0.0001), (Pixel{0, 0}));
  EXPECT_EQ(worldToPixel(ws, 0.5001, -0.224 + 0.0001).row, 112);
  EXPECT_EQ(worldToPixel(ws, 0.276 + 0.0001, 0.0001).col, 112);
  EXPECT_EQ(worldToPixel(ws, 0.724 - 0.0001, 0.224 - 0.0001), (Pixel{223, 223}));
  EXPECT_FALSE(inImage(ws, worldToPixel(ws, 0.8, 0.0)));
  double x, y;
  pixelToWorld(ws, {10, 20}, x, y);
  EXPECT_NEAR(x, 0.276 + 10.5 * 0.002, 1e-12);
  EXPECT_NEAR(y, -0.224 + 20.5 * 0.002, 1e-12);
}

}  // namespace
}  // namespace sim

#include "engine/push_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/renderer.h"
#include "tests/sim/test_scenes.h"
#include "tests/test_paths.h"

namespace engine {
namespace {

using sim::testing::object;

TEST(PushSampler, ALoneCubeGetsItsFourFacesAndFourCorners) {
  const sim::Workspace ws;
  auto scene = sim::testing::scene({object(sim::ShapeType::Cube, 0.5, 0.0)});
  const sim::Observation obs = sim::Renderer(ws).render(sim::stateFromScene(scene));
  const auto pushes = samplePushes(obs, ws, 7);
  ASSERT_EQ(pushes.size(), 8u);  // 4 principal directions + 4 diagonals (0.785 > 0.75 rad)
  for (const PushCandidate& p : pushes) {
    EXPECT_EQ(p.object, 0);
    const double dx = p.push.x1 - p.push.x0, dy = p.push.y1 - p.push.y0;
    EXPECT_NEAR(std::hypot(dx, dy), 0.10, 1e-9);
    // Aimed at the centre: the line of motion passes within a pixel of it.
    const double cross = std::abs((0.5 - p.push.x0) * dy - (0.0 - p.push.y0) * dx) / 0.10;
    EXPECT_LT(cross, 0.002);
    // The tip (radius 0.015) starts clear of the cube (half size 0.0225), but not far.
    const double gx = std::max(std::abs(p.push.x0 - 0.5) - 0.0225, 0.0);
    const double gy = std::max(std::abs(p.push.y0) - 0.0225, 0.0);
    EXPECT_GT(std::hypot(gx, gy), 0.015);
    EXPECT_LT(std::hypot(gx, gy), 0.015 + 0.03);
  }
  std::set<int> angles;
  for (const PushCandidate& p : pushes) angles.insert(static_cast<int>(std::lround(p.angle / (M_PI / 4))) & 7);
  EXPECT_EQ(angles.size(), 8u);
}

TEST(PushSampler, DeterministicForASeedAndShuffled) {
  const sim::Workspace ws;
  const std::string dir = testing_paths::sourceDir() + "/data/cases";
  sim::World w;
  const sim::State s = w.load(std::make_shared<const sim::Scene>(sim::loadScene(dir + "/case004.txt")));
  const sim::Observation obs = sim::Renderer(ws).render(s);
  const auto a = samplePushes(obs, ws, 3), b = samplePushes(obs, ws, 3), c = samplePushes(obs, ws, 4);
  ASSERT_GT(a.size(), 10u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  bool same_order = true;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].push.x0, b[i].push.x0);
    EXPECT_EQ(a[i].push.y1, b[i].push.y1);
    same_order = same_order && a[i].push.x0 == c[i].push.x0 && a[i].push.y0 == c[i].push.y0;
  }
  EXPECT_FALSE(same_order);
}

// Every start is free for the physical tip and far enough from the border, on every
// published hard case (and the shipped cases when those are absent). (In tight clutter the
// target itself often has no free start: its neighbours are what gets pushed.)
TEST(PushSampler, StartsAreFreeForTheTipAndInsideTheBorder) {
  const sim::Workspace ws;
  std::string dir = testing_paths::sharedCases("hard");
  if (dir.empty()) dir = testing_paths::sourceDir() + "/data/cases";
  sim::World w;
  sim::Renderer r(ws);
  for (const std::string& f : sim::listCaseFiles(dir)) {
    const sim::State s = w.load(std::make_shared<const sim::Scene>(sim::loadScene(f)));
    const auto pushes = samplePushes(r.render(s), ws, 1);
    EXPECT_GE(pushes.size(), 4u) << f;
    for (const PushCandidate& p : pushes) {
      EXPECT_FALSE(w.tipBlocked(p.push.x0, p.push.y0)) << f;
      EXPECT_GE(p.start.row, 15);
      EXPECT_LT(p.start.row, 224 - 15);
      EXPECT_GE(p.start.col, 15);
      EXPECT_LT(p.start.col, 224 - 15);
    }
  }
}

TEST(PushSampler, TinyObjectsAreSkipped) {
  const sim::Workspace ws;
  auto scene = sim::testing::scene({object(sim::ShapeType::Cube, 0.5, 0.0)});
  const sim::Observation obs = sim::Renderer(ws).render(sim::stateFromScene(scene));
  PushSamplerConfig cfg;
  cfg.min_object_pixels = 1000;  // the cube shows about 506
  EXPECT_TRUE(samplePushes(obs, ws, 1, cfg).empty());
}

}  // namespace
}  // namespace engine

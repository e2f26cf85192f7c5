// The simulated D455 and the heightmap from its RGB-D frames, against the simulator's own
// top-down renders of the same states.
#include "robot/perception.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "robot/camera.h"
#include "robot/scene_estimation.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/test_paths.h"

namespace robot {
namespace {

struct Compared {
  double median_error = 0;  // m, over cells the top-down render shows an object on
  double recall = 0;        // render's object cells (above 1 cm) the camera's map has too
  double precision = 0;     // camera's object cells within one cell of a render's object cell
};

Compared compare(const sim::State& s, const CameraPose& pose, double noise) {
  const sim::Workspace ws;
  SimCamera cam(Intrinsics{}, pose, [&] { return s; }, noise, 0.0, 3);
  Heightmap h = heightmapFromRgbd(cam.capture(), pose, ws);
  fillHoles(h);
  const sim::Observation o = sim::Renderer(ws).render(s);
  // A cell takes the highest point that falls anywhere in it, so the camera's objects reach
  // one cell further than the render's (whose cells count by their centres).
  std::vector<double> err;
  const int n = o.size;
  int a_n = 0, a_hit = 0, b_n = 0, b_near = 0;
  auto objAt = [&](int r, int c) { return r >= 0 && r < n && c >= 0 && c < n && o.height[r * n + c] > 0.01; };
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const size_t i = static_cast<size_t>(r) * n + c;
      const bool a = o.height[i] > 0.01, b = h.height[i] > 0.01;
      a_n += a, a_hit += a && b;
      if (b) {
        ++b_n;
        bool near = false;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) near = near || objAt(r + dr, c + dc);
        b_near += near;
      }
      if (o.mask[i]) err.push_back(std::abs(h.height[i] - o.height[i]));
    }
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  return {err[err.size() / 2], static_cast<double>(a_hit) / a_n, static_cast<double>(b_near) / b_n};
}

TEST(Perception, TheCamerasHeightmapMatchesTheTopDownRender) {
  const std::string dir = testing_paths::sharedCases("hard");
  if (dir.empty()) GTEST_SKIP() << "../shared/cases is not beside the checkout";
  for (const char* name : {"test01.txt", "test09.txt"}) {
    auto scene = std::make_shared<const sim::Scene>(sim::loadScene(dir + "/" + name));
    sim::World w;
    const sim::State s = w.load(scene);
    // Straight down from 0.75 m, and tilted from the side.
    const Compared down = compare(s, CameraPose::lookAt({0.5, 0.0, 0.75}, {0.5, 0.0, 0.0}), 0.0);
    EXPECT_LT(down.median_error, 0.0015) << name;
    EXPECT_GT(down.recall, 0.99) << name;
    EXPECT_GT(down.precision, 0.99) << name;
    const Compared tilted = compare(s, CameraPose::lookAt({0.25, 0.15, 0.70}, {0.5, 0.0, 0.0}), 0.0005);
    EXPECT_LT(tilted.median_error, 0.002) << name;
    EXPECT_GT(tilted.recall, 0.98) << name;
    // From the side, the narrow gaps between blocks are hidden behind their tops; filled from
    // their seen neighbours they read as object (a single cube is exact to one cell).
    EXPECT_GT(tilted.precision, 0.92) << name;
  }
}

TEST(Perception, BadFramesAreRefused) {
  RgbdFrame f;
  f.intrinsics.width = 4;
  f.intrinsics.height = 2;
  f.depth.assign(8, 500);
  f.color.assign(10, 0);
  EXPECT_THROW(heightmapFromRgbd(f, CameraPose{}, sim::Workspace{}), std::invalid_argument);
  Intrinsics k;
  k.fx = 0;
  EXPECT_THROW(SimCamera(k, CameraPose{}, [] { return sim::State(); }), std::invalid_argument);
}

}  // namespace
}  // namespace robot

namespace robot {
namespace {

double yawOf(const sim::Pose& p) {
  return std::atan2(2 * (p.qw * p.qz + p.qx * p.qy), 1 - 2 * (p.qy * p.qy + p.qz * p.qz));
}

TEST(Perception, PosesOfThePublishedCasesFromSimulatedCameraImages) {
  const std::string dir = testing_paths::sharedCases("hard");
  if (dir.empty()) GTEST_SKIP() << "../shared/cases is not beside the checkout";
  const sim::Workspace ws;
  const CameraPose pose = CameraPose::lookAt({0.45, 0.05, 0.75}, {0.5, 0.0, 0.0});
  std::vector<double> pos_err, yaw_err;
  int targets = 0, cases = 0, shapes_right = 0, objects = 0;
  for (const std::string& f : sim::listCaseFiles(dir)) {
    auto scene = std::make_shared<const sim::Scene>(sim::loadScene(f));
    sim::World w;
    const sim::State s = w.load(scene);
    SimCamera cam(Intrinsics{}, pose, [&] { return s; }, 0.0005, 0.001, 11);
    Heightmap h = heightmapFromRgbd(cam.capture(), pose, ws);
    fillHoles(h);
    const sim::Scene est = estimateScene(h, ws);
    ++cases;
    for (int i = 0; i < s.numObjects(); ++i) {
      const sim::Pose p = s.pose(i);
      size_t best = 0;
      double bd = 1e9;
      for (size_t k = 0; k < est.objects.size(); ++k) {
        const double d = std::hypot(est.objects[k].position[0] - p.x, est.objects[k].position[1] - p.y);
        if (d < bd) bd = d, best = k;
      }
      ++objects;
      pos_err.push_back(bd);
      yaw_err.push_back(yawError(scene->objects[i].shape, yawOf(p), est.objects[best].rpy[2]) * 180 / M_PI);
      shapes_right += est.objects[best].shape == scene->objects[i].shape;
      if (i == 0) targets += best == 0;
    }
  }
  ASSERT_EQ(cases, 22);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double mp = median(pos_err), my = median(yaw_err);
  std::printf("pose estimation on 22 cases, %d objects: median position error %.2f mm, yaw %.2f deg; "
              "%d shapes right; target found in %d\n", objects, 1e3 * mp, my, shapes_right, targets);
  EXPECT_LE(mp, 0.003);
  EXPECT_LE(my, 3.0);
  EXPECT_GE(targets, 21);
}

}  // namespace
}  // namespace robot

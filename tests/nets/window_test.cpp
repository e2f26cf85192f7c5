// nets.window: the GPN sees only a window of each rotated frame around the target. With the
// shipped GPN on the published hard cases, its grasp values stay within 0.02 of the whole
// frame's; a batch whose target does not fit runs in the whole frame and gives exactly its
// results.
#include <gtest/gtest.h>

#include <cmath>

#include "experiments/config.h"
#include "nets/network.h"
#include "nets/torch_evaluator.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/test_paths.h"

namespace nets {
namespace {

TEST(GraspWindow, TheWindowAroundTheTargetGivesTheWholeFramesValues) {
  const std::string hard = testing_paths::sharedCases("hard");
  if (hard.empty()) GTEST_SKIP() << "the published cases are not beside the checkout";
  auto gpn = std::make_shared<Network>(Network::load(testing_paths::sourceDir() + "/data/models/gpn.pt"));
  const experiments::Config cfg = experiments::loadConfig("", {});
  sim::World world(cfg.sim);
  const sim::Renderer renderer(cfg.sim.workspace);
  std::vector<GraspQuery> qs;
  for (const char* c : {"test01", "test09", "test17"}) {
    const sim::State st = world.load(std::make_shared<const sim::Scene>(sim::loadScene(hard + "/" + c + ".txt", cfg.sim.workspace)));
    qs.push_back({std::make_shared<const sim::Observation>(renderer.render(st)), qs.size() == 1});
  }
  TorchEvalConfig whole;
  whole.window = 0;
  whole.gating = false;  // the hard cases' targets are gated to zero before a push: compare the raw values
  TorchEvalConfig w160 = whole, w96 = whole;
  w160.window = 160;
  w96.window = 96;  // too small for the finger check's reach around these targets
  TorchEvaluator a(gpn, nullptr, whole), b(gpn, nullptr, w160), c(gpn, nullptr, w96);
  const auto ra = a.evaluateGrasps(qs), rb = b.evaluateGrasps(qs), rc = c.evaluateGrasps(qs);
  const auto windowed = [](const TorchEvaluator& e) { return e.graspProfile().back(); };
  EXPECT_EQ(windowed(a).second, 0.0);
  EXPECT_EQ(windowed(b).second, static_cast<double>(qs.size()));
  EXPECT_EQ(windowed(c).second, 0.0);
  double largest = 0;
  for (size_t i = 0; i < qs.size(); ++i) {
    EXPECT_GT(ra[i].value, 0.01f) << i;
    EXPECT_NEAR(ra[i].value, rb[i].value, 0.02) << i;
    largest = std::max(largest, static_cast<double>(std::abs(ra[i].value - rb[i].value)));
    EXPECT_EQ(ra[i].value, rc[i].value) << i;
    EXPECT_EQ(ra[i].row, rc[i].row) << i;
    EXPECT_EQ(ra[i].angle, rc[i].angle) << i;
  }
  // The whole map, from the window's frames: the same on the target, zero off it.
  ASSERT_EQ(ra[1].map.size(), rb[1].map.size());
  const int n = qs[1].obs->size;
  for (size_t j = 0; j < ra[1].map.size(); ++j) {
    ASSERT_NEAR(ra[1].map[j], rb[1].map[j], 0.03) << j;
    if (qs[1].obs->mask[j % (n * n)] != 1) {
      ASSERT_EQ(rb[1].map[j], 0.0f) << j;
    }
  }
  std::printf("largest difference of the best value: %.4f\n", largest);
}

}  // namespace
}  // namespace nets

// Checkpoints written on the CUDA host (LibTorch 2.11) load in this build and give the outputs
// the host computed (CPU, fp32) on the same observation, within 1e-4. The fixture is made by
// scripts/host-train-gpn.sh (data/models/gpn.pt, tests/nets/data/host_ppn.pt and
// tests/nets/data/host_prediction.json); regenerate all three together.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "experiments/prediction.h"
#include "nets/network.h"
#include "sim/renderer.h"
#include "tests/test_paths.h"

namespace experiments {
namespace {

TEST(CrossVersion, HostCheckpointsGiveTheHostOutputs) {
  const std::string hard = testing_paths::sharedCases("hard");
  if (hard.empty()) GTEST_SKIP() << "the published cases are not beside the checkout";
  const std::string src = testing_paths::sourceDir();
  const std::string ref_file = src + "/tests/nets/data/host_prediction.json";
  std::ifstream in(ref_file);
  ASSERT_TRUE(in) << ref_file;
  const Prediction ref = Prediction::fromJson(nlohmann::json::parse(in), ref_file);
  auto gpn = std::make_shared<nets::Network>(nets::Network::load(src + "/data/models/gpn.pt"));
  auto ppn = std::make_shared<nets::Network>(nets::Network::load(src + "/tests/nets/data/host_ppn.pt"));
  for (const auto* n : {gpn.get(), ppn.get()}) EXPECT_EQ(n->writtenBy().rfind("2.", 0), 0u) << n->writtenBy();

  const Config cfg = loadConfig("", {});
  sim::World world(cfg.sim);
  const sim::State st = world.load(std::make_shared<const sim::Scene>(sim::loadScene(hard + "/test04.txt", cfg.sim.workspace)));
  const auto obs = std::make_shared<const sim::Observation>(sim::Renderer(cfg.sim.workspace).render(st));
  ASSERT_EQ(observationHash(*obs), ref.observation_hash) << "the rendered input differs from the host's";
  nets::TorchEvalConfig tc;
  tc.gating = ref.gating;
  tc.window = ref.window;
  tc.clip_pushes = ref.clipped;
  nets::TorchEvaluator ev(gpn, ppn, tc);
  const Prediction got = predict(ev, obs, true, true, cfg);

  ASSERT_TRUE(ref.has_grasp);
  ASSERT_EQ(got.angle_max.size(), ref.angle_max.size());
  for (size_t a = 0; a < ref.angle_max.size(); ++a) EXPECT_NEAR(got.angle_max[a], ref.angle_max[a], 1e-4) << "angle " << a;
  ASSERT_EQ(got.grasp_samples.size(), ref.grasp_samples.size());
  double worst = 0;
  for (size_t i = 0; i < ref.grasp_samples.size(); ++i) {
    ASSERT_EQ(got.grasp_samples[i].row, ref.grasp_samples[i].row);
    EXPECT_NEAR(got.grasp_samples[i].value, ref.grasp_samples[i].value, 1e-4) << "sample " << i;
    worst = std::max(worst, std::abs(double(got.grasp_samples[i].value) - ref.grasp_samples[i].value));
  }
  ASSERT_EQ(got.push_values.size(), ref.push_values.size());
  ASSERT_FALSE(ref.push_values.empty());
  for (size_t i = 0; i < ref.push_values.size(); ++i) {
    EXPECT_NEAR(got.push_values[i], ref.push_values[i], 1e-4) << "push " << i;
    worst = std::max(worst, std::abs(double(got.push_values[i]) - ref.push_values[i]));
  }
  std::printf("largest difference from the host's outputs: %.2g\n", worst);
}

// The shipped PPN (`--ppn shipped`, written on the host by LibTorch 2.x) loads here with its
// metadata, and values the pushes of a published case within [0, eta], not all alike.
TEST(CrossVersion, TheShippedPpnLoadsAndValuesPushes) {
  const std::string hard = testing_paths::sharedCases("hard");
  if (hard.empty()) GTEST_SKIP() << "the published cases are not beside the checkout";
  const std::string src = testing_paths::sourceDir();
  auto ppn = std::make_shared<nets::Network>(nets::Network::load(src + "/data/models/ppn.pt"));
  EXPECT_EQ(ppn->spec().kind, "ppn");
  EXPECT_EQ(ppn->spec().depth, 34);
  EXPECT_EQ(ppn->spec().channels, 2);
  EXPECT_EQ(ppn->writtenBy().rfind("2.", 0), 0u) << ppn->writtenBy();
  EXPECT_NE(ppn->command().find("train ppn"), std::string::npos) << ppn->command();
  auto gpn = std::make_shared<nets::Network>(nets::Network::load(src + "/data/models/gpn.pt"));
  const Config cfg = loadConfig("", {});
  sim::World world(cfg.sim);
  const sim::State st = world.load(std::make_shared<const sim::Scene>(sim::loadScene(hard + "/test04.txt", cfg.sim.workspace)));
  const auto obs = std::make_shared<const sim::Observation>(sim::Renderer(cfg.sim.workspace).render(st));
  nets::TorchEvaluator ev(gpn, ppn, nets::TorchEvalConfig{});
  const Prediction got = predict(ev, obs, true, true, cfg);
  ASSERT_GT(got.push_values.size(), 3u);
  const auto [lo, hi] = std::minmax_element(got.push_values.begin(), got.push_values.end());
  EXPECT_GE(*lo, 0.0);
  EXPECT_LE(*hi, cfg.search.eta + 1e-6);
  EXPECT_GT(*hi - *lo, 1e-4) << "every push got the same value";
}

TEST(CrossVersion, ABadPredictionFileNamesTheField) {
  try {
    Prediction::fromJson(nlohmann::json{{"observation_hash", "1"}, {"gating", true}, {"clipped", true}}, "x.json");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.json: missing field 'device'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace experiments

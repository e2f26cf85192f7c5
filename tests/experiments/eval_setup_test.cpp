#include "experiments/eval_setup.h"

#include <gtest/gtest.h>

#include <future>

#include "nets/torch_info.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "tests/test_paths.h"

namespace experiments {
namespace {

TEST(EvalSetup, DevicesAreResolvedAndCheckedByName) {
  EvalOptions o;
  o.device = "cuda:1";
  EXPECT_EQ(resolveDevices(o), (std::vector<std::string>{"cuda:1"}));
  o.devices = {"cpu", "cpu"};  // two logical devices on one
  EXPECT_EQ(resolveDevices(o), (std::vector<std::string>{"cpu", "cpu"}));
  o.devices = {"all"};
  const int gpus = nets::torchCudaDevices();
  const std::vector<std::string> all = resolveDevices(o);
  if (gpus == 0) {
    EXPECT_EQ(all, (std::vector<std::string>{"cpu"}));  // the CPU as the fallback
  } else {
    ASSERT_EQ(static_cast<int>(all.size()), gpus);
    EXPECT_EQ(all.back(), "cuda:" + std::to_string(gpus - 1));
  }
  for (const char* bad : {"gpu0", "cuda:x", "cuda:", "cuda:12345678"}) {
    o.devices = {"cpu", bad};
    try {
      resolveDevices(o);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

// Two logical devices (both the CPU): one replica and server thread each on one shared queue.
// Both take batches, and every caller gets what one replica alone computes.
TEST(EvalSetup, ReplicasOnTwoLogicalDevicesShareTheQueue) {
  Config cfg;
  cfg.server.max_batch = 2;
  EvalOptions o;
  o.ppn = testing_paths::sourceDir() + "/tests/nets/data/host_ppn.pt";
  o.server = "on";
  o.devices = {"cpu", "cpu"};
  EvalStack stack(cfg, o);
  EXPECT_EQ(stack.replicaDevices(), (std::vector<std::string>{"cpu", "cpu"}));
  ASSERT_NE(stack.server(), nullptr);
  // The grasp side is the stand-in: answered directly, not queued behind the network.
  EXPECT_NE(static_cast<void*>(&stack.gpn()), static_cast<void*>(stack.server()));
  EXPECT_EQ(static_cast<void*>(&stack.ppn()), static_cast<void*>(stack.server()));

  const sim::State s = sim::stateFromScene(std::make_shared<const sim::Scene>(
      sim::loadScene(testing_paths::sourceDir() + "/data/cases/case002.txt")));
  const auto obs = std::make_shared<const sim::Observation>(sim::Renderer().render(s));
  std::vector<nets::PushQuery> qs;
  for (int i = 0; i < 12; ++i) qs.push_back({obs, {{100 + 3 * i, 90 + 2 * i, 0.4 * i}}});
  std::vector<std::future<std::vector<float>>> fs;
  for (const auto& q : qs) fs.push_back(stack.ppn().submitPushes(q));
  std::vector<std::vector<float>> got;
  for (auto& f : fs) got.push_back(f.get());

  nets::TorchEvalConfig tc = torchEvalConfig(cfg);
  tc.eta = cfg.search.eta;
  nets::TorchEvaluator one(nullptr, std::make_shared<nets::Network>(nets::Network::load(o.ppn)), tc);
  for (size_t i = 0; i < qs.size(); ++i) {
    const std::vector<float> want = one.evaluatePushes({qs[i]}).front();
    ASSERT_EQ(got[i].size(), want.size());
    EXPECT_NEAR(got[i][0], want[0], 1e-5) << i;
  }
  const nets::ServerStats st = stack.server()->stats();
  ASSERT_EQ(st.backend_batches.size(), 2u);
  EXPECT_EQ(st.backend_batches[0] + st.backend_batches[1], st.batches);
  EXPECT_GE(st.batches, 6u);  // at most 2 queries a batch
  EXPECT_GT(st.backend_batches[0], 0u);
  EXPECT_GT(st.backend_batches[1], 0u);
}

TEST(EvalSetup, SeveralDevicesNeedTheServer) {
  Config cfg;
  EvalOptions o;
  o.ppn = testing_paths::sourceDir() + "/tests/nets/data/host_ppn.pt";
  o.server = "off";
  o.devices = {"cpu", "cpu"};
  EXPECT_THROW(EvalStack(cfg, o), std::invalid_argument);
  o.ppn = "constant";
  o.server = "on";
  o.devices = {"cpu", "cuda:0"};
  EXPECT_THROW(EvalStack(cfg, o), std::invalid_argument);  // the stand-ins run on the CPU
}

}  // namespace
}  // namespace experiments

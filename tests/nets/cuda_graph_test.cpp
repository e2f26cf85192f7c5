// On a CUDA device: grasp calls replayed from captured graphs (nets.cuda_graphs, the whole
// device part of a call: rotation, network, gating) give what eager passes give, for every
// bucketed batch size, in the window and in the whole frame. Skipped without CUDA.
#include <gtest/gtest.h>

#include <thread>

#include "experiments/config.h"
#include "nets/network.h"
#include "nets/torch_evaluator.h"
#include "nets/torch_info.h"
#include "sim/case_generator.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/test_paths.h"

namespace nets {
namespace {

TEST(CudaGraphs, CapturedGraspPassesGiveTheEagerResults) {
  if (torchCudaDevices() == 0) GTEST_SKIP() << "no CUDA device";
  auto gpn = std::make_shared<Network>(Network::load(testing_paths::sourceDir() + "/data/models/gpn.pt"));
  const experiments::Config cfg = experiments::loadConfig("", {});
  sim::World world(cfg.sim);
  const sim::Renderer renderer(cfg.sim.workspace);
  std::vector<GraspQuery> qs;
  for (int i = 0; i < 7; ++i) {
    world.load(std::make_shared<const sim::Scene>(sim::generateCase(cfg.seed, i, cfg.cases, cfg.sim).scene));
    qs.push_back({std::make_shared<const sim::Observation>(renderer.render(world.state())), i == 2});
  }
  // The composed path's whole grasp calls as graphs (image_kernels 0, and the heightmap check
  // of the default 1), and the kernel path's forward graphs (the default on CUDA).
  for (int kernels : {0, 1})
  for (const char* check : {"published", "heightmap"})
    for (int window : {160, 0}) {
      if (kernels == 1 && std::string(check) == "heightmap") continue;
      TorchEvalConfig eager = experiments::torchEvalConfig(cfg);
      eager.device = "cuda";
      eager.image_kernels = kernels;
      eager.finger_check = check;
      eager.window = window;
      eager.cuda_graphs = false;
      TorchEvalConfig graphs = eager;
      graphs.cuda_graphs = true;
      TorchEvaluator a(gpn, nullptr, eager), b(gpn, nullptr, graphs);
      b.warmup(8);
      // 1, 3 and 7 states (the last padded to a pass of 8), twice: the second time the
      // padding states hold the first call's inputs.
      for (int round = 0; round < 2; ++round)
        for (size_t count : {1u, 3u, 7u}) {
          const std::vector<GraspQuery> batch(qs.begin(), qs.begin() + count);
          const auto ra = a.evaluateGrasps(batch), rb = b.evaluateGrasps(batch);
          for (size_t i = 0; i < count; ++i) {
            const std::string where = "kernels " + std::to_string(kernels) + " " + std::string(check) + " window " + std::to_string(window) + " state " + std::to_string(i);
            EXPECT_NEAR(ra[i].value, rb[i].value, 1e-4) << where;
            if (ra[i].value > 1e-3) {
              EXPECT_EQ(ra[i].angle, rb[i].angle) << where;
              EXPECT_EQ(ra[i].row, rb[i].row) << where;
              EXPECT_EQ(ra[i].col, rb[i].col) << where;
            }
            ASSERT_EQ(ra[i].map.size(), rb[i].map.size()) << where;
            for (size_t j = 0; j < ra[i].map.size(); ++j) ASSERT_NEAR(ra[i].map[j], rb[i].map[j], 1e-4) << where << " pixel " << j;
          }
        }
    }
}

// nets.own_stream: two replicas, each on a stream of its own and with its graphs, called from
// two threads at once (as two server threads call them), give the default stream's results,
// grasps (prepared queries and not) and pushes alike.
TEST(CudaStreams, ReplicasOnTheirOwnStreamsGiveTheDefaultStreamsResults) {
  if (torchCudaDevices() == 0) GTEST_SKIP() << "no CUDA device";
  auto gpn = std::make_shared<Network>(Network::load(testing_paths::sourceDir() + "/data/models/gpn.pt"));
  auto ppn = std::make_shared<Network>(Network::load(testing_paths::sourceDir() + "/data/models/ppn.pt"));
  const experiments::Config cfg = experiments::loadConfig("", {});
  sim::World world(cfg.sim);
  const sim::Renderer renderer(cfg.sim.workspace);
  std::vector<GraspQuery> qs;
  std::vector<PushQuery> ps;
  for (int i = 0; i < 6; ++i) {
    world.load(std::make_shared<const sim::Scene>(sim::generateCase(cfg.seed, i, cfg.cases, cfg.sim).scene));
    auto obs = std::make_shared<const sim::Observation>(renderer.render(world.state()));
    qs.push_back({obs, false});
    ps.push_back({obs, {{30, 40, 0.0}, {100, 100, 1.0 + i}, {150, 60, -2.0}}});
  }
  TorchEvalConfig plain = experiments::torchEvalConfig(cfg);
  plain.device = "cuda";
  TorchEvalConfig own = plain;
  own.own_stream = true;
  TorchEvaluator ref(gpn, ppn, plain), r1(gpn, ppn, own), r2(gpn, ppn, own);
  EXPECT_NE(r1.name().find("own-stream"), std::string::npos) << r1.name();
  EXPECT_EQ(ref.name().find("own-stream"), std::string::npos) << ref.name();
  for (TorchEvaluator* e : {&ref, &r1, &r2}) e->warmup(8);
  const auto want = ref.evaluateGrasps(qs);
  const auto want_p = ref.evaluatePushes(ps);
  std::vector<std::string> errors[2];
  auto serve = [&](TorchEvaluator& e, std::vector<std::string>& err) {
    for (int round = 0; round < 20; ++round) {
      const size_t count = 1 + round % qs.size();
      std::vector<GraspQuery> batch(qs.begin(), qs.begin() + count);
      if (round % 2) for (GraspQuery& q : batch) e.prepareGrasp(q);
      const auto got = e.evaluateGrasps(batch);
      for (size_t i = 0; i < count; ++i)
        if (std::abs(got[i].value - want[i].value) > 1e-4 || got[i].row != want[i].row || got[i].col != want[i].col)
          err.push_back("round " + std::to_string(round) + " state " + std::to_string(i) + ": " +
                        std::to_string(got[i].value) + " against " + std::to_string(want[i].value));
      const auto got_p = e.evaluatePushes(ps);
      for (size_t i = 0; i < ps.size(); ++i)
        for (size_t u = 0; u < ps[i].pushes.size(); ++u)
          if (std::abs(got_p[i][u] - want_p[i][u]) > 1e-4)
            err.push_back("round " + std::to_string(round) + " push " + std::to_string(i) + "." + std::to_string(u));
    }
  };
  std::thread a([&] { serve(r1, errors[0]); }), b([&] { serve(r2, errors[1]); });
  a.join();
  b.join();
  for (const auto& err : errors) EXPECT_TRUE(err.empty()) << err.size() << " mismatches, the first: " << err.front();
}

}  // namespace
}  // namespace nets

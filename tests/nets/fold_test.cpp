// The batch norms folded into their convolutions for reduced-precision passes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "nets/network_impl.h"
#include "nets/torch_evaluator.h"
#include "sim/case_generator.h"
#include "sim/random_push.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/test_paths.h"

namespace nets {
namespace {

// The fold of head.b1 into head.c1 as the evaluator's passes use it, computed here in double:
// the folded weights and bias.
std::pair<torch::Tensor, torch::Tensor> expectedFold(const detail::HeadImpl& h) {
  const auto& bn = *h.b1;
  const torch::Tensor g = bn.weight.to(torch::kFloat64) / torch::sqrt(bn.running_var.to(torch::kFloat64) + bn.options.eps());
  const torch::Tensor cb = h.c1->bias.defined() ? h.c1->bias.to(torch::kFloat64) : torch::zeros_like(g);
  return {h.c1->weight.to(torch::kFloat64) * g.view({-1, 1, 1, 1}),
          (cb - bn.running_mean.to(torch::kFloat64)) * g + bn.bias.to(torch::kFloat64)};
}

// The shipped GPN's head holds running variances above fp16's largest value (65504). Folded
// from fp16 buffers those channels lost their weights and their biases moved by up to about 1
// (every trained GPN ran that way in fp16 on the CUDA host until session 38). Prepared for
// fp16, the folds come from the fp32 buffers: finite, and the fp32 fold rounded to fp16.
TEST(Fold, ReducedPrecisionFoldsComeFromTheFp32Buffers) {
  Network n = Network::load(testing_paths::sourceDir() + "/data/models/gpn_l3.pt");
  detail::NetImpl& net = *n.impl().net;
  const detail::HeadImpl& head = *net.head;
  ASSERT_GT(head.b1->running_var.max().item<double>(), 65504.0) << "the checkpoint no longer tests the fp16 range";
  const auto [want_w, want] = expectedFold(head);
  for (int pass = 0; pass < 2; ++pass) {  // prepared twice: the second fold is the same
    net.prepareForInference(torch::kCPU, torch::kHalf, false);
    ASSERT_EQ(head.f1.b.scalar_type(), torch::kHalf);
    EXPECT_EQ(head.c1->weight.scalar_type(), torch::kHalf);
    EXPECT_EQ(head.b1->running_var.scalar_type(), torch::kFloat32) << "the buffers must stay fp32";
    const torch::Tensor b = head.f1.b.to(torch::kFloat64), w = head.f1.w.to(torch::kFloat64);
    EXPECT_TRUE(torch::isfinite(b).all().item<bool>());
    EXPECT_TRUE(torch::isfinite(w).all().item<bool>());
    EXPECT_LT((b - want).abs().max().item<double>(), 1e-2) << "pass " << pass;
    EXPECT_LT((w - want_w).abs().max().item<double>(), 1e-3 + 1e-3 * want_w.abs().max().item<double>()) << "pass " << pass;
  }
  // In fp32 the fold is the double one within fp32 rounding.
  Network m = Network::load(testing_paths::sourceDir() + "/data/models/gpn_l3.pt");
  m.impl().net->prepareForInference(torch::kCPU, torch::kFloat32, false);
  EXPECT_LT((m.impl().net->head->f1.b.to(torch::kFloat64) - want).abs().max().item<double>(), 1e-5);
}

// On CUDA the shipped GPN in fp16 rates generated states as in fp32 (before session 38 its fp16
// values were up to 0.2 lower: the host's Table I saw 0.73 where fp32 gives 0.92).
TEST(Fold, TheShippedGpnInFp16RatesStatesAsInFp32OnCuda) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no GPU";
  const std::string path = testing_paths::sourceDir() + "/data/models/gpn_l3.pt";
  TorchEvalConfig a, b;
  a.device = b.device = "cuda";
  b.precision = "fp16";
  TorchEvaluator e32(std::make_shared<Network>(Network::load(path)), nullptr, a);
  TorchEvaluator e16(std::make_shared<Network>(Network::load(path)), nullptr, b);
  sim::SimConfig sc;
  sim::World world(sc);
  sim::Renderer renderer(sc.workspace);
  sim::CaseGeneratorConfig gen;
  gen.adversarial = false;  // packed, not checked: many states can be grasped
  std::mt19937_64 rng(38);
  double worst = 0;
  int above = 0;
  for (int i = 0; i < 8; ++i) {
    world.load(std::make_shared<const sim::Scene>(sim::generateCase(38, i, gen, sc).scene));
    for (int p = 0; p < 3; ++p) {
      if (p > 0) {
        const auto push = sim::randomValidPush(world, rng);
        if (!push) break;
        world.push(*push);
      }
      const auto obs = std::make_shared<const sim::Observation>(renderer.render(world.state()));
      const double v32 = e32.evaluateGrasps({{obs, false}})[0].value, v16 = e16.evaluateGrasps({{obs, false}})[0].value;
      worst = std::max(worst, std::abs(v32 - v16));
      above += v32 > 0.8;
    }
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(above, 0) << "no state rated graspable: the comparison says little";
}

}  // namespace
}  // namespace nets

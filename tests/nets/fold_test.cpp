// The batch norms folded into their convolutions for reduced-precision passes.
#include <gtest/gtest.h>

#include "nets/network_impl.h"
#include "tests/test_paths.h"

namespace nets {
namespace {

// The fold of head.b1 into head.c1 as the evaluator's passes use it, computed here in double.
torch::Tensor expectedBias(const detail::HeadImpl& h) {
  const auto& bn = *h.b1;
  const torch::Tensor g = bn.weight.to(torch::kFloat64) / torch::sqrt(bn.running_var.to(torch::kFloat64) + bn.options.eps());
  const torch::Tensor cb = h.c1->bias.defined() ? h.c1->bias.to(torch::kFloat64) : torch::zeros_like(g);
  return (cb - bn.running_mean.to(torch::kFloat64)) * g + bn.bias.to(torch::kFloat64);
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
  const torch::Tensor want = expectedBias(head);
  const torch::Tensor want_w = head.c1->weight.to(torch::kFloat64) *
                               (head.b1->weight.to(torch::kFloat64) /
                                torch::sqrt(head.b1->running_var.to(torch::kFloat64) + head.b1->options.eps()))
                                   .view({-1, 1, 1, 1});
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

}  // namespace
}  // namespace nets

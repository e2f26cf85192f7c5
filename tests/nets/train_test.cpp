#include "nets/train.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "nets/network_impl.h"
#include "nets/torch_evaluator.h"
#include "nets/train_steps.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/sim/test_scenes.h"

namespace nets {
namespace {

using sim::ShapeType;
using sim::testing::object;

// Small observations (the centre 64 x 64 of a render) with a few labelled attempts each.
std::vector<GraspSample> tinySet() {
  std::vector<GraspSample> out;
  for (int k = 0; k < 2; ++k) {
    sim::World w;
    const sim::State s = w.load(sim::testing::scene(
        {object(ShapeType::Cube, 0.50 + 0.01 * k, 0.0), object(ShapeType::Rect, 0.45, 0.04, 0.3)}));
    const sim::Observation full = sim::Renderer().render(s);
    GraspSample g;
    g.scene = k + 1;  // none held out by holdout_every = 10 except scene 0
    g.obs.size = 64;
    const int off = (full.size - 64) / 2;
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) {
        const int i = (r + off) * full.size + c + off;
        g.obs.height.push_back(full.height[i]);
        g.obs.mask.push_back(full.mask[i]);
        for (int ch = 0; ch < 3; ++ch) g.obs.color.push_back(full.color[3 * i + ch]);
      }
    for (int a = 0; a < 4; ++a) g.attempts.push_back({20 + 5 * a, 30 + 3 * k, 4 * a, static_cast<uint8_t>(a % 2 ? 0 : 2)});
    out.push_back(g);
  }
  return out;
}

// The tiny sets' training: small batches, a high rate, nothing held out.
TrainConfig tinyConfig(int epochs) {
  TrainConfig cfg;
  cfg.epochs = epochs;
  cfg.batch = 8;
  cfg.lr = 3e-3;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  return cfg;
}

TEST(TrainGpn, TheTinyPresetOverfitsATinySet) {
  Network net(gpnSpec(0.125), 5);
  const TrainConfig cfg = tinyConfig(150);
  const TrainReport r = trainGpn(net, tinySet(), cfg);
  std::printf("tiny GPN: loss %.4f -> %.4f in %d steps, %.1f s\n", r.first_loss, r.last_loss, r.steps, r.seconds);
  EXPECT_LT(r.last_loss, r.first_loss / 10);
  EXPECT_GT(net.normalisation().stdev[3], 0.0f);  // computed from the data
}

TEST(TrainGpn, RarePositivesWeighTheSuccessesOfStatesWithFew) {
  EXPECT_DOUBLE_EQ(rarePositiveWeight(1, 8), 8.0);
  EXPECT_DOUBLE_EQ(rarePositiveWeight(4, 8), 2.0);
  EXPECT_DOUBLE_EQ(rarePositiveWeight(16, 8), 1.0);  // never below 1
  EXPECT_DOUBLE_EQ(rarePositiveWeight(0, 8), 1.0);
  EXPECT_DOUBLE_EQ(rarePositiveWeight(3, 0), 1.0);   // off
  EXPECT_THROW(rarePositiveWeight(3, -1), std::invalid_argument);
  EXPECT_THROW(rarePositiveWeight(3, std::nan("")), std::invalid_argument);
  // The tiny set: two states, each with 2 successes of 4 attempts; with 6, each success
  // weighs 3. The weighted loss still overfits.
  Network net(gpnSpec(0.125), 5);
  TrainConfig cfg = tinyConfig(150);
  cfg.rare_positives = 6;
  const TrainReport r = trainGpn(net, tinySet(), cfg);
  EXPECT_EQ(r.weighted_successes, 4);
  EXPECT_DOUBLE_EQ(r.success_weight, 12.0);
  EXPECT_LT(r.last_loss, r.first_loss / 10);
  cfg.rare_positives = 2;  // 2 / 2 = 1: nothing weighs more
  cfg.epochs = 1;
  EXPECT_EQ(trainGpn(net, tinySet(), cfg).weighted_successes, 0);
  cfg.rare_positives = -1;
  EXPECT_THROW(trainGpn(net, tinySet(), cfg), std::invalid_argument);
}

// With a window, the images are cropped around their labels (here 128 of the 160 px frame)
// and the network still learns them.
TEST(TrainGpn, AWindowedRunCropsItsImagesAndStillOverfits) {
  Network net(gpnSpec(0.125), 5);
  TrainConfig cfg = tinyConfig(100);
  cfg.pad = 48;
  cfg.window = 128;
  const TrainReport r = trainGpn(net, tinySet(), cfg);
  std::printf("tiny GPN, windowed: loss %.4f -> %.4f in %d steps, %.1f s\n", r.first_loss, r.last_loss, r.steps,
              r.seconds);
  EXPECT_EQ(r.windowed_items + r.whole_items, 8);  // 2 states x 4 angles
  EXPECT_GT(r.windowed_items, 0);
  EXPECT_LT(r.last_loss, r.first_loss / 10);
  cfg.window = 100;  // not a multiple of the networks' stride
  EXPECT_THROW(trainGpn(net, tinySet(), cfg), std::invalid_argument);
}

TEST(TrainGpn, AWarmStartKeepsTheNormalisationAndGoesOnLearning) {
  Network net(gpnSpec(0.125), 5);
  Normalisation norm;
  norm.mean = {0.1f, 0.2f, 0.3f, 0.004f};
  norm.stdev = {0.5f, 0.5f, 0.5f, 0.01f};
  net.setNormalisation(norm);
  TrainConfig cfg = tinyConfig(40);
  cfg.keep_normalisation = true;
  const TrainReport first = trainGpn(net, tinySet(), cfg);
  EXPECT_EQ(net.normalisation().mean, norm.mean);
  EXPECT_EQ(net.normalisation().stdev, norm.stdev);
  // Continued from its own weights: it starts about where the first run ended.
  const TrainReport second = trainGpn(net, tinySet(), cfg);
  EXPECT_LT(second.first_loss, first.first_loss / 2);
  EXPECT_LT(second.last_loss, first.first_loss / 2);
}

// Two small states (the centre 64 x 64 of a render), each with three searched pushes of
// different Q and one rejected push, as the search records them.
std::vector<PushRecord> tinyPushes() {
  std::vector<PushRecord> out;
  for (int k = 0; k < 2; ++k) {
    sim::World w;
    const sim::State s = w.load(sim::testing::scene(
        {object(ShapeType::Cube, 0.50 + 0.01 * k, 0.0), object(ShapeType::Rect, 0.47, 0.05, 0.3)}));
    const sim::Observation full = sim::Renderer().render(s);
    std::vector<uint8_t> mask;
    const int off = (full.size - 64) / 2;
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) mask.push_back(full.mask[(r + off) * full.size + c + off]);
    // Start pixels on free ground (as the push sampler's are), spread over the image.
    std::vector<std::pair<int, int>> free;
    for (int r = 8; r < 56; r += 4)
      for (int c = 8; c < 56; c += 4) {
        bool clear = true;
        for (int dr = -3; dr <= 3; ++dr)
          for (int dc = -3; dc <= 3; ++dc) clear = clear && mask[(r + dr) * 64 + c + dc] == 0;
        if (clear) free.push_back({r, c});
      }
    const float q[3] = {0.2f + 0.1f * k, 1.0f, 0.5f};
    const int visits[3] = {3, 6, 2};
    for (int u = 0; u < 4; ++u) {
      PushRecord r;
      const auto& at = free.at((free.size() * (2 * u + 1)) / 8);
      r.row = at.first;
      r.col = at.second;
      r.angle = static_cast<float>(0.8 * u - 1.2);
      r.kind = u < 3 ? PushRecord::Searched : PushRecord::Rejected;
      r.q = u < 3 ? q[u] : 0.0f;
      r.visits = u < 3 ? visits[u] : 0;
      r.state_hash = 100 + k;
      r.scene = k + 1;
      r.mask = mask;
      out.push_back(r);
    }
  }
  return out;
}

// Each of tinyPushes' two states through the evaluator, with its three searched pushes: the
// best value is the tree's best push (Q 1.0), and with `tolerance` > 0 every value is within it
// of its Q.
void expectTheTreesBestPush(Network net, const std::vector<PushRecord>& pushes, double tolerance) {
  TorchEvalConfig tc;
  tc.pad = 16;
  TorchEvaluator ev(nullptr, std::make_shared<Network>(std::move(net)), tc);
  for (int k = 0; k < 2; ++k) {
    auto obs = std::make_shared<sim::Observation>();
    obs->size = 64;
    obs->mask = pushes[4 * k].mask;
    obs->height.assign(64 * 64, 0.0f);
    obs->color.assign(64 * 64 * 3, 0);
    PushQuery query{obs, {}};
    for (int u = 0; u < 3; ++u) query.pushes.push_back({pushes[4 * k + u].row, pushes[4 * k + u].col, pushes[4 * k + u].angle});
    const std::vector<float> v = ev.evaluatePushes({query}).front();
    if (tolerance > 0)
      for (int u = 0; u < 3; ++u) EXPECT_NEAR(v[u], pushes[4 * k + u].q, tolerance) << "state " << k << " push " << u;
    EXPECT_EQ(std::max_element(v.begin(), v.end()) - v.begin(), 1) << "state " << k;
  }
}

TEST(TrainPpn, TheTinyPresetOverfitsATinySetAndTheEvaluatorReadsWhatItLearnt) {
  Network net(ppnSpec(0.125), 7);
  PpnTrainConfig cfg;
  cfg.epochs = 120;
  cfg.batch = 8;
  cfg.lr = 3e-3;
  cfg.lr_final = 3e-4;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  std::vector<PpnEpoch> curve;
  const auto pushes = tinyPushes();
  const PpnTrainReport r = trainPpn(net, pushes, cfg, [&](const PpnEpoch& e) { curve.push_back(e); });
  std::printf("tiny PPN: loss %.4f -> %.4f in %d steps, %.1f s\n", r.first_loss, r.last_loss, r.steps, r.seconds);
  EXPECT_LT(r.last_loss, r.first_loss / 10);
  EXPECT_EQ(r.train_states, 2);
  EXPECT_EQ(r.train_labels, 8);
  ASSERT_EQ(curve.size(), 120u);
  EXPECT_GT(net.normalisation().stdev[0], 0.0f);  // computed from the masks
  // The evaluator rotates the states as the training did: each push's value, read at its start
  // pixel (7 x 7 max), is near its Q, and the best push of each state is the tree's best.
  expectTheTreesBestPush(std::move(net), pushes, 0.25);
}

TEST(TrainPpn, FractionAndHoldOutSplitByScene) {
  auto pushes = tinyPushes();
  for (PushRecord& r : pushes) r.scene = r.scene == 1 ? 10 : 3;  // scene 10 is held out by holdout_every = 10
  Network net(ppnSpec(0.125), 7);
  PpnTrainConfig cfg;
  cfg.epochs = 2;
  cfg.pad = 16;
  const PpnTrainReport r = trainPpn(net, pushes, cfg);
  EXPECT_EQ(r.train_scenes, 1);
  EXPECT_EQ(r.test_scenes, 1);
  EXPECT_EQ(r.test_labels, 4);
  ASSERT_EQ(r.epochs.size(), 2u);
  EXPECT_GT(r.epochs.back().val_loss, 0.0);
  EXPECT_GE(r.epochs.back().val_top1, 0.0);
  // The held-out state (the first arrangement) has three searched pushes, Q 0.2, 1.0 and 0.5:
  // a random pick finds the best one time in three and loses 1.0 - 1.7 / 3 on average; the
  // network's pick loses 0, 0.5 or 0.8, and 0 exactly when it agrees.
  const PpnEpoch& last = r.epochs.back();
  EXPECT_NEAR(last.top1_chance, 1.0 / 3, 1e-9);
  EXPECT_NEAR(last.regret_chance, 1.0 - 1.7 / 3, 1e-6);
  EXPECT_TRUE(std::abs(last.regret) < 1e-6 || std::abs(last.regret - 0.5) < 1e-6 || std::abs(last.regret - 0.8) < 1e-6)
      << last.regret;
  EXPECT_EQ(last.val_top1 == 1.0, std::abs(last.regret) < 1e-6);
  // The held-out state is a tree's root (depth 0), so the roots' figures are the same.
  EXPECT_EQ(last.root_states, 1);
  EXPECT_EQ(last.root_top1, last.val_top1);
  EXPECT_NEAR(last.root_chance, 1.0 / 3, 1e-9);
  cfg.fraction = 1.5;
  EXPECT_THROW(trainPpn(net, pushes, cfg), std::invalid_argument);
  Network gpn(gpnSpec(0.125), 7);
  cfg.fraction = 1;
  EXPECT_THROW(trainPpn(gpn, pushes, cfg), std::invalid_argument);
}

// --min-visits: a searched push visited fewer times is left out of training and the held-out
// figures; the collision labels stay. A deeper state does not count among the roots.
TEST(TrainPpn, MinVisitsLeavesOutRarelyVisitedPushesAndRootsAreDepthZero) {
  auto pushes = tinyPushes();
  for (PushRecord& r : pushes) {
    r.scene = r.scene == 1 ? 10 : 3;
    if (r.scene == 3) r.depth = 1;
  }
  Network net(ppnSpec(0.125), 7);
  PpnTrainConfig cfg;
  cfg.epochs = 1;
  cfg.pad = 16;
  cfg.min_visits = 3;  // visits 3, 6, 2: the third push of each state (Q 0.5 and 0.6) goes
  const PpnTrainReport r = trainPpn(net, pushes, cfg);
  EXPECT_EQ(r.train_labels, 3);
  EXPECT_EQ(r.test_labels, 3);
  const PpnEpoch& last = r.epochs.back();
  EXPECT_NEAR(last.top1_chance, 0.5, 1e-9);  // two searched pushes left, Q 0.2 and 1.0
  EXPECT_NEAR(last.regret_chance, 1.0 - 1.2 / 2, 1e-6);
  EXPECT_EQ(last.root_states, 1);
  for (PushRecord& r : pushes) r.depth = 1;
  EXPECT_EQ(trainPpn(net, pushes, cfg).epochs.back().root_states, 0);
  cfg.min_visits = 0;
  EXPECT_THROW(trainPpn(net, pushes, cfg), std::invalid_argument);
}

// --max-depth: the training keeps only the states of the trees at most that deep; the held-out
// figures keep every depth. --weight-decay pulls the weights towards zero.
TEST(TrainPpn, MaxDepthTrainsOnShallowStatesOnlyAndWeightDecayShrinksTheWeights) {
  auto pushes = tinyPushes();
  for (PushRecord& r : pushes) r.depth = r.scene == 2 ? 1 : 0;  // the second state is a child
  PpnTrainConfig cfg;
  cfg.epochs = 1;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  Network net(ppnSpec(0.125), 7);
  const PpnTrainReport all = trainPpn(net, pushes, cfg);
  EXPECT_EQ(all.train_states, 2);
  EXPECT_EQ(all.train_labels, 8);
  cfg.max_depth = 0;
  Network roots(ppnSpec(0.125), 7);
  const PpnTrainReport r = trainPpn(roots, pushes, cfg);
  EXPECT_EQ(r.train_states, 1);
  EXPECT_EQ(r.train_labels, 4);
  // Held out (scene 2, the child, by holdout_every = 2), a deeper state still counts there.
  for (PushRecord& p : pushes) p.scene = p.scene == 2 ? 4 : 3;
  cfg.holdout_every = 2;
  Network held(ppnSpec(0.125), 7);
  const PpnTrainReport h = trainPpn(held, pushes, cfg);
  EXPECT_EQ(h.train_labels, 4);
  EXPECT_EQ(h.test_labels, 4);
  EXPECT_EQ(h.epochs.back().root_states, 0);
  cfg.max_depth = -2;
  EXPECT_THROW(trainPpn(held, pushes, cfg), std::invalid_argument);
  // The same run with and without a strong L2 penalty: the weights' norm ends smaller with it.
  auto norm = [](Network& n) {
    double s = 0;
    for (const auto& p : n.impl().net->parameters()) s += p.pow(2).sum().item<double>();
    return s;
  };
  cfg = PpnTrainConfig{};
  cfg.epochs = 20;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  cfg.lr = 3e-3;
  cfg.lr_final = 3e-3;
  Network plain(ppnSpec(0.125), 7), decayed(ppnSpec(0.125), 7);
  trainPpn(plain, pushes, cfg);
  cfg.weight_decay = 1.0;
  trainPpn(decayed, pushes, cfg);
  std::printf("weights squared: %.2f plain, %.2f with weight decay 1\n", norm(plain), norm(decayed));
  EXPECT_LT(norm(decayed), 0.9 * norm(plain));
  cfg.weight_decay = -1;
  EXPECT_THROW(trainPpn(decayed, pushes, cfg), std::invalid_argument);
}

// --rank-weight: a listwise term over each state's searched pushes joins the regression. At a
// high temperature both softmaxes are nearly uniform, so on one step over both states (one batch
// either way, the same labels, the same first weights) the term adds the weight times the log of
// a state's 3 searched pushes: log 6 would mean the two states were ranked as one. With the term
// the tiny preset still learns each state's best push.
TEST(TrainPpn, TheRankingTermRanksEachStatesPushesApart) {
  const auto pushes = tinyPushes();
  PpnTrainConfig cfg;
  cfg.epochs = 1;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  Network plain(ppnSpec(0.125), 7), ranked(ppnSpec(0.125), 7);
  const double without = trainPpn(plain, pushes, cfg).first_loss;
  cfg.rank_weight = 2.0;
  cfg.rank_temp = 1000.0;
  const PpnTrainReport r = trainPpn(ranked, pushes, cfg);
  EXPECT_EQ(r.steps, 1);
  EXPECT_EQ(r.train_labels, 8);
  EXPECT_NEAR(r.first_loss - without, 2.0 * std::log(3.0), 1e-3);
  {  // filled up to 16 images (as on CUDA): the fillers are in no ranking row, so the term is the same
    PpnTrainConfig f = cfg;
    f.fill_batches = 1;
    f.batch = 16;
    f.rank_weight = 1e-9;
    Network a(ppnSpec(0.125), 7), b(ppnSpec(0.125), 7);
    const PpnTrainReport base = trainPpn(a, pushes, f);
    f.rank_weight = 2.0;
    const PpnTrainReport filled = trainPpn(b, pushes, f);
    EXPECT_EQ(filled.steps, 1);
    EXPECT_EQ(filled.train_labels, 8);
    EXPECT_NEAR(filled.first_loss - base.first_loss, 2.0 * std::log(3.0), 1e-3);
    EXPECT_GT(std::abs(base.first_loss - without), 1e-5);  // the fillers ran: batch norm saw them
  }
  cfg.rank_temp = 0.1;
  cfg.rank_weight = 0.5;
  cfg.epochs = 120;
  cfg.batch = 8;
  cfg.lr = 3e-3;
  cfg.lr_final = 3e-4;
  Network net(ppnSpec(0.125), 7);
  const PpnTrainReport t = trainPpn(net, pushes, cfg);
  EXPECT_LT(t.last_loss, t.first_loss / 5);
  expectTheTreesBestPush(std::move(net), pushes, 0);
  Network bad(ppnSpec(0.125), 7);
  cfg.epochs = 1;
  cfg.rank_weight = -1;
  EXPECT_THROW(trainPpn(bad, pushes, cfg), std::invalid_argument);
  cfg.rank_weight = 1;
  cfg.rank_temp = 0;
  EXPECT_THROW(trainPpn(bad, pushes, cfg), std::invalid_argument);
}

// evaluatePpn (`moretree eval ppn`): every scene held out, the network and its normalisation
// left as they are, so a second evaluation gives the same figures.
TEST(TrainPpn, EvaluationHoldsOutEverySceneAndLeavesTheNetworkAsItIs) {
  const auto pushes = tinyPushes();
  Network net(ppnSpec(0.125), 7);
  PpnTrainConfig cfg;
  cfg.pad = 16;
  cfg.holdout_every = 0;  // ignored: everything is held out
  const Normalisation before = net.normalisation();
  PpnTrainReport rep;
  const PpnEpoch a = evaluatePpn(net, pushes, cfg, &rep);
  EXPECT_EQ(rep.test_labels, 8);
  EXPECT_EQ(rep.test_scenes, 2);
  EXPECT_EQ(rep.train_labels, 0);
  EXPECT_EQ(a.epoch, 0);
  EXPECT_EQ(a.root_states, 2);
  EXPECT_NEAR(a.top1_chance, 1.0 / 3, 1e-9);
  EXPECT_GT(a.val_loss, 0.0);
  EXPECT_EQ(net.normalisation().mean, before.mean);
  EXPECT_EQ(net.normalisation().stdev, before.stdev);
  const PpnEpoch b = evaluatePpn(net, pushes, cfg);
  EXPECT_EQ(a.val_loss, b.val_loss);
  EXPECT_EQ(a.val_mae, b.val_mae);
  cfg.min_visits = 7;  // more than any push's visits: no searched label, and thin air alone is no figure
  EXPECT_EQ(evaluatePpn(net, pushes, cfg, &rep).root_states, 0);
}

TEST(TrainPpn, AResumedRunEndsWithTheWeightsOfAnUnbrokenOne) {
  const auto pushes = tinyPushes();
  const auto dir = std::filesystem::temp_directory_path();
  PpnTrainConfig cfg;
  cfg.epochs = 4;
  cfg.batch = 3;
  cfg.lr = 1e-3;
  cfg.lr_final = 1e-5;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  Network whole(ppnSpec(0.125), 9);
  cfg.checkpoint = (dir / "moretree_ppn_whole.pt").string();
  trainPpn(whole, pushes, cfg);
  // The same schedule stopped after its first epoch, then resumed from the files it left.
  Network part(ppnSpec(0.125), 9);
  cfg.checkpoint = (dir / "moretree_ppn_part.pt").string();
  cfg.stop_seconds = 1e-6;
  const PpnTrainReport first = trainPpn(part, pushes, cfg);
  EXPECT_EQ(first.epochs_done, 1);
  Network resumed = Network::load(cfg.checkpoint);
  cfg.stop_seconds = 0;
  cfg.first_epoch = 1;
  cfg.keep_normalisation = true;
  const PpnTrainReport rest = trainPpn(resumed, pushes, cfg);
  EXPECT_EQ(rest.epochs_done, 4);
  EXPECT_EQ(rest.epochs.size(), 3u);
  const auto a = whole.impl().net->named_parameters(), b = resumed.impl().net->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::allclose(p.value(), b[p.key()], 1e-6, 1e-7)) << p.key();
  EXPECT_EQ(whole.normalisation().mean, resumed.normalisation().mean);
  // Without its optimiser state a resume is refused.
  std::filesystem::remove(cfg.checkpoint + ".adam");
  EXPECT_THROW(trainPpn(resumed, pushes, cfg), std::runtime_error);
}

// A few Adam steps of one small network on fixed random data, with the optimiser's own loop or
// the fused kernel. The first convolution has no bias: the batch norm after it takes the mean
// out, so that bias's gradient is rounding noise, which Adam scales up to steps of about lr
// whose signs depend on the order of the sums (on the first H100 run, 2.11, the loop and the
// fused kernel differed by 0.0045 there and agreed on every other parameter).
struct AdamRun {
  torch::nn::Sequential net;
  std::unique_ptr<torch::optim::Adam> opt;
  std::vector<torch::Tensor> params() const {
    std::vector<torch::Tensor> out;
    for (const auto& p : net->parameters()) out.push_back(p.detach().cpu().clone());
    return out;
  }
};
AdamRun adamSteps(const torch::Device& dev, bool fused, int steps) {
  torch::manual_seed(3);
  AdamRun run{torch::nn::Sequential(torch::nn::Conv2d(torch::nn::Conv2dOptions(2, 4, 3).padding(1).bias(false)),
                                    torch::nn::BatchNorm2d(4), torch::nn::ReLU(),
                                    torch::nn::Conv2d(torch::nn::Conv2dOptions(4, 1, 1))),
              nullptr};
  run.net->to(dev);
  const torch::Tensor x = torch::randn({3, 2, 8, 8}).to(dev), y = torch::rand({3, 1, 8, 8}).to(dev);
  run.opt = std::make_unique<torch::optim::Adam>(run.net->parameters(), torch::optim::AdamOptions(1e-2));
  for (int i = 0; i < steps; ++i) {
    for (auto& g : run.opt->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(1e-2 / (1 + i));
    run.opt->zero_grad();
    torch::mse_loss(run.net->forward(x), y).backward();
    if (fused) detail::fusedAdamStep(*run.opt);
    else run.opt->step();
  }
  return run;
}

TEST(TrainSteps, TheFusedAdamStepRefusesAParameterOffCuda) {
  EXPECT_THROW(adamSteps(torch::kCPU, /*fused=*/true, 1), std::invalid_argument);
}

TEST(TrainSteps, TheFusedStepFindsTheStateTheLoopKeeps) {
  // The fused step reads and writes torch::optim::Adam's own entries (keyed differently in
  // LibTorch 1.13 and 2.x): after the loop's steps, each parameter's entry is found.
  const AdamRun run = adamSteps(torch::kCPU, /*fused=*/false, 3);
  ASSERT_EQ(run.opt->state().size(), run.net->parameters().size());
  for (const auto& p : run.net->parameters()) {
    const torch::optim::AdamParamState* st = detail::adamState(*run.opt, p);
    ASSERT_NE(st, nullptr);
    EXPECT_EQ(st->step(), 3);
    EXPECT_EQ(st->exp_avg().sizes(), p.sizes());
  }
  EXPECT_EQ(detail::adamState(*run.opt, torch::zeros({2})), nullptr);
}

TEST(TrainStepsCuda, TheFusedAdamStepIsTheLoopsStep) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no GPU";
  const torch::Device dev(torch::kCUDA);
  const auto loop = adamSteps(dev, false, 6).params();
  const AdamRun fused_run = adamSteps(dev, true, 6);
  const auto fused = fused_run.params();
  ASSERT_EQ(loop.size(), fused.size());
  for (size_t i = 0; i < loop.size(); ++i)
    EXPECT_TRUE(torch::allclose(loop[i], fused[i], 1e-5, 1e-6)) << "parameter " << i << ": largest difference "
                                                                 << (loop[i] - fused[i]).abs().max().item<float>();
  // The moments and counts are the optimiser's own entries (6 steps each), where its own step
  // and torch::save look for them.
  EXPECT_EQ(fused_run.opt->state().size(), loop.size());
  for (const auto& p : fused_run.net->parameters()) {
    const torch::optim::AdamParamState* st = detail::adamState(*fused_run.opt, p);
    ASSERT_NE(st, nullptr);
    EXPECT_EQ(st->step(), 6);
  }
}

TEST(GraspData, ShardRoundTripAndBadFiles) {
  const auto set = tinySet();
  const std::string p = (std::filesystem::temp_directory_path() / "moretree_grasps.shard").string();
  writeGraspShard(p, set);
  const auto back = readGraspShard(p);
  ASSERT_EQ(back.size(), set.size());
  for (size_t k = 0; k < set.size(); ++k) {
    EXPECT_EQ(back[k].obs.color, set[k].obs.color);
    EXPECT_EQ(back[k].obs.mask, set[k].obs.mask);
    for (size_t i = 0; i < set[k].obs.height.size(); ++i)
      ASSERT_NEAR(back[k].obs.height[i], set[k].obs.height[i], 0.6e-4);
    ASSERT_EQ(back[k].attempts.size(), set[k].attempts.size());
    EXPECT_EQ(back[k].attempts[1].angle, set[k].attempts[1].angle);
    EXPECT_EQ(back[k].attempts[1].outcome, set[k].attempts[1].outcome);
    EXPECT_EQ(back[k].scene, set[k].scene);
  }
  std::string data;
  {
    std::ifstream in(p, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(p, std::ios::binary);
    out << data.substr(0, data.size() - 3);
  }
  try {
    readGraspShard(p);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated in sample 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nets

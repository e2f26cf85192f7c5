#include "nets/train.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

TEST(TrainGpn, TheTinyPresetOverfitsATinySet) {
  Network net(gpnSpec(0.125), 5);
  TrainConfig cfg;
  cfg.epochs = 150;
  cfg.batch = 8;
  cfg.lr = 3e-3;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  const TrainReport r = trainGpn(net, tinySet(), cfg);
  std::printf("tiny GPN: loss %.4f -> %.4f in %d steps, %.1f s\n", r.first_loss, r.last_loss, r.steps, r.seconds);
  EXPECT_LT(r.last_loss, r.first_loss / 10);
  EXPECT_GT(net.normalisation().stdev[3], 0.0f);  // computed from the data
}

TEST(TrainGpn, AWarmStartKeepsTheNormalisationAndGoesOnLearning) {
  Network net(gpnSpec(0.125), 5);
  Normalisation norm;
  norm.mean = {0.1f, 0.2f, 0.3f, 0.004f};
  norm.stdev = {0.5f, 0.5f, 0.5f, 0.01f};
  net.setNormalisation(norm);
  TrainConfig cfg;
  cfg.epochs = 40;
  cfg.batch = 8;
  cfg.lr = 3e-3;
  cfg.pad = 16;
  cfg.holdout_every = 0;
  cfg.keep_normalisation = true;
  const TrainReport first = trainGpn(net, tinySet(), cfg);
  EXPECT_EQ(net.normalisation().mean, norm.mean);
  EXPECT_EQ(net.normalisation().stdev, norm.stdev);
  // Continued from its own weights: it starts about where the first run ended.
  const TrainReport second = trainGpn(net, tinySet(), cfg);
  EXPECT_LT(second.first_loss, first.first_loss / 2);
  EXPECT_LT(second.last_loss, first.first_loss / 2);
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

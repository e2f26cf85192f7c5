#include "nets/torch_evaluator.h"

#include <gtest/gtest.h>

#include <torch/torch.h>

#include <thread>

#include "nets/batching_server.h"
#include "nets/torch_info.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tests/sim/test_scenes.h"

namespace nets {
namespace {

using sim::ShapeType;
using sim::testing::object;

std::shared_ptr<const sim::Observation> clutter() {
  sim::World w;
  const sim::State s = w.load(sim::testing::scene(
      {object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Rect, 0.44, 0.03, 0.4),
       object(ShapeType::Cylinder, 0.56, -0.05)}));
  return std::make_shared<const sim::Observation>(sim::Renderer().render(s));
}

// The centre 64 x 64 of an observation (small inputs keep the CPU tests quick).
std::shared_ptr<const sim::Observation> crop(const sim::Observation& o, int n = 64, int dr = 0, int dc = 0) {
  auto c = std::make_shared<sim::Observation>();
  c->size = n;
  const int off = (o.size - n) / 2;
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < n; ++k) {
      const int i = (r + off + dr) * o.size + k + off + dc;
      c->height.push_back(o.height[i]);
      c->mask.push_back(o.mask[i]);
      for (int ch = 0; ch < 3; ++ch) c->color.push_back(o.color[3 * i + ch]);
    }
  return c;
}

TorchEvaluator tiny(TorchEvalConfig cfg = {}) {
  return TorchEvaluator(std::make_shared<Network>(gpnSpec(0.125), 1),
                        std::make_shared<Network>(ppnSpec(0.125), 2), cfg);
}

TEST(TorchEvaluator, GraspMapsHaveTheShapeAndRangeAndStayOnTheTarget) {
  TorchEvaluator ev = tiny();
  const auto obs = clutter();
  const auto r = ev.evaluateGrasps({{obs, true}, {obs, false}});
  ASSERT_EQ(r.size(), 2u);
  const int n = obs->size;
  ASSERT_EQ(r[0].map.size(), static_cast<size_t>(16) * n * n);
  EXPECT_TRUE(r[1].map.empty());
  float mx = 0;
  for (size_t i = 0; i < r[0].map.size(); ++i) {
    const float v = r[0].map[i];
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
    if (v > 0) {
      ASSERT_EQ(obs->mask[i % (n * n)], 1);
    }
    mx = std::max(mx, v);
  }
  EXPECT_FLOAT_EQ(mx, r[0].value);
  EXPECT_FLOAT_EQ(r[0].value, r[1].value);
  if (r[0].value > 0) {
    EXPECT_EQ(obs->maskAt(r[0].row, r[0].col), 1);
    EXPECT_GE(r[0].angle, 0);
    EXPECT_LT(r[0].angle, 16);
  }
}

TEST(TorchEvaluator, PushValuesAreClippedAndIndependentOfTheBatch) {
  TorchEvalConfig cfg;
  cfg.eta = 1.2;
  TorchEvaluator ev = tiny(cfg);
  const auto obs = clutter();
  const PushQuery q{obs, {{30, 40, 0.0}, {100, 100, 1.0}, {150, 60, -2.0}}};
  const auto alone = ev.evaluatePushes({q});
  const auto together = ev.evaluatePushes({{obs, {{5, 5, 0.5}}}, q});
  ASSERT_EQ(alone[0].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_GE(alone[0][i], 0.0f);
    EXPECT_LE(alone[0][i], 1.2f);
    EXPECT_NEAR(alone[0][i], together[1][i], 1e-5);
  }
}

// A 64 x 64 image: a target block (id 1, 45 mm tall, rows row0..row1, columns 28..36) with
// another object under one finger (closing along the columns: orientation 4), `h` tall.
std::shared_ptr<const sim::Observation> fingerScene(float h, int row0 = 28, int row1 = 36) {
  auto o = std::make_shared<sim::Observation>();
  o->size = 64;
  o->color.assign(3 * 64 * 64, 128);
  o->height.assign(64 * 64, 0.0f);
  o->mask.assign(64 * 64, 0);
  for (int r = row0; r <= row1; ++r)
    for (int c = 28; c <= 36; ++c) o->mask[r * 64 + c] = 1, o->height[r * 64 + c] = 0.045f;
  for (int r = 30; r <= 34; ++r)
    for (int c = 54; c <= 58; ++c) o->mask[r * 64 + c] = 2, o->height[r * 64 + c] = h;
  return o;
}

TEST(TorchEvaluator, TheHeightmapFingerCheckIgnoresWhatLiesBelowTheFingertips) {
  TorchEvalConfig published, heightmap;
  published.pad = heightmap.pad = 16;
  heightmap.finger_check = "heightmap";  // fingertips at 45 - 40 = 5 mm
  TorchEvaluator p = tiny(published), hm = tiny(heightmap);
  const size_t at = 4 * 64 * 64 + 32 * 64 + 32;  // orientation 4, the target's centre
  const auto low = fingerScene(0.003f), tall = fingerScene(0.030f);
  EXPECT_EQ(p.evaluateGrasps({{low, true}})[0].map[at], 0.0f);   // any pixel under a finger
  EXPECT_GT(hm.evaluateGrasps({{low, true}})[0].map[at], 0.0f);  // below the fingertips
  EXPECT_EQ(hm.evaluateGrasps({{tall, true}})[0].map[at], 0.0f);
  EXPECT_GT(p.evaluateGrasps({{fingerScene(0.003f), true}})[0].map[8 * 64 * 64 + 32 * 64 + 32], 0.0f);  // other axis
}

// nets.finger_rows_soft: a grasp that fails the full finger check (13 rows) but passes the
// narrower one (11 rows) keeps finger_soft_value of the value the 11-row gate gives it; one
// that passes the full check keeps its value, one that fails both is 0. Exactly so at the
// orientations a quarter turn apart, whose frames map pixel to pixel (between them the map is
// rotated back bilinearly, which mixes each pixel's neighbours' gates).
TEST(TorchEvaluator, TheSoftFingerRowsKeepAShareWhereOnlyTheNarrowCheckPasses) {
  // A tall target: grasps along it graze the other object with the 13 rows before the 11.
  const auto obs = fingerScene(0.03f, 16, 46);
  TorchEvalConfig hard, soft, narrow;
  hard.pad = soft.pad = narrow.pad = 16;
  hard.finger_rows = soft.finger_rows = 13;
  narrow.finger_rows = 11;
  soft.finger_rows_soft = 11;
  soft.finger_soft_value = 0.5;
  const auto a = tiny(hard).evaluateGrasps({{obs, true}})[0].map, b = tiny(soft).evaluateGrasps({{obs, true}})[0].map,
             c = tiny(narrow).evaluateGrasps({{obs, true}})[0].map;
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  int kept = 0, halved = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if ((i / (64 * 64)) % 4 != 0) continue;
    if (a[i] > 0) {
      EXPECT_NEAR(b[i], a[i], 1e-5) << i;
      ++kept;
    } else if (c[i] > 0) {
      EXPECT_NEAR(b[i], 0.5f * c[i], 1e-5) << i;
      ++halved;
    } else {
      EXPECT_EQ(b[i], 0.0f) << i;
    }
  }
  std::printf("soft finger rows: %d grasps kept, %d kept at half\n", kept, halved);
  EXPECT_GT(kept, 0);
  EXPECT_GT(halved, 0);
  soft.finger_rows_soft = 13;  // not fewer rows than the full check
  EXPECT_THROW(tiny(soft), std::invalid_argument);
  soft.finger_rows_soft = 10;
  EXPECT_THROW(tiny(soft), std::invalid_argument);
  soft.finger_rows_soft = 11;
  soft.image_kernels = 2;  // the kernels' gate has no soft rows
  EXPECT_THROW(tiny(soft), std::invalid_argument);
}

TEST(TorchEvaluator, BucketedPassesGiveTheSameResults) {
  EXPECT_EQ(bucketSize(1, 512), 1);
  EXPECT_EQ(bucketSize(5, 512), 6);
  EXPECT_EQ(bucketSize(7, 512), 8);
  EXPECT_EQ(bucketSize(48, 512), 48);
  EXPECT_EQ(bucketSize(49, 512), 64);
  EXPECT_EQ(bucketSize(400, 512), 512);
  TorchEvalConfig plain, padded;
  plain.pad = padded.pad = 16;
  plain.bucket_shapes = 0;
  padded.bucket_shapes = 2;  // also on the CPU
  padded.max_images = 20;    // 3 states x 16 rotations: passes of 20, 20 and 8
  plain.cpu_max_images = padded.cpu_max_images = 65536;  // the passes as on CUDA
  TorchEvaluator a = tiny(plain), b = tiny(padded);
  const auto obs = crop(*clutter());
  const auto ga = a.evaluateGrasps({{obs, true}, {obs, false}, {obs, false}});
  const auto gb = b.evaluateGrasps({{obs, true}, {obs, false}, {obs, false}});
  ASSERT_EQ(ga[0].map.size(), gb[0].map.size());
  for (size_t i = 0; i < ga[0].map.size(); ++i) ASSERT_NEAR(ga[0].map[i], gb[0].map[i], 1e-5) << i;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ga[k].value, gb[k].value, 1e-5);
  const PushQuery q{obs, {{30, 40, 0.0}, {20, 20, 1.0}, {50, 30, -2.0}, {10, 40, 2.5}, {33, 33, 0.2}}};
  const auto pa = a.evaluatePushes({q}), pb = b.evaluatePushes({q});  // 5 pushes -> a pass of 6
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(pa[0][i], pb[0][i], 1e-5);
}

TEST(TorchEvaluator, TheCpuPassLimitGivesTheSameResults) {
  TorchEvalConfig whole, capped;
  whole.pad = capped.pad = 16;
  whole.cpu_max_images = 65536;
  capped.cpu_max_images = 3;  // 40 pushes in passes of 3; 2 states' 32 rotations in passes of 16
  TorchEvaluator a = tiny(whole), b = tiny(capped);
  const auto o = clutter();
  const auto obs = crop(*o);
  PushQuery q{obs, {}};
  for (int i = 0; i < 40; ++i) q.pushes.push_back({10 + i, 20 + (7 * i) % 30, 0.3 * i - 6.0});
  const auto pa = a.evaluatePushes({q}), pb = b.evaluatePushes({q});
  ASSERT_EQ(pb[0].size(), 40u);
  for (size_t i = 0; i < 40; ++i) EXPECT_NEAR(pa[0][i], pb[0][i], 1e-5) << i;
  const auto ga = a.evaluateGrasps({{obs, true}, {crop(*o, 64, 4, -3), false}});
  const auto gb = b.evaluateGrasps({{obs, true}, {crop(*o, 64, 4, -3), false}});
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(ga[k].value, gb[k].value, 1e-5) << k;
  ASSERT_EQ(ga[0].map.size(), gb[0].map.size());
  for (size_t i = 0; i < ga[0].map.size(); ++i) ASSERT_NEAR(ga[0].map[i], gb[0].map[i], 1e-5) << i;
  capped.cpu_max_images = 0;
  EXPECT_THROW(tiny(capped), std::invalid_argument);
}

TEST(TorchEvaluator, ChunkedBatchesAndChannelsLastGiveTheSameResults) {
  TorchEvalConfig plain, other;
  plain.pad = other.pad = 16;
  other.max_images = 32;    // 5 states in chunks of 2, 2 and 1
  plain.cpu_max_images = other.cpu_max_images = 65536;  // the passes as on CUDA
  other.channels_last = 2;  // NHWC also on the CPU
  other.profile = true;
  TorchEvaluator a = tiny(plain), b = tiny(other);
  const auto o = clutter();
  std::vector<GraspQuery> qs;
  for (int i = 0; i < 5; ++i) qs.push_back({crop(*o, 64, 4 * i - 8, 6 - 3 * i), i == 3});
  const auto ga = a.evaluateGrasps(qs), gb = b.evaluateGrasps(qs);
  ASSERT_EQ(gb.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(ga[k].value, gb[k].value, 1e-5) << k;
    if (ga[k].value > 1e-3) {
      EXPECT_EQ(ga[k].row, gb[k].row) << k;
      EXPECT_EQ(ga[k].col, gb[k].col) << k;
      EXPECT_EQ(ga[k].angle, gb[k].angle) << k;
    }
  }
  ASSERT_EQ(ga[3].map.size(), gb[3].map.size());
  for (size_t i = 0; i < ga[3].map.size(); ++i) ASSERT_NEAR(ga[3].map[i], gb[3].map[i], 1e-5) << i;
  // The profile counted every state and some time in each phase.
  const auto prof = b.graspProfile();
  ASSERT_EQ(prof.size(), 7u);
  EXPECT_EQ(prof[5].second, 5.0);  // states
  EXPECT_EQ(prof[6].second, 0.0);  // windowed: none, these 64 x 64 frames are smaller than the window
  EXPECT_GT(prof[2].second, 0.0);  // forward
  b.resetProfile();
  EXPECT_EQ(b.graspProfile()[5].second, 0.0);
}

// Without a map request only the target's region is rotated back; the best grasp must be the
// one the whole map gives, for targets anywhere in the image, with both finger checks.
TEST(TorchEvaluator, TheTargetRegionGivesTheBestGraspOfTheWholeMap) {
  for (const char* check : {"published", "heightmap"}) {
    TorchEvalConfig cfg;
    cfg.pad = 16;
    cfg.finger_check = check;
    TorchEvaluator ev = tiny(cfg);
    const auto full = clutter();
    std::vector<GraspQuery> region, whole;
    for (auto [dr, dc] : std::vector<std::pair<int, int>>{{0, 0}, {-30, 20}, {25, -35}, {40, 40}}) {
      const auto obs = crop(*full, 64, dr, dc);
      region.push_back({obs, false});
      whole.push_back({obs, true});
    }
    const auto a = ev.evaluateGrasps(region), b = ev.evaluateGrasps(whole);
    int found = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_TRUE(a[i].map.empty());
      EXPECT_EQ(a[i].value, b[i].value) << check << " " << i;
      EXPECT_EQ(a[i].angle, b[i].angle) << check << " " << i;
      EXPECT_EQ(a[i].row, b[i].row) << check << " " << i;
      EXPECT_EQ(a[i].col, b[i].col) << check << " " << i;
      found += b[i].value > 0;
    }
    EXPECT_GE(found, 2) << check;  // the comparison is not only of empty maps
  }
}

// The finger-window gating against a direct count, pixel by pixel: the gated map over the
// ungated one is the gate (the network's sigmoid output is never 0).
class GatingPaths : public ::testing::TestWithParam<bool> {};  // the composed ops, the image kernels

struct GateCounts {
  int checked = 0, halves = 0, zeros = 0, window_only = 0;  // window_only: acted on by the window alone
};

// The gate of the given path and window shares against the direct count; returns what it saw.
GateCounts checkGate(bool kernels, double halve, double zero) {
  TorchEvalConfig on, off;
  on.pad = off.pad = 16;
  on.image_kernels = off.image_kernels = kernels ? 2 : 0;
  on.window_halve = halve;
  on.window_zero = zero;
  off.gating = false;
  TorchEvaluator gated = tiny(on), plain = tiny(off);
  const int n = 64;
  auto o = std::make_shared<sim::Observation>();
  o->size = n;
  o->color.assign(3 * n * n, 100);
  o->height.assign(n * n, 0.0f);
  o->mask.assign(n * n, 0);
  for (int r = 20; r < 44; ++r)
    for (int c = 20; c < 44; ++c) o->mask[r * n + c] = 1, o->height[r * n + c] = 0.04f;
  // Obstacles: a column left, a block right, some scattered pixels.
  for (int r = 10; r < 54; ++r) o->mask[r * n + 6] = 2;
  for (int r = 26; r < 34; ++r)
    for (int c = 49; c < 55; ++c) o->mask[r * n + c] = 3;
  for (int k = 0; k < 30; ++k) o->mask[((k * 37) % n) * n + (k * 53) % n] = 4;
  const auto r = gated.evaluateGrasps({{o, true}})[0], u = plain.evaluateGrasps({{o, true}})[0];
  // Orientation 4 closes along the columns in the image's own frame (no interpolation); the
  // window spans columns -20..19 and the pads -31..31 less -19..20.
  const int a = 4;
  GateCounts k;
  for (int row = 20; row < 44; ++row)
    for (int col = 20; col < 44; ++col) {
      if (o->mask[row * n + col] != 1) continue;  // a scattered obstacle pixel
      int other = 0, hit = 0;
      for (int dr = -6; dr <= 6; ++dr)
        for (int dc = -20; dc <= 19; ++dc) {
          const int rr = row + dr, cc = col + dc;
          if (rr >= 0 && rr < n && cc >= 0 && cc < n && o->mask[rr * n + cc] > 1) ++other;
        }
      for (int dr = -5; dr <= 5; ++dr)
        for (int dc = -31; dc <= 31; ++dc) {
          if (dc >= -19 && dc <= 20) continue;  // the free middle 40 (columns 12..51 of 63)
          const int rr = row + dr, cc = col + dc;
          if (rr >= 0 && rr < n && cc >= 0 && cc < n && o->mask[rr * n + cc] > 0) ++hit;
        }
      const double area = 13 * 40;
      const float want = hit > 0 || other > area * zero ? 0.0f : other > area * halve ? 0.5f : 1.0f;
      const size_t at = (a * n + row) * n + col;
      EXPECT_GT(u.map[at], 0.0f);
      const float got = r.map[at] / u.map[at];
      EXPECT_NEAR(got, want, 1e-4) << row << "," << col << " other " << other << " hit " << hit;
      ++k.checked;
      k.halves += want == 0.5f;
      k.zeros += want == 0.0f;
      k.window_only += hit == 0 && want < 1.0f;
    }
  return k;
}

TEST_P(GatingPaths, GatingMatchesADirectCountOfTheWindows) {
  const GateCounts k = checkGate(GetParam(), 0.05, 0.1);  // the published shares
  EXPECT_GT(k.checked, 24 * 24 - 30);
  EXPECT_GT(k.zeros, 0);
  EXPECT_GT(k.halves, 0);
  EXPECT_GT(k.window_only, 0);
  EXPECT_LT(k.zeros, k.checked);
}

// nets.window_halve / window_zero move the window's thresholds; shares of 1 leave only the
// finger check. The image kernels have the published shares alone.
TEST(TorchEvaluator, TheWindowSharesAreSettings) {
  const GateCounts off = checkGate(false, 1.0, 1.0);
  EXPECT_EQ(off.window_only, 0);
  EXPECT_EQ(off.halves, 0);
  EXPECT_GT(off.zeros, 0);  // the finger check still acts
  const GateCounts strict = checkGate(false, 0.02, 0.04);
  EXPECT_GT(strict.window_only, checkGate(false, 0.05, 0.1).window_only);
  TorchEvalConfig cfg;
  cfg.image_kernels = 2;
  cfg.window_zero = 1.0;
  EXPECT_THROW(tiny(cfg), std::invalid_argument);
  cfg.image_kernels = 1;  // on CUDA where the gate allows: here the composed ops
  EXPECT_FALSE(tiny(cfg).usesImageKernels());
  cfg = {};
  cfg.window_halve = -0.1;
  EXPECT_THROW(tiny(cfg), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(TorchEvaluator, GatingPaths, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "ImageKernels" : "ComposedOps"; });

// nets.image_kernels: the same network outputs through kernels/image_ops. Ungated maps and push
// values agree with the composed path; gated, the best grasps agree where the gate does.
// `tol` is the agreement of values (fp32 on the CPU; on CUDA cudnn may pick other algorithms
// for the two evaluators, TF32 among them), `same_pixel` whether the best grasps must share
// their pixel and angle.
void expectTheComposedPathsResults(TorchEvalConfig a, TorchEvalConfig b, double tol, bool same_pixel) {
  a.pad = b.pad = 16;
  a.image_kernels = 0;
  const auto full = clutter();
  const auto o1 = crop(*full), o2 = crop(*full, 64, 6, -4);
  for (bool gating : {false, true}) {
    a.gating = b.gating = gating;
    TorchEvaluator ea = tiny(a), eb = tiny(b);
    ASSERT_FALSE(ea.usesImageKernels());
    ASSERT_TRUE(eb.usesImageKernels());
    const auto ra = ea.evaluateGrasps({{o1, true}, {o2, true}}), rb = eb.evaluateGrasps({{o1, true}, {o2, false}});
    ASSERT_EQ(rb[0].map.size(), ra[0].map.size());
    if (!gating) {
      double worst = 0;
      for (size_t i = 0; i < ra[0].map.size(); ++i) worst = std::max(worst, double(std::abs(ra[0].map[i] - rb[0].map[i])));
      EXPECT_LT(worst, tol);
      for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(ra[i].value, rb[i].value, tol);
        if (!same_pixel) continue;
        EXPECT_EQ(ra[i].angle, rb[i].angle);
        EXPECT_EQ(ra[i].row, rb[i].row);
        EXPECT_EQ(ra[i].col, rb[i].col);
      }
    } else {
      // The gate is applied before (composed) or after (kernels) the bilinear rotation back:
      // the maps differ only near the gate's edges.
      size_t same = 0, on = 0;
      for (size_t i = 0; i < ra[0].map.size(); ++i) {
        if (o1->mask[i % (64 * 64)] != 1) continue;
        ++on;
        same += std::abs(ra[0].map[i] - rb[0].map[i]) < std::max(1e-3, tol);
      }
      EXPECT_GT(static_cast<double>(same) / on, 0.9) << same << " of " << on;
    }
    const PushQuery q{o1, {{10, 12, 0.0}, {40, 30, 1.0}, {50, 20, -2.0}, {33, 33, 2.5}}};
    const auto pa = ea.evaluatePushes({q}), pb = eb.evaluatePushes({q});
    for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(pa[0][i], pb[0][i], std::min(tol, 1e-5 + tol / 10));
  }
}

TEST(TorchEvaluator, TheImageKernelsGiveTheComposedPathsResults) {
  TorchEvalConfig b;
  EXPECT_FALSE(tiny(b).usesImageKernels());  // the default, on the CPU: the composed ops
  b.image_kernels = 2;
  expectTheComposedPathsResults({}, b, 1e-4, true);
  TorchEvalConfig bad = b;
  bad.finger_check = "heightmap";
  EXPECT_THROW(tiny(bad), std::invalid_argument);
  bad.image_kernels = 3;
  bad.finger_check = "published";
  EXPECT_THROW(tiny(bad), std::invalid_argument);
}

// On CUDA the default evaluator runs the fused kernels (nets.image_kernels 1), and the composed
// path is there with image_kernels 0; another gate falls back to the composed path.
TEST(TorchEvaluator, TheDefaultOnCudaIsTheImageKernels) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no GPU";
  TorchEvalConfig a, b;
  a.device = b.device = "cuda";
  expectTheComposedPathsResults(a, b, 2e-3, false);
  b.finger_check = "heightmap";
  EXPECT_FALSE(tiny(b).usesImageKernels());
}

// With the window (the whole 224 x 224 observation, nets.window 160 of 320): the kernel path
// places it as the default path does and gets the same ungated maps.
TEST(TorchEvaluator, TheImageKernelsSeeTheSameWindow) {
  TorchEvalConfig a, b;
  a.gating = b.gating = false;
  b.image_kernels = 2;
  TorchEvaluator ea = tiny(a), eb = tiny(b);
  const auto obs = clutter();
  const auto ra = ea.evaluateGrasps({{obs, true}})[0], rb = eb.evaluateGrasps({{obs, true}})[0];
  double worst = 0;
  for (size_t i = 0; i < ra.map.size(); ++i) worst = std::max(worst, double(std::abs(ra.map[i] - rb.map[i])));
  EXPECT_LT(worst, 1e-4);
  EXPECT_NEAR(ra.value, rb.value, 1e-4);
  EXPECT_EQ(ra.angle, rb.angle);
  EXPECT_EQ(ra.row, rb.row);
  EXPECT_EQ(ra.col, rb.col);
  double windowed = 0;
  for (const auto& [name, v] : eb.graspProfile())
    if (name == "windowed") windowed = v;
  EXPECT_EQ(windowed, 1.0);
}

// nets.render_states: queries carrying states are drawn by the evaluator (kernels::rasterize),
// beside queries carrying observations in the same batch, with the results of the renderer's
// observations; the drawing comes back where asked for.
TEST(TorchEvaluator, TheImageKernelsDrawTheStatesTheRendererDraws) {
  sim::World w;
  const sim::State s1 = w.load(sim::testing::scene(
      {object(ShapeType::Cube, 0.50, 0.0), object(ShapeType::Rect, 0.44, 0.03, 0.4),
       object(ShapeType::Cylinder, 0.56, -0.05)}));
  const sim::State s2 = w.load(sim::testing::scene(
      {object(ShapeType::Cylinder, 0.47, 0.02), object(ShapeType::Cube, 0.53, 0.02, 0.3),
       object(ShapeType::Rect, 0.47, -0.04, 1.2)}));
  const sim::Renderer renderer;
  const auto o1 = std::make_shared<const sim::Observation>(renderer.render(s1));
  const auto o2 = std::make_shared<const sim::Observation>(renderer.render(s2));
  TorchEvalConfig cfg;
  cfg.image_kernels = 2;
  cfg.render_states = true;
  TorchEvaluator ev = tiny(cfg);
  ASSERT_TRUE(ev.rendersStates());
  GraspQuery d1, d2;
  d1.state = std::make_shared<const sim::State>(s1), d1.want_obs = true, d1.want_map = true;
  d2.state = std::make_shared<const sim::State>(s2);
  const auto drawn = ev.evaluateGrasps({d1, {o2, false}, d2});
  const auto seen = ev.evaluateGrasps({{o1, true}, {o2, false}, {o2, false}});
  ASSERT_EQ(drawn.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(drawn[i].value, seen[i].value, 1e-4) << i;
    EXPECT_EQ(drawn[i].angle, seen[i].angle) << i;
    EXPECT_EQ(drawn[i].row, seen[i].row) << i;
    EXPECT_EQ(drawn[i].col, seen[i].col) << i;
  }
  EXPECT_GT(seen[0].value, 0.0f);
  ASSERT_EQ(drawn[0].map.size(), seen[0].map.size());
  double worst = 0;
  for (size_t i = 0; i < seen[0].map.size(); ++i)
    worst = std::max(worst, double(std::abs(drawn[0].map[i] - seen[0].map[i])));
  EXPECT_LT(worst, 1e-4);
  ASSERT_TRUE(drawn[0].obs);
  EXPECT_FALSE(drawn[1].obs);
  EXPECT_FALSE(drawn[2].obs);
  EXPECT_EQ(drawn[0].obs->mask, o1->mask);
  EXPECT_EQ(drawn[0].obs->color, o1->color);
  ASSERT_EQ(drawn[0].obs->height.size(), o1->height.size());
  for (size_t i = 0; i < o1->height.size(); ++i) ASSERT_NEAR(drawn[0].obs->height[i], o1->height[i], 1e-5) << i;
  // All drawn: the same values again.
  const auto all = ev.evaluateGrasps({d2, d1});
  EXPECT_NEAR(all[0].value, seen[2].value, 1e-4);
  EXPECT_NEAR(all[1].value, seen[0].value, 1e-4);
  // A state needs render_states; render_states needs the image kernels; a query needs one or the other.
  TorchEvalConfig plain;
  plain.image_kernels = 2;
  TorchEvaluator ep = tiny(plain);
  EXPECT_FALSE(ep.rendersStates());
  EXPECT_THROW(ep.evaluateGrasps({d1}), std::invalid_argument);
  EXPECT_THROW(ev.evaluateGrasps({GraspQuery{}}), std::invalid_argument);
  TorchEvalConfig bad;
  bad.render_states = true;
  EXPECT_THROW(tiny(bad), std::invalid_argument);
}

TEST(TorchEvaluator, EightCallersThroughTheServerGetTheirUnbatchedResults) {
  TorchEvalConfig cfg;
  cfg.pad = 16;
  TorchEvaluator ev = tiny(cfg);
  const auto obs = crop(*clutter());
  std::vector<std::shared_ptr<const sim::Observation>> views;
  for (int k = 0; k < 8; ++k) {
    auto o = std::make_shared<sim::Observation>(*obs);
    for (float& h : o->height) h *= 1.0f + 0.1f * k;  // eight different inputs
    views.push_back(o);
  }
  std::vector<float> direct;
  for (const auto& v : views) direct.push_back(ev.evaluateGrasps({{v, false}}).front().value);
  BatchingServer server({&ev}, {8, 50.0});
  std::vector<std::future<GraspResult>> fs(8);
  std::vector<std::thread> ts;
  for (int k = 0; k < 8; ++k) ts.emplace_back([&, k] { fs[k] = server.submitGrasp({views[k], false}); });
  for (auto& t : ts) t.join();
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(fs[k].get().value, direct[k], 1e-5) << k;
}

// nets.prepare_grasps: queries packed by their callers (prepareGrasp) give the results of
// queries packed by the evaluator, on the composed path and through the image kernels, also in
// a batch that mixes both kinds; with the setting off nothing is prepared.
TEST(TorchEvaluator, PreparedGraspQueriesGiveTheResultsOfUnpreparedOnes) {
  for (const int kernels : {0, 2}) {
    TorchEvalConfig cfg;
    cfg.pad = 16;
    cfg.image_kernels = kernels;
    TorchEvaluator ev = tiny(cfg);
    const auto obs = crop(*clutter());
    auto other = std::make_shared<sim::Observation>(*obs);
    for (float& h : other->height) h *= 1.3f;
    const std::vector<GraspQuery> plain = {{obs, true}, {other, false}, {obs, false}};
    std::vector<GraspQuery> prepared = plain;
    for (GraspQuery& q : prepared) {
      ev.prepareGrasp(q);
      ASSERT_TRUE(q.prepared) << kernels;
    }
    std::vector<GraspQuery> mixed = prepared;
    mixed[1].prepared = nullptr;
    const auto a = ev.evaluateGrasps(plain), b = ev.evaluateGrasps(prepared), c = ev.evaluateGrasps(mixed);
    for (size_t k = 0; k < plain.size(); ++k) {
      EXPECT_FLOAT_EQ(a[k].value, b[k].value) << kernels << " " << k;
      EXPECT_EQ(a[k].row, b[k].row);
      EXPECT_EQ(a[k].col, b[k].col);
      EXPECT_EQ(a[k].angle, b[k].angle);
      EXPECT_FLOAT_EQ(a[k].value, c[k].value);
    }
    ASSERT_EQ(a[0].map.size(), b[0].map.size());
    for (size_t i = 0; i < a[0].map.size(); ++i) ASSERT_FLOAT_EQ(a[0].map[i], b[0].map[i]) << i;
    EXPECT_NE(a[0].value, a[1].value);  // the two observations differ, so the test can tell
  }
  TorchEvalConfig off;
  off.prepare_grasps = false;
  GraspQuery q{crop(*clutter()), false};
  tiny(off).prepareGrasp(q);
  EXPECT_FALSE(q.prepared);
}

TEST(TorchEvaluator, RejectsBadSettings) {
  auto g = std::make_shared<Network>(gpnSpec(0.125), 1);
  TorchEvalConfig cfg;
  cfg.precision = "fp8";
  EXPECT_THROW(TorchEvaluator(g, nullptr, cfg), std::invalid_argument);
  cfg.precision = "fp16";  // reduced precision on the CPU
  EXPECT_THROW(TorchEvaluator(g, nullptr, cfg), std::invalid_argument);
  cfg = {};
  cfg.device = "tpu";
  EXPECT_THROW(TorchEvaluator(g, nullptr, cfg), std::invalid_argument);
  EXPECT_THROW(TorchEvaluator(nullptr, g, TorchEvalConfig{}), std::invalid_argument);  // a GPN as PPN
  cfg = {};
  cfg.poll_us = -1;
  EXPECT_THROW(TorchEvaluator(g, nullptr, cfg), std::invalid_argument);
  cfg.poll_us = 50;  // two ways to wait at once
  cfg.blocking_sync = true;
  EXPECT_THROW(TorchEvaluator(g, nullptr, cfg), std::invalid_argument);
  cfg.blocking_sync = false;  // polling alone is fine (on the CPU it does nothing)
  EXPECT_NO_THROW(TorchEvaluator(g, nullptr, cfg));
}

// A CPU evaluator sets LibTorch's threads from nets.cpu_threads (0: every core); LibTorch's own
// default was 1 on the 2-core development machine.
TEST(TorchEvaluator, OnTheCpuSetsLibTorchsThreads) {
  const int before = at::get_num_threads();
  TorchEvalConfig cfg;
  cfg.cpu_threads = 3;
  tiny(cfg);
  EXPECT_EQ(at::get_num_threads(), 3);
  cfg.cpu_threads = 0;
  tiny(cfg);
  EXPECT_EQ(at::get_num_threads(), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  EXPECT_THROW(setCpuThreads(-1), std::invalid_argument);
  setCpuThreads(before);
}

}  // namespace
}  // namespace nets

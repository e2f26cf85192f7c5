// The image kernels' CPU references (kernels/image_ops.h): against the networks' rotation,
// the renderer, the same operations composed from torch ops, and hand-made cases; and, where
// CUDA runs, every CUDA kernel against its reference.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "kernels/image_ops.h"
#include "nets/kernel_inputs.h"
#include "nets/rotation.h"
#include "sim/case_generator.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace {

using torch::Tensor;

double maxAbs(const Tensor& a, const Tensor& b) { return (a - b).abs().max().item<double>(); }
double mismatch(const Tensor& a, const Tensor& b) {
  return (a != b).to(torch::kFloat64).mean().item<double>();
}

TEST(ImageOps, RotatePadIsTheNetworksRotationOfThePaddedImage) {
  torch::manual_seed(3);
  const int64_t n = 40, pad = 12, big = n + 2 * pad, k = 16;
  const Tensor x = torch::rand({2, 2, n, n});
  const Tensor r = kernels::rotatePad(x, k, pad, /*nearest_channels=*/0b10);
  ASSERT_EQ(r.sizes(), (std::vector<int64_t>{2 * k, 2, big, big}));
  // Frame a of state 1, channel 0 (bilinear) and channel 1 (nearest), as nets rotates them.
  const Tensor padded = torch::constant_pad_nd(x, {pad, pad, pad, pad}).contiguous();
  for (int64_t a : {0, 3, 7, 12}) {
    for (int64_t c : {0, 1}) {
      const Tensor img = padded[1][c].contiguous();
      const std::vector<float> v(img.data_ptr<float>(), img.data_ptr<float>() + big * big);
      const std::vector<float> want = nets::rotateImage(v, static_cast<int>(big), kernels::graspAngle(a, k), c == 1);
      const Tensor w = torch::tensor(want).view({big, big});
      if (c == 0) EXPECT_LT(maxAbs(r[k + a][c], w), 1e-4) << "angle " << a;
      else EXPECT_LT(mismatch(r[k + a][c], w), 0.002) << "angle " << a;
    }
  }
  // The composed torch ops agree.
  const Tensor comp = kernels::composed::rotatePad(x, k, pad, 0b10);
  EXPECT_LT(maxAbs(r.select(1, 0), comp.select(1, 0)), 1e-4);
  EXPECT_LT(mismatch(r.select(1, 1), comp.select(1, 1)), 0.002);
}

TEST(ImageOps, ExplicitFramesAreTheGraspFramesAtTheirAngles) {
  const Tensor x = torch::rand({3, 1, 24, 24});
  const Tensor all = kernels::rotatePad(x, 16, 8, 0);
  const Tensor src = torch::tensor({2, 0, 2}, torch::kInt64);
  const Tensor phis = torch::tensor({kernels::graspAngle(5, 16), kernels::graspAngle(0, 16), kernels::graspAngle(9, 16)},
                                    torch::kFloat64);
  const Tensor f = kernels::rotateFrames(x, src, phis, 8, 0);
  EXPECT_EQ(maxAbs(f[0], all[2 * 16 + 5]), 0.0);
  EXPECT_EQ(maxAbs(f[1], all[0]), 0.0);
  EXPECT_EQ(maxAbs(f[2], all[2 * 16 + 9]), 0.0);
  EXPECT_THROW(kernels::rotateFrames(x, torch::tensor({3}, torch::kInt64), torch::tensor({0.0}, torch::kFloat64), 8, 0),
               std::invalid_argument);
  try {
    kernels::rotatePad(torch::rand({2, 24, 24}), 16, 8, 0);
    FAIL() << "a 3-d input was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rotate_pad: x must be [B, C, n, n]"), std::string::npos) << e.what();
  }
}

// nets.window: each frame only a window of its rotated frame, and back from the windows.
TEST(ImageOps, WindowsAreTheirPartOfTheWholeFrame) {
  const int64_t n = 40, pad = 12, big = n + 2 * pad, k = 16, w = 32;
  const Tensor x = torch::rand({2, 2, n, n});
  const Tensor whole = kernels::rotatePad(x, k, pad, 0b10);
  const Tensor corners = torch::randint(0, big - w + 1, {2 * k, 2}, torch::kInt64);
  const Tensor win = kernels::rotatePad(x, k, pad, 0b10, &corners, w);
  ASSERT_EQ(win.sizes(), (std::vector<int64_t>{2 * k, 2, w, w}));
  for (int64_t j = 0; j < 2 * k; ++j) {
    const int64_t r0 = corners[j][0].item<int64_t>(), c0 = corners[j][1].item<int64_t>();
    EXPECT_EQ(maxAbs(win[j], whole[j].narrow(1, r0, w).narrow(2, c0, w)), 0.0) << "frame " << j;
  }
  // Maps that are zero outside the windows come back the same from the windows alone.
  Tensor maps = torch::zeros({2 * k, big, big});
  for (int64_t j = 0; j < 2 * k; ++j) {
    const int64_t r0 = corners[j][0].item<int64_t>(), c0 = corners[j][1].item<int64_t>();
    maps[j].narrow(0, r0, w).narrow(1, c0, w).copy_(torch::rand({w, w}));
  }
  Tensor wmaps = torch::empty({2 * k, w, w});
  for (int64_t j = 0; j < 2 * k; ++j)
    wmaps[j].copy_(maps[j].narrow(0, corners[j][0].item<int64_t>(), w).narrow(1, corners[j][1].item<int64_t>(), w));
  EXPECT_EQ(maxAbs(kernels::unrotateCrop(wmaps, k, pad, &corners, big), kernels::unrotateCrop(maps, k, pad)), 0.0);
  const Tensor outside = torch::full({2 * k, 2}, big - w + 1, torch::kInt64);
  EXPECT_THROW(kernels::rotatePad(x, k, pad, 0, &outside, w), std::invalid_argument);
  EXPECT_THROW(kernels::rotatePad(x, k, pad, 0, nullptr, w), std::invalid_argument);
}

TEST(ImageOps, UnrotateCropUndoesRotatePadAndMatchesTheComposedOps) {
  // A smooth image survives the round trip (two bilinear resamplings) nearly unchanged.
  const int64_t n = 48, pad = 16, k = 16;
  const Tensor ii = torch::arange(n, torch::kFloat32);
  const Tensor img = (torch::sin(ii / 7).view({n, 1}) * torch::cos(ii / 5).view({1, n})).view({1, 1, n, n});
  const Tensor frames = kernels::rotatePad(img, k, pad, 0);
  const Tensor back = kernels::unrotateCrop(frames.squeeze(1), k, pad);
  ASSERT_EQ(back.sizes(), (std::vector<int64_t>{1, k, n, n}));
  const Tensor inner = back.narrow(2, 2, n - 4).narrow(3, 2, n - 4);
  EXPECT_LT(maxAbs(inner, img.view({1, 1, n, n}).narrow(2, 2, n - 4).narrow(3, 2, n - 4).expand({1, k, n - 4, n - 4})),
            0.02);
  const Tensor maps = torch::rand({2 * k, n + 2 * pad, n + 2 * pad});
  EXPECT_LT(maxAbs(kernels::unrotateCrop(maps, k, pad), kernels::composed::unrotateCrop(maps, k, pad)), 1e-4);
  EXPECT_THROW(kernels::unrotateCrop(torch::rand({15, 80, 80}), k, pad), std::invalid_argument);
}

// A target square alone, then ringed by another object.
struct GraspScene {
  Tensor maps, ids;
};
GraspScene graspScene(bool ring) {
  const int64_t n = 96, k = 16;
  Tensor ids = torch::zeros({1, n, n}, torch::kUInt8);
  ids.narrow(1, 43, 10).narrow(2, 43, 10).fill_(1);  // the target, rows/cols 43..52
  if (ring) {
    // A square annulus 22..28 px from the target's centre: under every finger pad.
    Tensor r = ids[0];
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < n; ++j) {
        const int64_t d = std::max(std::abs(i - 48), std::abs(j - 48));
        if (d >= 22 && d <= 28) r[i][j] = 2;
      }
  }
  torch::manual_seed(5);
  return {torch::rand({1, k, n, n}), ids};
}

TEST(ImageOps, GraspReduceTruncatesToTheTargetAndGatesByTheFingers) {
  kernels::GateSpec spec;
  spec.pad = 32;
  // Alone: every target pixel keeps its value; the best is the map's max over the target.
  GraspScene s = graspScene(false);
  Tensor gated;
  const Tensor best = kernels::graspReduce(s.maps, s.ids, spec, &gated);
  const Tensor on = (s.ids == 1).unsqueeze(1).to(torch::kFloat32);
  EXPECT_EQ(maxAbs(gated, s.maps * on), 0.0);
  const Tensor flat = (s.maps * on).view({-1});
  const int64_t arg = flat.argmax().item<int64_t>();
  EXPECT_FLOAT_EQ(best[0][0].item<float>(), flat[arg].item<float>());
  EXPECT_EQ(best[0][3].item<float>(), static_cast<float>(arg / (96 * 96)));
  EXPECT_EQ(best[0][1].item<float>(), static_cast<float>((arg % (96 * 96)) / 96));
  EXPECT_EQ(best[0][2].item<float>(), static_cast<float>(arg % 96));
  // Ringed: the fingers land on the ring at every angle, so everything is gated off; the best is
  // then 0 at the first target pixel.
  s = graspScene(true);
  const Tensor b2 = kernels::graspReduce(s.maps, s.ids, spec, &gated);
  EXPECT_EQ(gated.abs().max().item<float>(), 0.0f);
  EXPECT_EQ(b2[0][0].item<float>(), 0.0f);
  EXPECT_EQ(b2[0][1].item<float>(), 43.0f);
  EXPECT_EQ(b2[0][2].item<float>(), 43.0f);
  EXPECT_EQ(b2[0][3].item<float>(), 0.0f);
  // Without gating the ring does not matter.
  spec.gating = false;
  const Tensor b3 = kernels::graspReduce(s.maps, s.ids, spec);
  EXPECT_FLOAT_EQ(b3[0][0].item<float>(), best[0][0].item<float>());
  // No target at all.
  const Tensor none = kernels::graspReduce(s.maps, torch::zeros({1, 96, 96}, torch::kUInt8), spec);
  EXPECT_EQ(none[0][1].item<float>(), -1.0f);
  try {
    kernels::graspReduce(s.maps, torch::zeros({1, 90, 96}, torch::kUInt8), spec);
    FAIL() << "mismatched ids were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grasp_reduce: maps"), std::string::npos) << e.what();
  }
}

// Rendered states of generated cases, with their observations.
struct Rendered {
  std::vector<sim::State> states;
  std::vector<sim::Observation> obs;
};
Rendered renderedStates(int count, bool adversarial = true) {
  Rendered r;
  sim::SimConfig cfg;
  sim::World world(cfg);
  const sim::Renderer renderer(cfg.workspace);
  for (int i = 0; i < count; ++i) {
    sim::CaseGeneratorConfig gc;
    gc.adversarial = adversarial;
    if (!adversarial) {  // loose scenes, where some grasps pass the gate
      gc.min_objects = 3, gc.max_objects = 4;
      gc.gather_steps = 0;
    }
    const sim::State st = world.load(std::make_shared<const sim::Scene>(sim::generateCase(100, i, gc, cfg).scene));
    r.states.push_back(st);
    r.obs.push_back(renderer.render(st));
  }
  return r;
}

TEST(ImageOps, GraspReduceOnRenderedStatesMatchesTheComposedOps) {
  const Rendered r = renderedStates(3, /*adversarial=*/false);
  Tensor heights, masks;
  nets::packObservations(r.obs, heights, masks);
  torch::manual_seed(9);
  const Tensor maps = torch::rand({3, 16, 224, 224});
  const kernels::GateSpec spec;
  Tensor g_ref, g_comp;
  const Tensor b_ref = kernels::graspReduce(maps, masks, spec, &g_ref);
  const Tensor b_comp = kernels::composed::graspReduce(maps, masks, spec, &g_comp);
  // The same gate but for pixels whose nearest source sits on a rounding tie.
  EXPECT_LT(mismatch(g_ref, g_comp), 1e-4);
  EXPECT_LT(maxAbs(b_ref.select(1, 0), b_comp.select(1, 0)), 1e-6);
  // Some grasps survive the gate and some are cut (the test would show nothing otherwise).
  const Tensor on = (masks == 1).unsqueeze(1).expand_as(maps);
  const double kept = (g_ref.masked_select(on) > 0).to(torch::kFloat64).mean().item<double>();
  EXPECT_GT(kept, 0.0);
  EXPECT_LT(kept, 1.0);
}

TEST(ImageOps, SpreadLabelsCoverThePatchZeroInsideObjectsAndWeighByKind) {
  const int64_t S = 8;
  Tensor objects = torch::zeros({3, S, S}, torch::kUInt8);
  objects[0][1][1] = 1;  // inside an object: value 0, still labelled
  const Tensor starts = torch::tensor({0, 0, 4, 5, 7, 3}, torch::kInt64).view({3, 2});
  const Tensor values = torch::tensor({0.8f, 0.5f, 1.1f});
  const Tensor visits = torch::tensor({6.0f, 2.0f, 9.0f});
  const Tensor kinds = torch::tensor({0, 1, 2}, torch::kInt64);
  const Tensor out = kernels::spreadLabels(objects, starts, values, visits, kinds);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, 3, S, S}));
  // Label 0 at the corner: 4 pixels of its patch in the image, one inside an object.
  EXPECT_EQ((out[1][0] > 0).sum().item<int64_t>(), 4);
  EXPECT_FLOAT_EQ(out[0][0][0][0].item<float>(), 0.8f);
  EXPECT_FLOAT_EQ(out[0][0][1][1].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(out[1][0][1][1].item<float>(), 6.0f);
  EXPECT_FLOAT_EQ(out[0][0][2][2].item<float>(), 0.0f);  // outside the patch
  EXPECT_FLOAT_EQ(out[1][0][2][2].item<float>(), 0.0f);
  // Label 1, a collision: the whole patch, weight 0.001.
  EXPECT_EQ((out[1][1] > 0).sum().item<int64_t>(), 9);
  EXPECT_FLOAT_EQ(out[1][1][4][5].item<float>(), static_cast<float>(kernels::kCollisionLabelWeight));
  EXPECT_FLOAT_EQ(out[0][1][3][6].item<float>(), 0.5f);
  // Label 2 on the last row, into thin air: 6 pixels, weight 0.0001.
  EXPECT_EQ((out[1][2] > 0).sum().item<int64_t>(), 6);
  EXPECT_FLOAT_EQ(out[1][2][7][3].item<float>(), static_cast<float>(kernels::kAirLabelWeight));
  EXPECT_EQ(maxAbs(out, kernels::composed::spreadLabels(objects, starts, values, visits, kinds)), 0.0);
  EXPECT_THROW(kernels::spreadLabels(objects, starts, values, visits, torch::tensor({0, 1, 3}, torch::kInt64)),
               std::invalid_argument);
}

TEST(ImageOps, RasterizeDrawsWhatTheRendererDraws) {
  const Rendered r = renderedStates(4);
  Tensor v, t, rg, poses, shapes, colors, mask, color;
  nets::packMeshes(v, t, rg);
  nets::packStates(r.states, poses, shapes, colors);
  const Tensor h = kernels::rasterize(v, t, rg, poses, shapes, colors, nets::rasterSpec(sim::Workspace{}), &mask,
                                      &color);
  ASSERT_EQ(h.sizes(), (std::vector<int64_t>{4, 224, 224}));
  for (int b = 0; b < 4; ++b) {
    const sim::Observation& o = r.obs[b];
    const Tensor hw = torch::from_blob(const_cast<float*>(o.height.data()), {224, 224}, torch::kFloat32);
    const Tensor mw = torch::from_blob(const_cast<uint8_t*>(o.mask.data()), {224, 224}, torch::kUInt8);
    const Tensor cw = torch::from_blob(const_cast<uint8_t*>(o.color.data()), {224, 224, 3}, torch::kUInt8);
    // Heights within 10 um (Eigen may order the pose's float products differently).
    EXPECT_LT(maxAbs(h[b], hw), 1e-5) << "state " << b;
    EXPECT_EQ(mismatch(mask[b], mw), 0.0) << "state " << b;
    EXPECT_EQ(mismatch(color[b], cw), 0.0) << "state " << b;
    EXPECT_GT((mask[b] == 1).sum().item<int64_t>(), 50) << "the target is drawn";
  }
  // A state with fewer objects leaves the rest of its row absent; bad shapes are errors.
  Tensor shapes2 = shapes.clone();
  shapes2[0].narrow(0, 1, shapes.size(1) - 1).fill_(-1);
  const Tensor h2 = kernels::rasterize(v, t, rg, poses, shapes2, colors, nets::rasterSpec(sim::Workspace{}),
                                       &mask, &color);
  EXPECT_EQ(mask[0].max().item<int64_t>(), 1);
  shapes2[0][0] = 99;
  EXPECT_THROW(kernels::rasterize(v, t, rg, poses, shapes2, colors, nets::rasterSpec(sim::Workspace{}), &mask,
                                  &color),
               std::invalid_argument);
}

// On the CUDA host: every kernel against its CPU reference, on random and rendered inputs.
TEST(ImageOpsCuda, EveryKernelMatchesItsReference) {
  if (!kernels::kernelsOnCuda() || !torch::cuda::is_available()) GTEST_SKIP() << "no CUDA kernels or no GPU";
  const torch::Device dev(torch::kCUDA, 0);
  torch::manual_seed(11);
  const Rendered r = renderedStates(6);
  Tensor heights, masks;
  nets::packObservations(r.obs, heights, masks);
  // rotate_pad / rotate_frames / unrotate_crop: 4 channels, the last nearest (a mask).
  const Tensor x = torch::cat({torch::rand({6, 3, 224, 224}), heights.unsqueeze(1)}, 1);
  x.select(1, 3).copy_(masks.to(torch::kFloat32));
  const Tensor rp = kernels::rotatePad(x, 16, 48, 0b1000), rp_d = kernels::rotatePad(x.to(dev), 16, 48, 0b1000).cpu();
  EXPECT_LT(maxAbs(rp.narrow(1, 0, 3), rp_d.narrow(1, 0, 3)), 1e-5);
  EXPECT_LT(mismatch(rp.select(1, 3), rp_d.select(1, 3)), 1e-5);
  const Tensor src = torch::randint(0, 6, {40}, torch::kInt64), phis = torch::rand({40}, torch::kFloat64) * 6.28;
  EXPECT_LT(maxAbs(kernels::rotateFrames(x, src, phis, 48, 0b1000).narrow(1, 0, 3),
                   kernels::rotateFrames(x.to(dev), src.to(dev), phis.to(dev), 48, 0b1000).cpu().narrow(1, 0, 3)),
            1e-5);
  const Tensor maps = torch::rand({6 * 16, 320, 320});
  const Tensor un = kernels::unrotateCrop(maps, 16, 48);
  EXPECT_LT(maxAbs(un, kernels::unrotateCrop(maps.to(dev), 16, 48).cpu()), 1e-5);
  // The same through windows (nets.window = 160).
  const Tensor corners = torch::randint(0, 5, {6 * 16, 2}, torch::kInt64) * 32;
  EXPECT_LT(maxAbs(kernels::rotatePad(x, 16, 48, 0b1000, &corners, 160).narrow(1, 0, 3),
                   kernels::rotatePad(x.to(dev), 16, 48, 0b1000, &corners, 160).cpu().narrow(1, 0, 3)),
            1e-5);
  const Tensor wm = torch::rand({6 * 16, 160, 160});
  EXPECT_LT(maxAbs(kernels::unrotateCrop(wm, 16, 48, &corners, 320),
                   kernels::unrotateCrop(wm.to(dev), 16, 48, &corners, 320).cpu()),
            1e-5);
  // grasp_reduce, gated and not.
  for (bool gating : {true, false}) {
    kernels::GateSpec spec;
    spec.gating = gating;
    Tensor g, g_d;
    const Tensor b = kernels::graspReduce(un, masks, spec, &g);
    const Tensor b_d = kernels::graspReduce(un.to(dev), masks.to(dev), spec, &g_d).cpu();
    EXPECT_LT(maxAbs(g, g_d.cpu()), 1e-6) << "gating " << gating;
    EXPECT_EQ(maxAbs(b, b_d), 0.0) << "gating " << gating;
  }
  // spread_labels.
  const int64_t L = 50;
  const Tensor objects = (torch::rand({L, 320, 320}) > 0.7).to(torch::kUInt8);
  const Tensor starts = torch::randint(-1, 321, {L, 2}, torch::kInt64);
  const Tensor values = torch::rand({L}), visits = torch::randint(1, 20, {L}).to(torch::kFloat32);
  const Tensor kinds = torch::randint(0, 3, {L}, torch::kInt64);
  EXPECT_EQ(maxAbs(kernels::spreadLabels(objects, starts, values, visits, kinds),
                   kernels::spreadLabels(objects.to(dev), starts.to(dev), values.to(dev), visits.to(dev), kinds.to(dev))
                       .cpu()),
            0.0);
  // rasterize.
  Tensor v, t, rg, poses, shapes, colors, m1, c1, m2, c2;
  nets::packMeshes(v, t, rg);
  nets::packStates(r.states, poses, shapes, colors);
  const kernels::RasterSpec rs = nets::rasterSpec(sim::Workspace{});
  const Tensor h1 = kernels::rasterize(v, t, rg, poses, shapes, colors, rs, &m1, &c1);
  const Tensor h2 = kernels::rasterize(v.to(dev), t.to(dev), rg.to(dev), poses.to(dev), shapes.to(dev), colors.to(dev),
                                       rs, &m2, &c2);
  EXPECT_EQ(maxAbs(h1, h2.cpu()), 0.0);
  EXPECT_EQ(mismatch(m1, m2.cpu()), 0.0);
  EXPECT_EQ(mismatch(c1, c2.cpu()), 0.0);
}

}  // namespace

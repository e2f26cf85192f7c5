// `moretree bench kernels`: per image kernel (kernels/image_ops.h) and batch size, the CUDA
// kernel's time, the CPU reference's, and the same operation composed from generic torch ops
// on the same device, on rendered states of generated cases.
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "kernels/image_ops.h"
#include "nets/kernel_inputs.h"
#include "nets/torch_evaluator.h"
#include "sim/case_generator.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace experiments {
namespace {

using nlohmann::json;
using torch::Tensor;

// Mean seconds per call of fn over `iters` calls after one untimed call, synchronised on CUDA.
double timeIt(const std::function<void()>& fn, int iters, bool cuda) {
  fn();
  if (cuda) torch::cuda::synchronize();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < iters; ++i) fn();
  if (cuda) torch::cuda::synchronize();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / iters;
}

std::string ms(const std::optional<double>& s) {
  if (!s) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", 1e3 * *s);
  return buf;
}

json optJson(const std::optional<double>& v, double scale = 1.0) {
  json j;  // null
  if (v.has_value()) j = scale * v.value();
  return j;
}
json msJson(const std::optional<double>& s) { return optJson(s, 1e3); }

}  // namespace

int benchKernels(int argc, char** argv) {
  cxxopts::Options opts("moretree bench kernels",
                        "Per image kernel and batch: the CUDA kernel, the CPU reference and the same operation "
                        "composed from torch ops on the device (ms per call)");
  opts.add_options()("device", "cpu | cuda | cuda:N", cxxopts::value<std::string>()->default_value("cpu"))
      ("batch", "states per call, comma-separated", cxxopts::value<std::string>()->default_value("1,16,64,256"))
      ("iterations", "timed calls per point", cxxopts::value<int>()->default_value("5"))
      ("cpu-max-batch", "the CPU references run up to this batch (they are loops, for correctness)",
       cxxopts::value<int>()->default_value("16"))
      ("states", "distinct generated states the batches cycle through", cxxopts::value<int>()->default_value("8"))
      ("out", "JSON results", cxxopts::value<std::string>()->default_value("runs/bench_kernels.json"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  const std::vector<int> batches = parseIntList(args["batch"].as<std::string>(), "--batch");
  const int iters = args["iterations"].as<int>(), cpu_max = args["cpu-max-batch"].as<int>();
  const int distinct = args["states"].as<int>();
  if (iters < 1 || iters > 100000) throw std::invalid_argument("--iterations: expected 1..100000");
  if (distinct < 1 || distinct > 1000) throw std::invalid_argument("--states: expected 1..1000");
  for (int b : batches)
    if (b < 1 || b > 4096) throw std::invalid_argument("--batch: expected 1..4096");
  const torch::Device dev(args["device"].as<std::string>());
  const bool cuda = dev.is_cuda();
  if (cuda && !torch::cuda::is_available()) throw std::invalid_argument("--device " + dev.str() + ": no CUDA device");
  const bool kernel = cuda && kernels::kernelsOnCuda();
  if (cuda && !kernel)
    std::fprintf(stderr, "bench kernels: this build has no CUDA kernels; only the composed ops run on %s\n",
                 dev.str().c_str());
  torch::InferenceMode guard;

  // Rendered states of generated cases (the case generator's clutter).
  std::vector<sim::State> states;
  std::vector<sim::Observation> obs;
  {
    sim::World world(cfg.sim);
    const sim::Renderer renderer(cfg.sim.workspace);
    for (int i = 0; i < distinct; ++i) {
      states.push_back(world.load(
          std::make_shared<const sim::Scene>(sim::generateCase(cfg.seed, i, cfg.cases, cfg.sim).scene)));
      obs.push_back(renderer.render(states.back()));
    }
  }
  Tensor heights, masks, verts, tris, ranges;
  nets::packObservations(obs, heights, masks);
  nets::packMeshes(verts, tris, ranges);
  const int64_t n = heights.size(1), k = 16, pad = cfg.nets.pad;
  const kernels::RasterSpec rs = nets::rasterSpec(cfg.sim.workspace);
  const kernels::GateSpec gs = nets::gateSpec(cfg.nets);  // the configured gate (nets.*)
  const sim::Renderer renderer(cfg.sim.workspace);

  json rows = json::array();
  std::printf("%-26s %6s %12s %12s %12s %9s %14s\n", "kernel", "batch", "kernel ms", "cpu ref ms", "composed ms",
              "speed-up", "states/s");
  auto report = [&](const std::string& name, int b, std::optional<double> kern, std::optional<double> ref,
                    std::optional<double> comp) {
    // The device path: the kernel on CUDA, the reference on the CPU.
    const std::optional<double> path = cuda ? kern : ref;
    const std::optional<double> speedup =
        path && comp ? std::optional<double>(*comp / *path) : std::nullopt;
    char sp[32] = "-", rate[32] = "-";
    if (speedup) std::snprintf(sp, sizeof sp, "%.2fx", *speedup);
    if (path) std::snprintf(rate, sizeof rate, "%.0f", b / *path);
    std::printf("%-26s %6d %12s %12s %12s %9s %14s\n", name.c_str(), b, ms(kern).c_str(), ms(ref).c_str(),
                ms(comp).c_str(), sp, rate);
    std::fflush(stdout);
    rows.push_back({{"kernel", name}, {"batch", b}, {"device", dev.str()}, {"kernel_ms", msJson(kern)},
                    {"reference_ms", msJson(ref)}, {"composed_ms", msJson(comp)},
                    {"speedup_vs_composed", optJson(speedup)},
                    {"states_per_s", path ? optJson(b / *path) : json()}});
  };
  for (const int b : batches) {
    const Tensor pick = torch::arange(b, torch::kInt64).remainder(distinct);
    const bool ref = b <= cpu_max;
    // GPN's input: colour and height, as floats.
    torch::manual_seed(cfg.seed);
    const Tensor x = torch::cat({torch::rand({b, 3, n, n}), heights.index_select(0, pick).unsqueeze(1)}, 1);
    const Tensor ids = masks.index_select(0, pick);
    const Tensor maps_rot = torch::rand({b * k, n + 2 * pad, n + 2 * pad});
    const Tensor maps = torch::rand({b, k, n, n});
    const Tensor x_d = x.to(dev), ids_d = ids.to(dev), maps_rot_d = maps_rot.to(dev), maps_d = maps.to(dev);
    std::optional<double> kr, rr, cr, ku, ru, cu;
    if (kernel) kr = timeIt([&] { kernels::rotatePad(x_d, k, pad, 0); }, iters, true);
    if (ref) rr = timeIt([&] { kernels::rotatePad(x, k, pad, 0); }, iters, false);
    cr = timeIt([&] { kernels::composed::rotatePad(x_d, k, pad, 0); }, iters, cuda);
    report("rotate_pad", b, kr, rr, cr);
    if (kernel) ku = timeIt([&] { kernels::unrotateCrop(maps_rot_d, k, pad); }, iters, true);
    if (ref) ru = timeIt([&] { kernels::unrotateCrop(maps_rot, k, pad); }, iters, false);
    cu = timeIt([&] { kernels::composed::unrotateCrop(maps_rot_d, k, pad); }, iters, cuda);
    report("unrotate_crop", b, ku, ru, cu);
    auto sum = [](const std::optional<double>& a, const std::optional<double>& c) {
      return a && c ? std::optional<double>(*a + *c) : std::nullopt;
    };
    report("rotate_pad+unrotate_crop", b, sum(kr, ku), sum(rr, ru), sum(cr, cu));
    {
      std::optional<double> kg, rg, cg;
      if (kernel) kg = timeIt([&] { kernels::graspReduce(maps_d, ids_d, gs); }, iters, true);
      if (ref) rg = timeIt([&] { kernels::graspReduce(maps, ids, gs); }, iters, false);
      cg = timeIt([&] { kernels::composed::graspReduce(maps_d, ids_d, gs); }, iters, cuda);
      report("grasp_reduce", b, kg, rg, cg);
    }
    {
      // One label per push: its rotated frame's objects and a start near the middle.
      const int64_t S = n + 2 * pad;
      const Tensor objects = (kernels::rotatePad((ids > 0).to(torch::kFloat32).unsqueeze(1), 1, pad, 1).squeeze(1) > 0.5)
                                 .to(torch::kUInt8);
      const Tensor starts = torch::randint(S / 4, 3 * S / 4, {b, 2}, torch::kInt64);
      const Tensor values = torch::rand({b}), visits = torch::randint(1, 30, {b}).to(torch::kFloat32);
      const Tensor kinds = torch::randint(0, 3, {b}, torch::kInt64);
      const Tensor od = objects.to(dev), sd = starts.to(dev), vd = values.to(dev), nd = visits.to(dev),
                   kd = kinds.to(dev);
      std::optional<double> ks, rsp, cs;
      if (kernel) ks = timeIt([&] { kernels::spreadLabels(od, sd, vd, nd, kd); }, iters, true);
      if (ref) rsp = timeIt([&] { kernels::spreadLabels(objects, starts, values, visits, kinds); }, iters, false);
      cs = timeIt([&] { kernels::composed::spreadLabels(od, sd, vd, nd, kd); }, iters, cuda);
      report("spread_labels", b, ks, rsp, cs);
    }
    {
      std::vector<sim::State> batch;
      for (int i = 0; i < b; ++i) batch.push_back(states[i % distinct]);
      Tensor poses, shapes, colors, mask, color;
      nets::packStates(batch, poses, shapes, colors);
      const Tensor vd = verts.to(dev), td = tris.to(dev), rd = ranges.to(dev), pd = poses.to(dev),
                   shd = shapes.to(dev), cd = colors.to(dev);
      std::optional<double> kz, rz, sz;
      if (kernel) kz = timeIt([&] { kernels::rasterize(vd, td, rd, pd, shd, cd, rs, &mask, &color); }, iters, true);
      rz = timeIt([&] { kernels::rasterize(verts, tris, ranges, poses, shapes, colors, rs, &mask, &color); }, iters,
                  false);
      // The renderer the search uses today, one state after another on one thread.
      sim::Observation o;
      sz = timeIt([&] { for (const sim::State& s : batch) renderer.render(s, o); }, iters, false);
      report("rasterize", b, kz, rz, std::nullopt);
      std::printf("%-26s %6d %12s %12s %12s %9s %14.0f\n", "  (sim::Renderer, 1 thread)", b, "-", ms(sz).c_str(), "-",
                  "-", b / *sz);
      rows.back()["renderer_ms"] = msJson(sz);
    }
  }
  const std::string out = args["out"].as<std::string>();
  writeText(out, json({{"benchmark", "kernels"},
                       {"device", dev.str()},
                       {"cuda_kernels", kernel},
                       {"iterations", iters},
                       {"rows", rows}})
                     .dump(2) +
                     "\n");
  std::printf("results in %s\n", out.c_str());
  return 0;
}

}  // namespace experiments

#include "nets/torch_evaluator.h"

#include <ATen/Context.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "nets/network_impl.h"
#include "nets/rotation.h"
#include "nets/rotation_impl.h"

namespace nets {
namespace F = torch::nn::functional;
using detail::rotate;
using detail::rotationGrid;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

int64_t bucketSize(int64_t n, int64_t cap) {
  // 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, ...: at most a third wasted.
  for (int64_t p = 1;; p *= 2) {
    if (n <= p) return std::min(p, cap);
    if (n <= p + p / 2) return std::min(p + p / 2, cap);
  }
}

struct TorchEvaluator::Impl {
  TorchEvalConfig cfg;
  std::shared_ptr<Network> gpn, ppn;
  torch::Device device{torch::kCPU};
  torch::Dtype dtype = torch::kFloat32;

  // Made once on the device: each network's normalisation, and the gating kernels (a 13 x 40
  // window; 11 x 63 pads with the middle 40 columns free).
  torch::Tensor gpn_mean, gpn_stdev, ppn_mean, ppn_stdev, window, pads;

  void prepare(Network& n, torch::Tensor& mean, torch::Tensor& stdev) {
    n.impl().net->to(device, dtype);
    n.impl().net->eval();
    mean = torch::tensor(n.normalisation().mean).view({1, -1, 1, 1}).to(device);
    stdev = torch::tensor(n.normalisation().stdev).view({1, -1, 1, 1}).to(device);
  }
  torch::Tensor pushOutputs(const std::vector<PushQuery>& batch, std::vector<double>& phis, int64_t& n);
  // In passes of at most max_images; with bucketing each pass is padded (zero images, results
  // dropped) to the next of a few sizes, so that cudnn's benchmark mode tunes its kernels for
  // about 2 log2(max_images) shapes instead of every batch size the server happens to gather.
  torch::Tensor forward(Network& n, const torch::Tensor& x) {
    const bool bucket = cfg.bucket_shapes == 2 || (cfg.bucket_shapes == 1 && device.is_cuda());
    std::vector<torch::Tensor> outs;
    for (int64_t i = 0; i < x.size(0); i += cfg.max_images) {
      torch::Tensor part = x.slice(0, i, std::min<int64_t>(x.size(0), i + cfg.max_images));
      const int64_t real = part.size(0), size = bucket ? bucketSize(real, cfg.max_images) : real;
      if (size > real) {
        std::vector<int64_t> shape = part.sizes().vec();
        shape[0] = size - real;
        part = torch::cat({part, torch::zeros(shape, part.options())}, 0);
      }
      outs.push_back(n.impl().net->forward(part.to(dtype)).slice(0, 0, real).to(torch::kFloat32));
    }
    return torch::cat(outs, 0);
  }
};

TorchEvaluator::TorchEvaluator(std::shared_ptr<Network> gpn, std::shared_ptr<Network> ppn,
                               const TorchEvalConfig& cfg)
    : impl_(std::make_unique<Impl>()) {
  impl_->cfg = cfg;
  impl_->gpn = std::move(gpn);
  impl_->ppn = std::move(ppn);
  if (cfg.device != "cpu" && cfg.device.rfind("cuda", 0) != 0)
    throw std::invalid_argument("device: expected cpu or cuda[:N], got '" + cfg.device + "'");
  if (cfg.device != "cpu" && !torch::cuda::is_available())
    throw std::runtime_error("device " + cfg.device + ": no CUDA device is visible to LibTorch");
  impl_->device = torch::Device(cfg.device);
  if (cfg.precision == "fp16") impl_->dtype = torch::kHalf;
  else if (cfg.precision == "bf16") impl_->dtype = torch::kBFloat16;
  else if (cfg.precision != "fp32")
    throw std::invalid_argument("precision: expected fp32, fp16 or bf16, got '" + cfg.precision + "'");
  if (impl_->dtype != torch::kFloat32 && impl_->device.is_cpu())
    throw std::invalid_argument("precision " + cfg.precision + ": reduced precision runs on CUDA only");
  if (impl_->gpn && (impl_->gpn->spec().kind != "gpn" || impl_->gpn->spec().channels != 4))
    throw std::invalid_argument("the grasp network must be a 4-channel GPN");
  if (impl_->ppn && (impl_->ppn->spec().kind != "ppn" || impl_->ppn->spec().channels != 2))
    throw std::invalid_argument("the push network must be a 2-channel PPN");
  if (impl_->device.is_cuda()) at::globalContext().setBenchmarkCuDNN(true);
  if (impl_->gpn) impl_->prepare(*impl_->gpn, impl_->gpn_mean, impl_->gpn_stdev);
  if (impl_->ppn) impl_->prepare(*impl_->ppn, impl_->ppn_mean, impl_->ppn_stdev);
  const torch::TensorOptions fo = torch::TensorOptions().device(impl_->device).dtype(torch::kFloat32);
  impl_->window = torch::ones({1, 1, 13, 40}, fo);
  if (cfg.finger_check != "published" && cfg.finger_check != "heightmap")
    throw std::invalid_argument("finger_check: expected published or heightmap, got '" + cfg.finger_check + "'");
  if (cfg.finger_rows < 1 || cfg.finger_rows > 41 || cfg.finger_rows % 2 == 0)
    throw std::invalid_argument("finger_rows: expected an odd number in 1..41");
  impl_->pads = torch::ones({1, 1, cfg.finger_rows, 63}, fo);
  if (cfg.finger_free_px < 0 || cfg.finger_free_px > 61)
    throw std::invalid_argument("finger_free_px: expected 0..61");
  const int64_t free0 = (63 - cfg.finger_free_px + 1) / 2;
  impl_->pads.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(),
                          torch::indexing::Slice(free0, free0 + cfg.finger_free_px)}, 0.0);
}

TorchEvaluator::~TorchEvaluator() = default;

std::string TorchEvaluator::name() const {
  std::string s;
  if (impl_->gpn) s += "gpn resnet" + std::to_string(impl_->gpn->spec().depth) + " w" + std::to_string(impl_->gpn->spec().width).substr(0, 5);
  if (impl_->ppn) s += std::string(s.empty() ? "" : " + ") + "ppn resnet" + std::to_string(impl_->ppn->spec().depth) + " w" + std::to_string(impl_->ppn->spec().width).substr(0, 5);
  return s + " " + impl_->cfg.device + " " + impl_->cfg.precision;
}

double TorchEvaluator::timeForward(const std::string& kind, int images, int iterations,
                                   int warmup) {
  Network* net = kind == "gpn" ? impl_->gpn.get() : kind == "ppn" ? impl_->ppn.get() : nullptr;
  if (!net) throw std::invalid_argument("timeForward: no " + kind + " network");
  torch::InferenceMode guard;
  const int64_t big = 224 + 2 * impl_->cfg.pad;
  // In passes of at most max_images, as the evaluator runs them.
  const int64_t chunk = std::min<int64_t>(images, impl_->cfg.max_images);
  const torch::Tensor x = torch::rand({chunk, net->spec().channels, big, big},
                                      torch::TensorOptions().device(impl_->device).dtype(impl_->dtype));
  auto sync = [&] {
    if (impl_->device.is_cuda()) torch::cuda::synchronize();
  };
  auto pass = [&] {
    for (int64_t done = 0; done < images; done += chunk)
      net->impl().net->forward(done + chunk <= images ? x : x.slice(0, 0, images - done));
  };
  for (int i = 0; i < warmup; ++i) pass();
  sync();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < iterations; ++i) pass();
  sync();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
         std::max(1, iterations);
}

std::vector<GraspResult> TorchEvaluator::evaluateGrasps(const std::vector<GraspQuery>& batch) {
  if (!impl_->gpn) throw std::runtime_error("no grasp network loaded");
  if (batch.empty()) return {};
  torch::InferenceMode guard;
  Impl& m = *impl_;
  const int64_t n = batch.front().obs->size, pad = m.cfg.pad, big = n + 2 * pad;
  const int64_t b = static_cast<int64_t>(batch.size()), k = kGraspAngles;
  // [B, 4, n, n] colour (0..1) and height (m); [B, 1, n, n] masks.
  std::vector<torch::Tensor> imgs, masks;
  for (const GraspQuery& q : batch) {
    if (!q.obs || q.obs->size != n) throw std::invalid_argument("grasp batch: observations must share one size");
    const torch::Tensor rgb = torch::from_blob(const_cast<uint8_t*>(q.obs->color.data()), {n, n, 3}, torch::kUInt8)
                                  .permute({2, 0, 1}).to(torch::kFloat32) / 255.0;
    const torch::Tensor h = torch::from_blob(const_cast<float*>(q.obs->height.data()), {1, n, n}, torch::kFloat32);
    imgs.push_back(torch::cat({rgb, h}, 0));
    masks.push_back(torch::from_blob(const_cast<uint8_t*>(q.obs->mask.data()), {1, n, n}, torch::kUInt8).to(torch::kFloat32));
  }
  torch::Tensor x = (torch::stack(imgs).to(m.device) - m.gpn_mean) / m.gpn_stdev;
  torch::Tensor ids = torch::stack(masks).to(m.device);
  x = F::pad(x, F::PadFuncOptions({pad, pad, pad, pad}));
  const torch::Tensor ids_p = F::pad(ids, F::PadFuncOptions({pad, pad, pad, pad}));
  // Rotation a turns the closing axis (cos theta, sin theta) of (row, col) onto +column.
  std::vector<double> phi_v;
  for (int64_t i = 0; i < b; ++i)
    for (int64_t a = 0; a < k; ++a) phi_v.push_back(rotationToColumns(2 * kPi * a / k));
  const torch::Tensor phis = torch::tensor(phi_v, torch::kFloat64);
  const torch::TensorOptions fo = torch::TensorOptions().device(m.device).dtype(torch::kFloat32);
  const torch::Tensor grid = rotationGrid(phis, big, fo);
  const torch::Tensor xr = rotate(x.repeat_interleave(k, 0), grid, false);
  torch::Tensor out = torch::sigmoid(m.forward(*m.gpn, xr));  // [B*16, 1, big, big]
  if (m.cfg.gating) {
    // In the rotated frame the fingers close along the columns: a 13 x 40 window across them
    // counts other objects' pixels (halve above 1/20, zero above 1/10), and 11 x 63 pads with
    // the middle 40 free must not overlap anything.
    const torch::Tensor idr = rotate(ids_p.repeat_interleave(k, 0), grid, true);
    const torch::Tensor other = (idr > 1.5).to(torch::kFloat32);
    // What the finger check must not touch: any object pixel (published), or with
    // finger_check "heightmap" the pixels higher than the fingertips' depth (the target's top
    // minus grasp_depth), i.e. what the descending fingers would actually hit.
    torch::Tensor any;
    if (m.cfg.finger_check == "heightmap") {
      const torch::Tensor h = x.narrow(1, 3, 1) * m.gpn_stdev.narrow(1, 3, 1) + m.gpn_mean.narrow(1, 3, 1);
      const torch::Tensor on_target = (ids_p == 1.0);
      const torch::Tensor top = torch::where(on_target, h, torch::zeros_like(h)).amax({1, 2, 3}, true);
      const torch::Tensor z0 = (top - m.cfg.grasp_depth).clamp_min(0.001);
      const torch::Tensor obstacle = ((h > z0) & (ids_p > 0.5)).to(torch::kFloat32);
      any = (rotate(obstacle.repeat_interleave(k, 0), grid, true) > 0.5).to(torch::kFloat32);
    } else {
      any = (idr > 0.5).to(torch::kFloat32);
    }
    const torch::Tensor cnt = F::conv2d(F::pad(other, F::PadFuncOptions({20, 19, 6, 6})), m.window);
    const int64_t half = m.cfg.finger_rows / 2;
    const torch::Tensor hit = F::conv2d(F::pad(any, F::PadFuncOptions({31, 31, half, half})), m.pads);
    const double area = 13.0 * 40.0;
    torch::Tensor gate = torch::where(cnt > area / 10, torch::zeros_like(cnt),
                                      torch::where(cnt > area / 20, 0.5 * torch::ones_like(cnt), torch::ones_like(cnt)));
    gate = gate * (hit < 0.5).to(torch::kFloat32);
    out = out * gate;
  }
  // Back to the observation's frame, cropped, truncated to the target.
  const torch::Tensor back = rotationGrid(-phis, big, fo);
  out = rotate(out, back, false).view({b, k, big, big});
  out = out.slice(2, pad, pad + n).slice(3, pad, pad + n);
  out = out * (ids == 1.0).to(torch::kFloat32);  // [B, 16, n, n] * [B, 1, n, n]
  out = out.clamp(0.0, 1.0);
  const torch::Tensor flat = out.reshape({b, -1});
  const auto best = flat.max(1);
  const torch::Tensor vals = std::get<0>(best).to(torch::kCPU), idx = std::get<1>(best).to(torch::kCPU);
  torch::Tensor cpu_maps;
  std::vector<GraspResult> res(b);
  for (int64_t i = 0; i < b; ++i) {
    GraspResult& r = res[i];
    r.value = vals[i].item<float>();
    const int64_t j = idx[i].item<int64_t>();
    r.angle = static_cast<int>(j / (n * n));
    r.row = static_cast<int>((j / n) % n);
    r.col = static_cast<int>(j % n);
    if (r.value <= 0) r.angle = r.row = r.col = -1, r.value = 0;
    if (batch[i].want_map) {
      const torch::Tensor mp = out[i].contiguous().to(torch::kCPU);
      r.map.assign(mp.data_ptr<float>(), mp.data_ptr<float>() + mp.numel());
    }
  }
  return res;
}

// The PPN's output for every push of the batch, in each push's rotated frame (the push along
// +columns): [P, big, big], windowed and clipped as configured; `phis` gets each rotation.
torch::Tensor TorchEvaluator::Impl::pushOutputs(const std::vector<PushQuery>& batch, std::vector<double>& phis,
                                               int64_t& n) {
  std::vector<torch::Tensor> imgs;
  n = 0;
  for (const PushQuery& q : batch) {
    if (!q.obs) throw std::invalid_argument("push batch: a query without an observation");
    if (n == 0) n = q.obs->size;
    if (q.obs->size != n) throw std::invalid_argument("push batch: observations must share one size");
    const torch::Tensor ids = torch::from_blob(const_cast<uint8_t*>(q.obs->mask.data()), {n, n}, torch::kUInt8);
    const torch::Tensor two = torch::stack({(ids > 0), (ids == 1)}).to(torch::kFloat32);
    for (const PushPoint& p : q.pushes) {
      imgs.push_back(two);
      phis.push_back(rotationToColumns(p.angle));
    }
  }
  if (imgs.empty()) return {};
  const int64_t pad = cfg.pad, big = n + 2 * pad;
  const torch::TensorOptions fo = torch::TensorOptions().device(device).dtype(torch::kFloat32);
  torch::Tensor x = (torch::stack(imgs).to(device) - ppn_mean) / ppn_stdev;
  x = F::pad(x, F::PadFuncOptions({pad, pad, pad, pad}));
  const torch::Tensor xr = rotate(x, rotationGrid(torch::tensor(phis, torch::kFloat64), big, fo), true);
  torch::Tensor out = forward(*ppn, xr).squeeze(1);  // [P, big, big], rotated frame
  if (cfg.max_window) out = F::max_pool2d(out.unsqueeze(1), F::MaxPool2dFuncOptions(7).stride(1).padding(3)).squeeze(1);
  return cfg.clip_pushes ? out.clamp(0.0, cfg.eta) : out;
}

std::vector<std::vector<float>> TorchEvaluator::evaluatePushes(const std::vector<PushQuery>& batch) {
  if (!impl_->ppn) throw std::runtime_error("no push network loaded");
  torch::InferenceMode guard;
  std::vector<std::vector<float>> res(batch.size());
  for (size_t i = 0; i < batch.size(); ++i) res[i].resize(batch[i].pushes.size());
  std::vector<double> phi_v;
  int64_t n = 0;
  const torch::Tensor t = impl_->pushOutputs(batch, phi_v, n);
  if (!t.defined()) return res;
  const torch::Tensor out = t.to(torch::kCPU).contiguous();
  const auto acc = out.accessor<float, 3>();
  const int64_t pad = impl_->cfg.pad, big = n + 2 * pad;
  // Where each start pixel lands in its rotated frame: p = R(-phi) q (normalised coordinates).
  int64_t j = 0;
  for (size_t i = 0; i < batch.size(); ++i)
    for (size_t u = 0; u < batch[i].pushes.size(); ++u, ++j) {
      const PushPoint& p = batch[i].pushes[u];
      double pr, pc;
      rotatedPixel(p.row + pad, p.col + pad, static_cast<int>(big), phi_v[j], pr, pc);
      const int64_t row = std::clamp<int64_t>(std::llround(pr), 0, big - 1);
      const int64_t col = std::clamp<int64_t>(std::llround(pc), 0, big - 1);
      res[i][u] = acc[j][row][col];
    }
  return res;
}

std::vector<float> TorchEvaluator::pushMap(std::shared_ptr<const sim::Observation> obs, double angle) {
  if (!impl_->ppn) throw std::runtime_error("no push network loaded");
  torch::InferenceMode guard;
  std::vector<double> phi_v;
  int64_t n = 0;
  const torch::Tensor out = impl_->pushOutputs({{obs, {{0, 0, angle}}}}, phi_v, n);
  const int64_t pad = impl_->cfg.pad, big = n + 2 * pad;
  const torch::TensorOptions fo = torch::TensorOptions().device(impl_->device).dtype(torch::kFloat32);
  const torch::Tensor back = rotate(out.unsqueeze(1), rotationGrid(-torch::tensor(phi_v, torch::kFloat64), big, fo), false);
  const torch::Tensor crop = back.squeeze(1)[0].slice(0, pad, pad + n).slice(1, pad, pad + n).contiguous().to(torch::kCPU);
  return {crop.data_ptr<float>(), crop.data_ptr<float>() + crop.numel()};
}

}  // namespace nets

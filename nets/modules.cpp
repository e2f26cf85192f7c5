#include "nets/modules.h"

#include <cmath>
#include <stdexcept>

namespace nets::detail {
namespace F = torch::nn::functional;

int64_t scaled(int64_t base, double width) {
  return std::max<int64_t>(8, static_cast<int64_t>(std::lround(base * width)));
}

namespace {
torch::nn::Conv2d conv(int64_t in, int64_t out, int64_t k, int64_t stride, bool bias = false) {
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2).bias(bias));
}
}  // namespace

void Folded::make(const torch::nn::Conv2dImpl& c, const torch::nn::BatchNorm2dImpl& bn, bool channels_last,
                  torch::Dtype dt) {
  torch::NoGradGuard no_grad;
  // In fp32, then to the passes' precision.
  const torch::Tensor g = bn.weight.to(torch::kFloat32) /
                          torch::sqrt(bn.running_var.to(torch::kFloat32) + bn.options.eps());
  torch::Tensor cb = c.bias.defined() ? c.bias.to(torch::kFloat32) : torch::zeros_like(g);
  w = (c.weight.to(torch::kFloat32) * g.view({-1, 1, 1, 1})).to(dt);
  if (channels_last) w = w.contiguous(at::MemoryFormat::ChannelsLast);
  b = ((cb - bn.running_mean.to(torch::kFloat32)) * g + bn.bias.to(torch::kFloat32)).to(dt);
}

torch::Tensor Folded::apply(torch::nn::Conv2dImpl& c, torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x,
                            bool training) const {
  if (training || !w.defined()) return bn.forward(c.forward(x));
  return F::conv2d(x, w, F::Conv2dFuncOptions().bias(b).stride(c.options.stride()).padding(c.options.padding()));
}

BasicBlockImpl::BasicBlockImpl(int64_t in, int64_t out, int64_t stride) {
  conv1 = register_module("conv1", conv(in, out, 3, stride));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(out));
  conv2 = register_module("conv2", conv(out, out, 3, 1));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(out));
  if (stride != 1 || in != out) {
    downsample = register_module(
        "downsample", torch::nn::Sequential(conv(in, out, 1, stride), torch::nn::BatchNorm2d(out)));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  const bool t = is_training();
  torch::Tensor y = torch::relu(f1.apply(*conv1, *bn1, x, t));
  y = f2.apply(*conv2, *bn2, y, t);
  torch::Tensor s = x;
  if (downsample)
    s = fd.apply(*downsample[0]->as<torch::nn::Conv2dImpl>(), *downsample[1]->as<torch::nn::BatchNorm2dImpl>(), x, t);
  return torch::relu(y + s);
}

void BasicBlockImpl::fuse(bool channels_last, torch::Dtype dtype) {
  f1.make(*conv1, *bn1, channels_last, dtype);
  f2.make(*conv2, *bn2, channels_last, dtype);
  if (downsample)
    fd.make(*downsample[0]->as<torch::nn::Conv2dImpl>(), *downsample[1]->as<torch::nn::BatchNorm2dImpl>(), channels_last,
            dtype);
}

ResNetFpnImpl::ResNetFpnImpl(int depth, double width, int64_t in_channels, int64_t fpn_channels) {
  std::vector<int> blocks;
  if (depth == 18) blocks = {2, 2, 2, 2};
  else if (depth == 34) blocks = {3, 4, 6, 3};
  else throw std::invalid_argument("ResNet depth must be 18 or 34, got " + std::to_string(depth));
  if (!(width > 0) || width > 4) throw std::invalid_argument("width must be in (0, 4]");
  if (in_channels < 1 || in_channels > 64) throw std::invalid_argument("input channels must be in [1, 64]");
  const int64_t c0 = scaled(64, width);
  conv1 = register_module("conv1", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, c0, 7)
                                                         .stride(2).padding(3).bias(false)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(c0));
  std::vector<int64_t> ch = {c0, scaled(128, width), scaled(256, width), scaled(512, width)};
  torch::nn::Sequential* layers[4] = {&layer1, &layer2, &layer3, &layer4};
  int64_t in = c0;
  for (int l = 0; l < 4; ++l) {
    torch::nn::Sequential seq;
    for (int b = 0; b < blocks[l]; ++b) {
      seq->push_back(BasicBlock(in, ch[l], (b == 0 && l > 0) ? 2 : 1));
      in = ch[l];
    }
    *layers[l] = register_module("layer" + std::to_string(l + 1), seq);
  }
  for (int l = 0; l < 4; ++l) {
    lateral.push_back(register_module("lateral" + std::to_string(l + 2), conv(ch[l], fpn_channels, 1, 1, true)));
    smooth.push_back(register_module("smooth" + std::to_string(l + 2), conv(fpn_channels, fpn_channels, 3, 1, true)));
  }
}

int64_t ResNetFpnImpl::bodyParameters() const {
  int64_t n = 0;
  for (const auto& p : named_parameters()) {
    const std::string& k = p.key();
    if (k.rfind("lateral", 0) == 0 || k.rfind("smooth", 0) == 0) continue;
    n += p.value().numel();
  }
  return n;
}

void ResNetFpnImpl::fuse(bool channels_last, torch::Dtype dtype) {
  f1.make(*conv1, *bn1, channels_last, dtype);
  for (torch::nn::Sequential* layer : {&layer1, &layer2, &layer3, &layer4})
    for (const auto& block : (*layer)->children()) block->as<BasicBlockImpl>()->fuse(channels_last, dtype);
}

torch::Tensor ResNetFpnImpl::forward(const torch::Tensor& x) {
  torch::Tensor c = torch::relu(f1.apply(*conv1, *bn1, x, is_training()));
  c = F::max_pool2d(c, F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  const torch::Tensor c2 = layer1->forward(c);
  const torch::Tensor c3 = layer2->forward(c2);
  const torch::Tensor c4 = layer3->forward(c3);
  const torch::Tensor c5 = layer4->forward(c4);
  // Top-down: nearest x2 upsampling plus the lateral connections; P2 is what the heads use.
  auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
    return F::interpolate(t, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                 .mode(torch::kNearest));
  };
  torch::Tensor p = lateral[3](c5);
  p = lateral[2](c4) + up(p, c4);
  p = lateral[1](c3) + up(p, c3);
  p = lateral[0](c2) + up(p, c2);
  return smooth[0](p);
}

HeadImpl::HeadImpl(int64_t in, int64_t mid) {
  c1 = register_module("c1", conv(in, mid, 3, 1));
  b1 = register_module("b1", torch::nn::BatchNorm2d(mid));
  c2 = register_module("c2", conv(mid, mid, 3, 1));
  b2 = register_module("b2", torch::nn::BatchNorm2d(mid));
  c3 = register_module("c3", conv(mid, mid / 2, 1, 1));
  b3 = register_module("b3", torch::nn::BatchNorm2d(mid / 2));
  c4 = register_module("c4", conv(mid / 2, 1, 1, 1, true));
}

torch::Tensor HeadImpl::forward(const torch::Tensor& p2) {
  auto up2 = [](const torch::Tensor& t) {
    return F::interpolate(t, F::InterpolateFuncOptions()
                                 .scale_factor(std::vector<double>{2.0, 2.0})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
  };
  // c3 with its batch norm, and c4, are per-pixel affine maps, and bilinear upsampling (its
  // weights sum to one) commutes with them: each runs before its upsampling, at a quarter of the
  // pixels, with the same result: relu(b3(c3(up(y)))) = relu(up(b3(c3(y)))), c4(up(z)) = up(c4(z)).
  // (In training b3 normalises by the batch's statistics at the upsampled size: the order of
  // the paper.)
  const bool t = is_training();
  torch::Tensor y = torch::relu(f1.apply(*c1, *b1, p2, t));
  y = torch::relu(f2.apply(*c2, *b2, y, t));
  if (t) return c4(up2(torch::relu(b3(c3(up2(y))))));
  y = torch::relu(up2(f3.apply(*c3, *b3, y, t)));
  return up2(c4(y));
}

void HeadImpl::fuse(bool channels_last, torch::Dtype dtype) {
  f1.make(*c1, *b1, channels_last, dtype);
  f2.make(*c2, *b2, channels_last, dtype);
  f3.make(*c3, *b3, channels_last, dtype);
}

NetImpl::NetImpl(int depth, double width, int64_t in_channels) {
  const int64_t fpn = scaled(256, width);
  backbone = register_module("backbone", ResNetFpn(depth, width, in_channels, fpn));
  head = register_module("head", Head(fpn, scaled(128, width)));
}

torch::Tensor NetImpl::forward(const torch::Tensor& x) { return head(backbone(x)); }

void NetImpl::fuse(bool channels_last, torch::Dtype dtype) {
  backbone->fuse(channels_last, dtype);
  head->fuse(channels_last, dtype);
}

void NetImpl::prepareForInference(const torch::Device& device, torch::Dtype dtype, bool channels_last) {
  torch::NoGradGuard no_grad;
  to(device, torch::kFloat32);
  eval();
  fuse(channels_last, dtype);
  // The parameters only: the batch norms' buffers stay fp32, so that a module prepared again
  // folds from them once more.
  for (torch::Tensor& p : parameters()) {
    torch::Tensor q = p.to(dtype);
    if (channels_last && q.dim() == 4) q = q.contiguous(at::MemoryFormat::ChannelsLast);
    p.set_data(q);
  }
}

}  // namespace nets::detail

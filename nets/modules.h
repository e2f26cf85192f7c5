// LibTorch modules of the networks (private to nets/: only nets/*.cpp include this header, so
// Torch headers stay out of the rest of the build).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

namespace nets::detail {

/// torchvision's BasicBlock: two 3x3 convolutions with batch norm, and a 1x1 projection on
/// the shortcut when the shape changes.
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};
};
TORCH_MODULE(BasicBlock);

/// A ResNet-18/34 body (no pooling head, no classifier) with a feature pyramid. The body's
/// parameters equal torchvision's at width 1.0 and 3 input channels.
struct ResNetFpnImpl : torch::nn::Module {
  ResNetFpnImpl(int depth, double width, int64_t in_channels, int64_t fpn_channels);
  /// P2 (stride 4) after the top-down pathway.
  torch::Tensor forward(const torch::Tensor& x);
  int64_t bodyParameters() const;

  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
  std::vector<torch::nn::Conv2d> lateral, smooth;
};
TORCH_MODULE(ResNetFpn);

/// The paper's head: 4 convolutions (kernels 3, 3, 1, 1; batch norm and ReLU on all but the
/// last), bilinear x2 between the last three: from P2 (stride 4) back to input size.
struct HeadImpl : torch::nn::Module {
  HeadImpl(int64_t in, int64_t mid);
  torch::Tensor forward(const torch::Tensor& p2);
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
  torch::nn::BatchNorm2d b1{nullptr}, b2{nullptr}, b3{nullptr};
};
TORCH_MODULE(Head);

/// Backbone + head: one channel out, at input size.
struct NetImpl : torch::nn::Module {
  NetImpl(int depth, double width, int64_t in_channels);
  torch::Tensor forward(const torch::Tensor& x);
  ResNetFpn backbone{nullptr};
  Head head{nullptr};
};
TORCH_MODULE(Net);

/// Channels at a width: max(8, round(base * width)).
int64_t scaled(int64_t base, double width);

}  // namespace nets::detail

// LibTorch modules of the networks (private to nets/: only nets/*.cpp include this header, so
// Torch headers stay out of the rest of the build).
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

namespace nets::detail {

/// A convolution with the batch norm after it folded in, for inference: bn(conv(x)) is
/// conv(x, w, b) with w = conv.w * g, b = bn.beta - bn.mean * g, g = bn.gamma / sqrt(var + eps).
/// Made by fuse() from the module's own parameters (which stay as they are, so checkpoints and
/// training see none of it); used only while the module is in eval mode.
struct Folded {
  torch::Tensor w, b;
  /// Computed in fp32 from the modules' parameters and buffers, stored as `dtype`. The buffers
  /// must still be fp32: a trained GPN's head holds running variances above 1.4e5, past
  /// fp16's largest value (65504), so a fold from fp16 buffers zeroes those channels' weights
  /// and shifts their biases by up to about 1 (session 38).
  void make(const torch::nn::Conv2dImpl& c, const torch::nn::BatchNorm2dImpl& bn, bool channels_last,
            torch::Dtype dtype);
  /// bn(c(x)): folded in eval mode once made, else the two modules.
  torch::Tensor apply(torch::nn::Conv2dImpl& c, torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x,
                      bool training) const;
};

/// torchvision's BasicBlock: two 3x3 convolutions with batch norm, and a 1x1 projection on
/// the shortcut when the shape changes.
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};
  Folded f1, f2, fd;
  void fuse(bool channels_last, torch::Dtype dtype);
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
  Folded f1;
  void fuse(bool channels_last, torch::Dtype dtype);
};
TORCH_MODULE(ResNetFpn);

/// The paper's head: 4 convolutions (kernels 3, 3, 1, 1; batch norm and ReLU on all but the
/// last), bilinear x2 between the last three: from P2 (stride 4) back to input size.
struct HeadImpl : torch::nn::Module {
  HeadImpl(int64_t in, int64_t mid);
  torch::Tensor forward(const torch::Tensor& p2);
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
  torch::nn::BatchNorm2d b1{nullptr}, b2{nullptr}, b3{nullptr};
  Folded f1, f2, f3;
  void fuse(bool channels_last, torch::Dtype dtype);
};
TORCH_MODULE(Head);

/// Backbone + head: one channel out, at input size.
struct NetImpl : torch::nn::Module {
  NetImpl(int depth, double width, int64_t in_channels);
  torch::Tensor forward(const torch::Tensor& x);
  /// Folds every batch norm into its convolution for eval-mode passes, the folds stored as
  /// `dtype` (call while the module is still fp32, after moving it to its device; again after
  /// any change of the weights).
  void fuse(bool channels_last, torch::Dtype dtype);
  /// Ready for inference on `device` in `dtype`: moved there in fp32, eval mode, the batch
  /// norms folded from the fp32 buffers, then the parameters cast to `dtype` (4-d ones in
  /// channels-last order where asked); the buffers stay fp32.
  void prepareForInference(const torch::Device& device, torch::Dtype dtype, bool channels_last);
  ResNetFpn backbone{nullptr};
  Head head{nullptr};
};
TORCH_MODULE(Net);

/// Channels at a width: max(8, round(base * width)).
int64_t scaled(int64_t base, double width);

}  // namespace nets::detail

// GPN and PPN: ResNet-FPN networks with the paper's head, their checkpoints, and their
// description. Plain types only (LibTorch stays inside nets/*.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace nets {

/// What a network is: its role, its backbone depth, its width and its input channels.
struct NetSpec {
  std::string kind = "gpn";  ///< "gpn" (grasp map, sigmoid) or "ppn" (push values)
  int depth = 18;            ///< ResNet-18 or ResNet-34
  double width = 1.0;        ///< channel multiplier: 1.0 is the paper's network, (0, 4]
  int channels = 4;          ///< input channels: GPN 4 (RGB + height), PPN 2 (objects, target)
};

/// The paper's GPN (ResNet-18 FPN, 4 channels) and PPN (ResNet-34 FPN, 2 channels).
NetSpec gpnSpec(double width = 1.0);
NetSpec ppnSpec(double width = 1.0);

/// Per-channel input normalisation: (x - mean) / stdev, computed from training data.
struct Normalisation {
  std::vector<float> mean, stdev;
};

/// Parameter counts of a network.
struct ParamCounts {
  int64_t body = 0;   ///< the ResNet body (torchvision's count without the classifier)
  int64_t fpn = 0;    ///< lateral and smoothing convolutions
  int64_t head = 0;
  int64_t total() const { return body + fpn + head; }
};

/// A network with its metadata. Not thread-safe: one thread drives it (the server's).
class Network {
 public:
  static constexpr int kFormatVersion = 1;

  /// A freshly initialised network (seeded: the same seed gives the same weights).
  Network(const NetSpec& spec, uint64_t seed);
  ~Network();
  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;

  /// Loads a checkpoint; a missing, corrupt, truncated or mismatched file is an error that
  /// names the file and what is wrong.
  static Network load(const std::string& path);
  /// Writes a checkpoint (weights, normalisation and metadata) atomically.
  void save(const std::string& path) const;

  const NetSpec& spec() const;
  ParamCounts params() const;
  const Normalisation& normalisation() const;
  void setNormalisation(const Normalisation& n);
  /// The command that trained it, kept in the checkpoint.
  const std::string& command() const;
  void setCommand(const std::string& c);
  /// The LibTorch version that wrote the checkpoint (this build's for a new network).
  const std::string& writtenBy() const;

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  Network();
  std::unique_ptr<Impl> impl_;
};

/// The parameter counts of a spec without building weights into a file.
ParamCounts countParams(const NetSpec& spec);

/// The weighted mean of networks of one spec and one normalisation, parameter by parameter and
/// batch-norm statistic by statistic (a "model soup" of fine-tunings of one network): every
/// floating-point tensor is sum_i w_i t_i / sum_i w_i, integer buffers (batch norm's step
/// counts) are the first network's. `names` label the networks in errors (e.g. their files);
/// weights are non-negative with a positive sum (empty: all equal). The result's command is
/// empty: the caller records the one that made it.
Network averageNetworks(const std::vector<const Network*>& nets, const std::vector<std::string>& names,
                        const std::vector<double>& weights = {});

}  // namespace nets

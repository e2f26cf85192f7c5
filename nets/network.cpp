#include "nets/network.h"

#include "nets/binary_io.h"

#include <torch/serialize.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nets/network_impl.h"

namespace nets {

NetSpec gpnSpec(double width) { return {"gpn", 18, width, 4}; }
NetSpec ppnSpec(double width) { return {"ppn", 34, width, 2}; }

namespace {

void checkSpec(const NetSpec& s, const std::string& where) {
  if (s.kind != "gpn" && s.kind != "ppn")
    throw std::invalid_argument(where + "kind must be gpn or ppn, got '" + s.kind + "'");
  if (s.depth != 18 && s.depth != 34)
    throw std::invalid_argument(where + "depth must be 18 or 34, got " + std::to_string(s.depth));
  if (!(s.width > 0) || s.width > 4)
    throw std::invalid_argument(where + "width must be in (0, 4], got " + std::to_string(s.width));
  if (s.channels < 1 || s.channels > 64)
    throw std::invalid_argument(where + "channels must be in [1, 64], got " + std::to_string(s.channels));
}

std::string torchVersionString() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

ParamCounts countOf(const detail::Net& net) {
  ParamCounts c;
  for (const auto& p : net->named_parameters()) {
    const std::string& k = p.key();
    const int64_t n = p.value().numel();
    if (k.rfind("head.", 0) == 0) c.head += n;
    else if (k.rfind("backbone.lateral", 0) == 0 || k.rfind("backbone.smooth", 0) == 0) c.fpn += n;
    else c.body += n;
  }
  return c;
}

}  // namespace

Network::Network() : impl_(std::make_unique<Impl>()) {}
Network::~Network() = default;
Network::Network(Network&&) noexcept = default;
Network& Network::operator=(Network&&) noexcept = default;

Network::Network(const NetSpec& spec, uint64_t seed) : impl_(std::make_unique<Impl>()) {
  checkSpec(spec, "network: ");
  torch::manual_seed(seed);
  impl_->spec = spec;
  impl_->net = detail::Net(spec.depth, spec.width, spec.channels);
  impl_->norm.mean.assign(spec.channels, 0.0f);
  impl_->norm.stdev.assign(spec.channels, 1.0f);
  impl_->written_by = torchVersionString();
}

const NetSpec& Network::spec() const { return impl_->spec; }
ParamCounts Network::params() const { return countOf(impl_->net); }
const Normalisation& Network::normalisation() const { return impl_->norm; }
void Network::setNormalisation(const Normalisation& n) {
  if (static_cast<int>(n.mean.size()) != impl_->spec.channels ||
      static_cast<int>(n.stdev.size()) != impl_->spec.channels)
    throw std::invalid_argument("normalisation: one mean and one stdev per input channel");
  for (float s : n.stdev)
    if (!(s > 0)) throw std::invalid_argument("normalisation: stdev must be positive");
  impl_->norm = n;
}
const std::string& Network::command() const { return impl_->command; }
void Network::setCommand(const std::string& c) { impl_->command = c; }
const std::string& Network::writtenBy() const { return impl_->written_by; }

ParamCounts countParams(const NetSpec& spec) {
  checkSpec(spec, "network: ");
  return countOf(detail::Net(spec.depth, spec.width, spec.channels));
}

// The checkpoint is a pickled dict (readable by Python's torch.load):
//   {"format": "moretree-network", "version": 1, "meta": JSON text, "tensors": {name: tensor}}
// where meta holds kind, depth, width, channels, normalisation, the training command and the
// LibTorch version that wrote it. Tensors are saved as float32 on the CPU: parameters and
// batch-norm buffers, under their module paths.
void Network::save(const std::string& path) const {
  nlohmann::json meta = {{"kind", impl_->spec.kind},
                         {"depth", impl_->spec.depth},
                         {"width", impl_->spec.width},
                         {"channels", impl_->spec.channels},
                         {"norm_mean", impl_->norm.mean},
                         {"norm_stdev", impl_->norm.stdev},
                         {"command", impl_->command},
                         {"torch", torchVersionString()}};
  c10::Dict<std::string, torch::Tensor> tensors;
  for (const auto& p : impl_->net->named_parameters())
    tensors.insert(p.key(), p.value().detach().to(torch::kCPU, torch::kFloat32).contiguous());
  for (const auto& b : impl_->net->named_buffers())
    tensors.insert(b.key(), b.value().detach().to(torch::kCPU).contiguous());
  c10::impl::GenericDict doc(c10::StringType::get(), c10::AnyType::get());
  doc.insert("format", std::string("moretree-network"));
  doc.insert("version", static_cast<int64_t>(kFormatVersion));
  doc.insert("meta", meta.dump());
  doc.insert("tensors", tensors);
  const std::vector<char> bytes = torch::pickle_save(doc);
  detail::writeFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

Network Network::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open checkpoint");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  c10::IValue v;
  try {
    v = torch::pickle_load(bytes);
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    throw std::runtime_error(path + ": not a readable checkpoint (corrupt or truncated): " + what);
  }
  auto fail = [&](const std::string& m) { return std::runtime_error(path + ": " + m); };
  if (!v.isGenericDict()) throw fail("not a moretree checkpoint (no top-level dict)");
  const auto doc = v.toGenericDict();
  auto field = [&](const char* k) {
    if (!doc.contains(k)) throw fail(std::string("missing field '") + k + "'");
    return doc.at(k);
  };
  if (!field("format").isString() || field("format").toStringRef() != "moretree-network")
    throw fail("not a moretree checkpoint (format field)");
  if (!field("version").isInt() || field("version").toInt() != kFormatVersion)
    throw fail("checkpoint format version " +
               (field("version").isInt() ? std::to_string(field("version").toInt()) : "?") +
               " (this build reads " + std::to_string(kFormatVersion) + ")");
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(field("meta").toStringRef());
  } catch (const std::exception& e) {
    throw fail(std::string("bad metadata: ") + e.what());
  }
  Network n;
  NetSpec spec;
  try {
    spec.kind = meta.at("kind").get<std::string>();
    spec.depth = meta.at("depth").get<int>();
    spec.width = meta.at("width").get<double>();
    spec.channels = meta.at("channels").get<int>();
    n.impl_->norm.mean = meta.at("norm_mean").get<std::vector<float>>();
    n.impl_->norm.stdev = meta.at("norm_stdev").get<std::vector<float>>();
    n.impl_->command = meta.value("command", "");
    n.impl_->written_by = meta.value("torch", "unknown");
  } catch (const std::exception& e) {
    throw fail(std::string("bad metadata: ") + e.what());
  }
  checkSpec(spec, path + ": ");
  if (static_cast<int>(n.impl_->norm.mean.size()) != spec.channels ||
      static_cast<int>(n.impl_->norm.stdev.size()) != spec.channels)
    throw fail("normalisation does not match the channel count");
  n.impl_->spec = spec;
  n.impl_->net = detail::Net(spec.depth, spec.width, spec.channels);
  if (!field("tensors").isGenericDict()) throw fail("no tensors");
  const auto tensors = field("tensors").toGenericDict();
  torch::NoGradGuard no_grad;
  size_t expected = 0;
  auto copyInto = [&](const std::string& name, torch::Tensor& dst) {
    ++expected;
    if (!tensors.contains(name)) throw fail("missing tensor '" + name + "'");
    const c10::IValue t = tensors.at(name);
    if (!t.isTensor()) throw fail("'" + name + "' is not a tensor");
    const torch::Tensor src = t.toTensor();
    if (src.sizes() != dst.sizes())
      throw fail("tensor '" + name + "' has shape " + c10::str(src.sizes()) + ", the network " +
                 c10::str(dst.sizes()));
    dst.copy_(src);
  };
  for (auto& p : n.impl_->net->named_parameters()) copyInto(p.key(), p.value());
  for (auto& b : n.impl_->net->named_buffers()) copyInto(b.key(), b.value());
  if (tensors.size() != expected)
    throw fail("holds " + std::to_string(tensors.size()) + " tensors, the network " +
               std::to_string(expected));
  return n;
}

Network averageNetworks(const std::vector<const Network*>& nets, const std::vector<std::string>& names,
                        const std::vector<double>& weights) {
  if (nets.empty()) throw std::invalid_argument("averageNetworks: no networks");
  if (names.size() != nets.size())
    throw std::invalid_argument("averageNetworks: one name a network");
  std::vector<double> w = weights.empty() ? std::vector<double>(nets.size(), 1.0) : weights;
  if (w.size() != nets.size())
    throw std::invalid_argument("averageNetworks: " + std::to_string(w.size()) + " weights for " +
                                std::to_string(nets.size()) + " networks");
  double total = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    if (!(w[i] >= 0) || !std::isfinite(w[i]))
      throw std::invalid_argument("averageNetworks: weight " + std::to_string(i + 1) + " of " +
                                  names[i] + " must be finite and non-negative");
    total += w[i];
  }
  if (!(total > 0)) throw std::invalid_argument("averageNetworks: the weights sum to zero");
  const Network& first = *nets.front();
  const NetSpec& s0 = first.spec();
  for (size_t i = 1; i < nets.size(); ++i) {
    const NetSpec& s = nets[i]->spec();
    if (s.kind != s0.kind || s.depth != s0.depth || s.width != s0.width || s.channels != s0.channels)
      throw std::invalid_argument(names[i] + ": a " + s.kind + " ResNet-" + std::to_string(s.depth) +
                                  " of width " + std::to_string(s.width) + " and " +
                                  std::to_string(s.channels) + " channels, but " + names[0] +
                                  " is a " + s0.kind + " ResNet-" + std::to_string(s0.depth) +
                                  " of width " + std::to_string(s0.width) + " and " +
                                  std::to_string(s0.channels) + " channels: only networks of one "
                                  "spec can be averaged");
    if (nets[i]->normalisation().mean != first.normalisation().mean ||
        nets[i]->normalisation().stdev != first.normalisation().stdev)
      throw std::invalid_argument(names[i] + ": its input normalisation differs from " + names[0] +
                                  "'s: the weights of networks fed differently scaled inputs "
                                  "cannot be averaged");
  }
  Network out(s0, 0);
  out.setNormalisation(first.normalisation());
  torch::NoGradGuard no_grad;
  auto mix = [&](torch::Tensor& dst, const std::vector<torch::Tensor>& srcs) {
    if (!dst.is_floating_point()) {
      dst.copy_(srcs.front());
      return;
    }
    torch::Tensor acc = torch::zeros(dst.sizes(), dst.options().dtype(torch::kFloat64));
    for (size_t i = 0; i < srcs.size(); ++i) acc.add_(srcs[i].to(torch::kFloat64), w[i] / total);
    dst.copy_(acc);
  };
  auto params = out.impl().net->named_parameters();
  for (auto& p : params) {
    std::vector<torch::Tensor> srcs;
    for (const Network* n : nets) srcs.push_back(n->impl().net->named_parameters()[p.key()]);
    mix(p.value(), srcs);
  }
  auto buffers = out.impl().net->named_buffers();
  for (auto& b : buffers) {
    std::vector<torch::Tensor> srcs;
    for (const Network* n : nets) srcs.push_back(n->impl().net->named_buffers()[b.key()]);
    mix(b.value(), srcs);
  }
  return out;
}

}  // namespace nets

#include "nets/network.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "nets/network_impl.h"

namespace nets {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("moretree_" + name)).string();
}

TEST(Network, ResNetBodiesHaveTorchvisionsParameterCounts) {
  // torchvision resnet18 / resnet34 without the 513,000-parameter classifier.
  EXPECT_EQ(countParams({"gpn", 18, 1.0, 3}).body, 11176512);
  EXPECT_EQ(countParams({"ppn", 34, 1.0, 3}).body, 21284672);
  // Each further input channel adds one 7 x 7 x 64 slice of the stem.
  EXPECT_EQ(countParams({"gpn", 18, 1.0, 4}).body, 11176512 + 3136);
  EXPECT_EQ(countParams({"ppn", 34, 1.0, 2}).body, 21284672 - 3136);
  // A smaller width makes a smaller network.
  EXPECT_LT(countParams(gpnSpec(0.25)).total(), countParams(gpnSpec(1.0)).total() / 8);
}

TEST(Network, RejectsBadSpecs) {
  EXPECT_THROW(Network({"gpn", 50, 1.0, 4}, 1), std::invalid_argument);
  EXPECT_THROW(Network({"xyz", 18, 1.0, 4}, 1), std::invalid_argument);
  EXPECT_THROW(Network({"gpn", 18, 0.0, 4}, 1), std::invalid_argument);
  EXPECT_THROW(Network({"gpn", 18, 1.0, 0}, 1), std::invalid_argument);
}

TEST(Network, CheckpointRoundTripKeepsWeightsAndMetadata) {
  Network a(ppnSpec(0.125), 3);
  a.setNormalisation({{0.1f, 0.2f}, {1.5f, 2.5f}});
  a.setCommand("moretree train ppn --data x --out y");
  const std::string p = tempPath("ckpt.pt");
  a.save(p);
  const Network b = Network::load(p);
  EXPECT_EQ(b.spec().kind, "ppn");
  EXPECT_EQ(b.spec().depth, 34);
  EXPECT_DOUBLE_EQ(b.spec().width, 0.125);
  EXPECT_EQ(b.spec().channels, 2);
  EXPECT_EQ(b.normalisation().mean, std::vector<float>({0.1f, 0.2f}));
  EXPECT_EQ(b.normalisation().stdev, std::vector<float>({1.5f, 2.5f}));
  EXPECT_EQ(b.command(), "moretree train ppn --data x --out y");
  EXPECT_EQ(b.params().total(), a.params().total());
  // Same seed, same weights; another seed, other weights: the file carries the weights.
  const Network c(ppnSpec(0.125), 4);
  const std::string q = tempPath("ckpt_c.pt");
  c.save(q);
  const std::string pb = tempPath("ckpt_b.pt");
  b.save(pb);
  auto bytes = [](const std::string& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  EXPECT_EQ(bytes(p), bytes(pb));
  EXPECT_NE(bytes(p), bytes(q));
}

TEST(Network, AveragingMixesEveryParameterAndStatisticByItsWeight) {
  const Normalisation norm{{0.1f, 0.2f}, {1.5f, 2.5f}};
  Network a(ppnSpec(0.125), 3), b(ppnSpec(0.125), 4);
  a.setNormalisation(norm);
  b.setNormalisation(norm);
  {
    // Fresh networks share their batch-norm statistics (mean 0, variance 1): give them others.
    torch::NoGradGuard no_grad;
    auto ba = a.impl().net->named_buffers(), bb = b.impl().net->named_buffers();
    for (auto& x : ba)
      if (x.value().is_floating_point()) x.value().uniform_(0.5, 2.0);
      else x.value().fill_(7);
    for (auto& x : bb)
      if (x.value().is_floating_point()) x.value().uniform_(3.0, 9.0);
      else x.value().fill_(9);
  }
  const Network m = averageNetworks({&a, &b}, {"a.pt", "b.pt"}, {1.0, 3.0});
  EXPECT_EQ(m.normalisation().mean, norm.mean);
  EXPECT_EQ(m.normalisation().stdev, norm.stdev);
  EXPECT_TRUE(m.command().empty());
  const auto pa = a.impl().net->named_parameters(), pb = b.impl().net->named_parameters();
  const auto pm = m.impl().net->named_parameters();
  ASSERT_EQ(pm.size(), pa.size());
  for (const auto& p : pm) {
    const torch::Tensor want = (pa[p.key()] + 3 * pb[p.key()]) / 4;
    EXPECT_TRUE(torch::allclose(p.value(), want, 1e-5, 1e-6)) << p.key();
  }
  // a and b differ, so the mean is neither.
  EXPECT_FALSE(torch::allclose(pm[pm.keys().front()], pa[pm.keys().front()]));
  const auto ba = a.impl().net->named_buffers(), bb = b.impl().net->named_buffers();
  int floats = 0, counts = 0;
  for (const auto& x : m.impl().net->named_buffers()) {
    if (x.value().is_floating_point()) {
      ++floats;
      EXPECT_TRUE(torch::allclose(x.value(), (ba[x.key()] + 3 * bb[x.key()]) / 4, 1e-5, 1e-6)) << x.key();
    } else {
      ++counts;
      EXPECT_TRUE(torch::equal(x.value(), ba[x.key()])) << x.key();  // the first network's
    }
  }
  EXPECT_GT(floats, 0);
  EXPECT_GT(counts, 0);
  // The mean of a network with itself is that network: its checkpoint holds the same bytes.
  const Network self = averageNetworks({&a, &a}, {"a.pt", "a.pt"});
  const std::string p1 = tempPath("avg_a.pt"), p2 = tempPath("avg_self.pt");
  a.save(p1);
  self.save(p2);
  auto bytes = [](const std::string& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  EXPECT_EQ(bytes(p1), bytes(p2));
}

TEST(Network, AveragingRejectsNetworksThatDoNotMix) {
  const Normalisation norm{{0.1f, 0.2f}, {1.5f, 2.5f}};
  Network a(ppnSpec(0.125), 3), wider(ppnSpec(0.25), 3), other(ppnSpec(0.125), 4);
  a.setNormalisation(norm);
  wider.setNormalisation(norm);
  other.setNormalisation({{0.1f, 0.3f}, {1.5f, 2.5f}});
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { averageNetworks({&a, &wider}, {"a.pt", "wide.pt"}); }).find("wide.pt"),
            std::string::npos);
  EXPECT_NE(message([&] { averageNetworks({&a, &other}, {"a.pt", "other.pt"}); }).find("normalisation"),
            std::string::npos);
  EXPECT_NE(message([&] { averageNetworks({&a, &a}, {"a.pt", "b.pt"}, {1.0, -1.0}); }).find("b.pt"),
            std::string::npos);
  EXPECT_NE(message([&] { averageNetworks({&a, &a}, {"a.pt", "b.pt"}, {0.0, 0.0}); }).find("zero"),
            std::string::npos);
  EXPECT_NE(message([&] { averageNetworks({&a, &a}, {"a.pt", "b.pt"}, {1.0}); }).find("1 weights"),
            std::string::npos);
  EXPECT_NE(message([&] { averageNetworks({}, {}); }).find("no networks"), std::string::npos);
}

TEST(Network, BadCheckpointsAreClearErrors) {
  const std::string p = tempPath("good.pt");
  Network(gpnSpec(0.125), 1).save(p);
  std::string data;
  {
    std::ifstream in(p, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expectError = [&](const std::string& bytes, const std::string& needle) {
    const std::string f = tempPath("bad.pt");
    {
      std::ofstream out(f, std::ios::binary);
      out << bytes;
    }
    try {
      Network::load(f);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  };
  expectError("not a checkpoint at all", "not a readable checkpoint");
  expectError(data.substr(0, data.size() / 2), "not a readable checkpoint");
  expectError("", "not a readable checkpoint");
  EXPECT_THROW(Network::load(tempPath("missing.pt")), std::runtime_error);
}

}  // namespace
}  // namespace nets

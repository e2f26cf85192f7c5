// `moretree nets info|init`: what a network checkpoint holds, and freshly initialised
// (untrained) networks for benchmarks and pipeline checks.
#include <cstdio>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "nets/network.h"

namespace experiments {
namespace {

void printCounts(const char* label, const nets::NetSpec& s, const nets::ParamCounts& c) {
  std::printf("%-28s %s ResNet-%d FPN, width %.3f, %d input channels: body %lld, FPN %lld, "
              "head %lld, total %lld parameters\n",
              label, s.kind.c_str(), s.depth, s.width, s.channels,
              static_cast<long long>(c.body), static_cast<long long>(c.fpn),
              static_cast<long long>(c.head), static_cast<long long>(c.total()));
}

int netsInfo(int argc, char** argv) {
  cxxopts::Options opts("moretree nets info",
                        "A checkpoint's network and metadata; without --model the paper's "
                        "architectures and the torchvision reference counts");
  opts.add_options()("model", "checkpoint file", cxxopts::value<std::string>()->default_value(""));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string model = args["model"].as<std::string>();
  if (!model.empty()) {
    const nets::Network n = nets::Network::load(model);
    printCounts(model.c_str(), n.spec(), n.params());
    std::printf("normalisation mean");
    for (float v : n.normalisation().mean) std::printf(" %.5g", v);
    std::printf(", stdev");
    for (float v : n.normalisation().stdev) std::printf(" %.5g", v);
    std::printf("\nwritten by LibTorch %s; command: %s\n", n.writtenBy().c_str(),
                n.command().empty() ? "(none)" : n.command().c_str());
    return 0;
  }
  // The bodies at width 1.0 and 3 channels equal torchvision's resnet18 / resnet34 without the
  // classifier (11,176,512 and 21,284,672).
  printCounts("resnet18 body, 3 channels", {"gpn", 18, 1.0, 3}, nets::countParams({"gpn", 18, 1.0, 3}));
  printCounts("resnet34 body, 3 channels", {"ppn", 34, 1.0, 3}, nets::countParams({"ppn", 34, 1.0, 3}));
  printCounts("GPN (paper)", nets::gpnSpec(1.0), nets::countParams(nets::gpnSpec(1.0)));
  printCounts("PPN (paper)", nets::ppnSpec(1.0), nets::countParams(nets::ppnSpec(1.0)));
  printCounts("GPN (width 0.25)", nets::gpnSpec(0.25), nets::countParams(nets::gpnSpec(0.25)));
  printCounts("PPN (width 0.25)", nets::ppnSpec(0.25), nets::countParams(nets::ppnSpec(0.25)));
  return 0;
}

int netsInit(int argc, char** argv) {
  cxxopts::Options opts("moretree nets init",
                        "Write a freshly initialised (untrained) network: for benchmarks and "
                        "pipeline checks, not for planning");
  opts.add_options()("kind", "gpn | ppn", cxxopts::value<std::string>()->default_value("gpn"))
      ("width", "channel multiplier (1.0: the paper's)", cxxopts::value<double>()->default_value("0.25"))
      ("out", "checkpoint file", cxxopts::value<std::string>());
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("out")) throw std::invalid_argument("--out is required");
  const Config cfg = resolveConfig(args);
  const std::string kind = args["kind"].as<std::string>();
  if (kind != "gpn" && kind != "ppn") throw std::invalid_argument("--kind: expected gpn or ppn");
  const double w = args["width"].as<double>();
  nets::Network n(kind == "gpn" ? nets::gpnSpec(w) : nets::ppnSpec(w), cfg.seed);
  n.setCommand(commandLine("nets", argc, argv) + " (untrained)");
  n.save(args["out"].as<std::string>());
  printCounts(args["out"].as<std::string>().c_str(), n.spec(), n.params());
  return 0;
}

}  // namespace

int runNets(int argc, char** argv) {
  return dispatchVerbs("nets",
                       {{"info", "a checkpoint's network, or the paper's architectures", netsInfo},
                        {"init", "write an untrained network (benchmarks, pipeline checks)", netsInit}},
                       argc, argv);
}

}  // namespace experiments

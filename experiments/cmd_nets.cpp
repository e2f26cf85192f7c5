// `moretree nets info|init|average|predict`: what a network checkpoint holds, freshly initialised
// (untrained) networks for benchmarks and pipeline checks, the mean of networks of one spec, and
// the networks' maps of one case.
#include <cstdio>

#include "engine/planner.h"
#include "engine/push_sampler.h"
#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/drawing.h"
#include "experiments/png_io.h"
#include "experiments/prediction.h"
#include "experiments/solver.h"
#include "nets/network.h"
#include "nets/torch_evaluator.h"
#include "sim/renderer.h"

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

int netsAverage(int argc, char** argv) {
  cxxopts::Options opts("moretree nets average",
                        "Write the weighted mean of networks of one spec and normalisation, "
                        "parameter by parameter (a model soup of fine-tunings of one network)");
  opts.add_options()("models", "checkpoint files, comma-separated (at least two)",
                     cxxopts::value<std::string>())
      ("weights", "one weight a model, comma-separated (default: equal)",
       cxxopts::value<std::string>()->default_value(""))
      ("out", "checkpoint file", cxxopts::value<std::string>());
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("models")) throw std::invalid_argument("--models is required");
  if (!args.count("out")) throw std::invalid_argument("--out is required");
  const std::vector<std::string> files = splitList(args["models"].as<std::string>());
  if (files.size() < 2) throw std::invalid_argument("--models: name at least two checkpoints");
  const std::string wtext = args["weights"].as<std::string>();
  const std::vector<double> weights = wtext.empty() ? std::vector<double>{} : parseDoubleList(wtext, "--weights");
  if (!weights.empty() && weights.size() != files.size())
    throw std::invalid_argument("--weights: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(files.size()) + " models");
  std::vector<nets::Network> loaded;
  for (const std::string& f : files) loaded.push_back(nets::Network::load(f));
  std::vector<const nets::Network*> ptrs;
  for (const nets::Network& n : loaded) ptrs.push_back(&n);
  nets::Network mean = nets::averageNetworks(ptrs, files, weights);
  mean.setCommand(commandLine("nets", argc, argv));
  mean.save(args["out"].as<std::string>());
  printCounts(args["out"].as<std::string>().c_str(), mean.spec(), mean.params());
  std::printf("the mean of %zu networks: %s\n", files.size(), args["models"].as<std::string>().c_str());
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

int netsPredict(int argc, char** argv) {
  cxxopts::Options opts("moretree nets predict",
                        "The networks on one case: the grasp map with the best grasp (grasp.png), "
                        "the PPN map of the best push's direction in jet colours with its arrow "
                        "(push.png), and prediction.json");
  opts.add_options()("case", "case file (default: the generated case of --seed)", cxxopts::value<std::string>()->default_value(""))
      ("model", "GPN checkpoint", cxxopts::value<std::string>()->default_value(""))
      ("ppn", "PPN checkpoint", cxxopts::value<std::string>()->default_value(""))
      ("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("precision", "fp32 | fp16 | bf16", cxxopts::value<std::string>()->default_value("fp32"))
      ("gating", "the published finger-window gating of the grasp map (default: nets.gating)", cxxopts::value<bool>())
      ("unclipped", "push values as the network gives them, not clipped to [0, eta] (for comparing "
                    "builds)", cxxopts::value<bool>()->default_value("false"))
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/predict"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string gpn_file = args["model"].as<std::string>(), ppn_file = args["ppn"].as<std::string>();
  if (gpn_file.empty() && ppn_file.empty()) throw std::invalid_argument("--model (a GPN) or --ppn is required");
  const Config cfg = resolveConfig(args);
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  nets::TorchEvalConfig tc = torchEvalConfig(cfg);
  tc.device = args["device"].as<std::string>();
  tc.precision = args["precision"].as<std::string>();
  if (args.count("gating")) tc.gating = args["gating"].as<bool>();
  tc.clip_pushes = !args["unclipped"].as<bool>();
  auto load = [](const std::string& f) { return f.empty() ? nullptr : std::make_shared<nets::Network>(nets::Network::load(f)); };
  nets::TorchEvaluator ev(load(gpn_file), load(ppn_file), tc);
  const auto scene = caseOrGenerated(args["case"].as<std::string>(), cfg);
  sim::World world(cfg.sim);
  const sim::State st = world.load(scene);
  const sim::Renderer renderer(cfg.sim.workspace);
  const auto obs = std::make_shared<const sim::Observation>(renderer.render(st));
  const int n = obs->size;
  nets::GraspResult g;
  std::vector<engine::PushCandidate> cands;
  Prediction pred = predict(ev, obs, !gpn_file.empty(), !ppn_file.empty(), cfg, &g, &cands);
  pred.device = tc.device + " " + tc.precision;
  pred.gating = tc.gating;
  pred.window = tc.window;
  pred.clipped = tc.clip_pushes;
  const uint8_t green[3] = {40, 230, 40};
  if (pred.has_grasp) {
    // The maximum over orientations on the target, jet-coloured, with the best grasp drawn.
    const std::vector<uint8_t> img = graspPicture(*obs, g, cfg.sim);
    writePng8(out + "/grasp.png", n, n, 3, img.data());
    std::printf("GPN: max R %.4f at pixel (%d, %d), angle %d of 16 (%s)\n", g.value, g.row, g.col,
                g.angle, g.value > cfg.search.grasp_threshold ? "graspable" : "not graspable");
  }
  if (!ppn_file.empty()) {
    if (cands.empty()) throw std::runtime_error("nets predict: no valid push in this case");
    const std::vector<float>& v = pred.push_values;
    size_t b = 0;
    for (size_t i = 1; i < v.size(); ++i)
      if (v[i] > v[b]) b = i;
    const std::vector<float> map = ev.pushMap(obs, cands[b].angle);
    std::vector<uint8_t> img = obs->color;
    blendJet(img, n, map, static_cast<float>(tc.eta), {}, 0.65f);
    drawPush(img, n, cfg.sim.workspace, cands[b].push, green);
    writePng8(out + "/push.png", n, n, 3, img.data());
    std::printf("PPN: %zu pushes, best %.4f (push %zu, towards %.0f degrees)\n", v.size(), v[b], b,
                cands[b].angle * 180 / 3.14159265358979323846);
  }
  writeText(out + "/prediction.json", pred.toJson().dump(2) + "\n");
  std::printf("wrote %s/prediction.json%s%s\n", out.c_str(), gpn_file.empty() ? "" : ", grasp.png",
              ppn_file.empty() ? "" : ", push.png");
  return 0;
}

}  // namespace

int runNets(int argc, char** argv) {
  return dispatchVerbs("nets",
                       {{"info", "a checkpoint's network, or the paper's architectures", netsInfo},
                        {"init", "write an untrained network (benchmarks, pipeline checks)", netsInit},
                        {"average", "the weighted mean of networks of one spec (a model soup)", netsAverage},
                        {"predict", "grasp and push maps of one case as images and JSON", netsPredict}},
                       argc, argv);
}

}  // namespace experiments

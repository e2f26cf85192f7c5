// `moretree demo`: the README's main job. It generates an adversarial case from the seed (or
// reads --case) and retrieves its target with the configured planner (MORE-50 by default, with
// the shipped GPN, data/models/gpn_l3.pt (kShippedGpn), and the shipped PPN,
// data/models/ppn_v6.pt (kShippedPpn)), writing every step's image, search tree and the episode.
#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"

namespace experiments {

int runDemo(int argc, char** argv) {
  cxxopts::Options opts("moretree demo",
                        "Generate a case (or read one) and retrieve its target with MORE (or "
                        "--method), writing every step's image and tree");
  opts.add_options()("case", "case file (default: generate one from the seed)",
                     cxxopts::value<std::string>()->default_value(""))
      ("method", "mcts | more | ppn (default: search.method)", cxxopts::value<std::string>())
      ("budget", "rollouts per decision (default: search.budget)", cxxopts::value<int>())
      ("threads", "tree threads (default: search.threads)", cxxopts::value<int>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/demo"));
  addEvalOptions(opts, "shipped", "shipped");
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  std::string out;
  Config cfg = startRun(args, out);
  applySearchFlags(args, cfg);
  writeResolvedConfig(cfg, out);
  const auto scene = caseOrGenerated(args["case"].as<std::string>(), cfg);
  return solveIntoFolder(cfg, scene, evalOptions(args), out, "demo").success ? 0 : 3;
}

}  // namespace experiments

// `moretree solve`: one episode on one case with plain MCTS, MORE or the PPN policy. Writes the
// episode as JSON, one PNG per step (the observation with the chosen push's arrow or the grasp
// drawn) and each step's search tree as Graphviz dot (like the paper's Fig. 4).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/drawing.h"
#include "experiments/png_io.h"
#include "experiments/reports.h"
#include "experiments/solver.h"
#include "sim/case_generator.h"

namespace experiments {

std::shared_ptr<const sim::Scene> caseOrGenerated(const std::string& file, const Config& cfg) {
  if (!file.empty()) return std::make_shared<const sim::Scene>(sim::loadScene(file, cfg.sim.workspace));
  sim::Scene s = sim::generateCase(cfg.seed, 0, cfg.cases, cfg.sim).scene;
  s.name = "generated-seed" + std::to_string(cfg.seed);
  return std::make_shared<const sim::Scene>(std::move(s));
}

void applySearchFlags(const cxxopts::ParseResult& args, Config& cfg) {
  if (args.count("method")) cfg.search.method = args["method"].as<std::string>();
  engine::searchMethod(cfg.search);  // validates
  if (args.count("budget")) cfg.search.budget = args["budget"].as<int>();
  if (args.count("threads")) cfg.search.threads = args["threads"].as<int>();
  if (cfg.search.budget < 1 || cfg.search.budget > 100000)
    throw std::invalid_argument("--budget: expected 1..100000");
  if (cfg.search.threads < 1 || cfg.search.threads > 256)
    throw std::invalid_argument("--threads: expected 1..256");
}

engine::EpisodeResult solveIntoFolder(const Config& cfg, std::shared_ptr<const sim::Scene> scene,
                                      const EvalOptions& eo, const std::string& out,
                                      const char* label, robot::Executor* executor,
                                      const std::function<void(const engine::StepRecord&, nlohmann::json&)>& extra) {
  const sim::Workspace& ws = cfg.sim.workspace;
  sim::saveScene(*scene, out + "/case.txt");
  EvalStack evals(cfg, eo);
  Solver solver(cfg, evals);
  spdlog::info("{} {}: {} objects, {}-{} with {} thread(s), {}", label, scene->name,
               scene->objects.size(), cfg.search.method, cfg.search.budget, cfg.search.threads,
               evals.describe());
  nlohmann::json steps = nlohmann::json::array();
  const uint8_t push_colour[3] = {255, 40, 40}, grasp_colour[3] = {40, 220, 40};
  auto on_step = [&](const engine::StepRecord& r, const robot::Observed& before,
                     const engine::Planner& planner) {
    std::vector<uint8_t> rgb = before.image.color;
    if (!r.plan.stuck) {
      if (r.plan.action.kind == robot::Action::Kind::Push)
        drawPush(rgb, before.image.size, ws, r.plan.action.push, push_colour);
      else
        drawGrasp(rgb, before.image.size, cfg.sim, r.plan.action.grasp, grasp_colour);
    }
    const std::string stem = out + "/step" + std::to_string(r.step);
    writePng8(stem + ".png", before.image.size, before.image.size, 3, rgb.data());
    if (const engine::Tree* t = planner.lastTree())
      writeText(stem + "_tree.dot", t->toDot(planner.rules()->qM()));
    nlohmann::json j = stepJson(r, ws);
    j["state"] = stateJson(before.state, ws, &before.image);
    if (extra) extra(r, j);
    steps.push_back(j);
    const char* what = r.plan.stuck ? "no action"
                       : r.plan.action.kind == robot::Action::Kind::Push ? "push" : "grasp";
    std::printf("step %d: %s (max R %.2f), planned in %.3f s: %d iterations, %lld simulated%s\n",
                r.step, what, r.plan.root_grasp.value, r.plan_seconds,
                r.plan.stats.search.iterations, r.plan.stats.search.simulated,
                r.outcome.target_held ? "; target held" : "");
  };
  const engine::EpisodeResult ep =
      executor ? solver.solveOn(*executor, cfg.seed, on_step) : solver.solve(scene, cfg.seed, on_step);
  nlohmann::json doc = episodeSummaryJson(ep);
  doc["case"] = scene->name;
  doc["method"] = cfg.search.method;
  doc["budget"] = cfg.search.budget;
  doc["threads"] = cfg.search.threads;
  doc["evaluator"] = evals.describe();
  if (nets::BatchingServer* s = evals.server()) doc["mean_batch"] = s->stats().meanBatch();
  doc["steps"] = steps;
  writeText(out + "/episode.json", doc.dump(2) + "\n");
  std::printf("%s %s: %s-%d, %d thread(s): %s after %d action(s) (%d push(es)); planning "
              "%.2f s, execution %.2f s; %lld iterations, %lld pushes simulated; %s\n",
              label, scene->name.c_str(), cfg.search.method.c_str(), cfg.search.budget,
              cfg.search.threads, ep.end.c_str(), ep.actions, ep.pushes, ep.planning_seconds,
              ep.execution_seconds, ep.iterations, ep.simulated, out.c_str());
  return ep;
}

int runSolve(int argc, char** argv) {
  cxxopts::Options opts("moretree solve",
                        "Run one episode on a case with plain MCTS, MORE or the PPN policy");
  opts.add_options()("case", "case file (default: generate one from the seed)",
                     cxxopts::value<std::string>()->default_value(""))
      ("method", "mcts | more | ppn (default: search.method)", cxxopts::value<std::string>())
      ("budget", "rollouts per decision (default: search.budget)", cxxopts::value<int>())
      ("threads", "tree threads (default: search.threads)", cxxopts::value<int>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/solve"));
  addEvalOptions(opts, "shipped", "shipped");
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config cfg = resolveConfig(args);
  applySearchFlags(args, cfg);
  const EvalOptions eo = evalOptions(args);
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  writeResolvedConfig(cfg, out);
  const auto scene = caseOrGenerated(args["case"].as<std::string>(), cfg);
  return solveIntoFolder(cfg, scene, eo, out, "solve").success ? 0 : 3;
}

}  // namespace experiments

// `moretree cases generate|check`: the project's own adversarial cases.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/reports.h"
#include "sim/grasp_check.h"
#include "sim/renderer.h"

namespace experiments {
namespace {

using nlohmann::json;

int casesGenerate(int argc, char** argv) {
  cxxopts::Options opts("moretree cases generate",
                        "Generate tightly packed cases where the target cannot be grasped before a push");
  opts.add_options()("count", "number of cases", cxxopts::value<int>()->default_value("20"))
      ("objects", "objects per case, target included (lo-hi)",
       cxxopts::value<std::string>()->default_value("5-11"))
      ("threads", "worker threads (0: one per core)", cxxopts::value<int>()->default_value("0"))
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/cases"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config cfg = resolveConfig(args);
  const auto [lo, hi] = parseRange(args["objects"].as<std::string>(), "objects");
  if (lo < 2 || hi > 30) throw std::invalid_argument("--objects: expected a range within 2-30");
  cfg.cases.min_objects = lo;
  cfg.cases.max_objects = hi;
  const int count = args["count"].as<int>();
  if (count < 1 || count > 100000) throw std::invalid_argument("--count: expected 1..100000");
  int threads = args["threads"].as<int>();
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  writeResolvedConfig(cfg, out);  // with --objects applied

  std::vector<json> manifest(count);
  std::atomic<int> next{0}, done{0};
  std::mutex log_mutex;
  std::string error;
  std::vector<std::thread> workers;
  for (int t = 0; t < std::min(threads, count); ++t) {
    workers.emplace_back([&] {
      for (int i; (i = next++) < count;) {
        try {
          const sim::GeneratedCase gc = sim::generateCase(cfg.seed, i, cfg.cases, cfg.sim);
          char name[32];
          std::snprintf(name, sizeof name, "case%03d.txt", i);
          sim::Scene scene = gc.scene;
          scene.name = name;
          sim::saveScene(scene, out + "/" + name);
          manifest[i] = {{"file", name},
                         {"objects", scene.objects.size()},
                         {"target", sim::shapeName(scene.objects[0].shape)},
                         {"attempts", gc.attempts},
                         {"grasps_tried", gc.check.tried},
                         {"collision_free_descents", gc.check.collision_free},
                         {"grasps_simulated", gc.check.simulated}};
          std::lock_guard<std::mutex> lock(log_mutex);
          spdlog::info("{} ({}/{}): {} objects, target {}, {} attempt(s)", name, ++done, count,
                       scene.objects.size(), sim::shapeName(scene.objects[0].shape), gc.attempts);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(log_mutex);
          error = e.what();
        }
      }
    });
  }
  for (auto& w : workers) w.join();
  if (!error.empty()) throw std::runtime_error(error);
  json doc = {{"seed", cfg.seed}, {"count", count}, {"objects", {lo, hi}}, {"cases", manifest}};
  writeText(out + "/manifest.json", doc.dump(2) + "\n");
  std::printf("wrote %d cases to %s\n", count, out.c_str());
  return 0;
}

int casesCheck(int argc, char** argv) {
  cxxopts::Options opts("moretree cases check",
                        "For each case, search every grasp of the target with the grasp primitive");
  opts.add_options()("cases", "folder of case files", cxxopts::value<std::string>())
      ("max-candidates", "collision-free grasps to simulate per case",
       cxxopts::value<int>()->default_value("1000"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("cases")) throw std::invalid_argument("--cases is required");
  const Config cfg = resolveConfig(args);
  sim::GraspSearch search = cfg.cases.grasp_search;
  search.max_candidates = args["max-candidates"].as<int>();
  sim::World world(cfg.sim);
  sim::Renderer renderer(cfg.sim.workspace);
  int graspable = 0, total = 0;
  std::printf("%-12s %7s %7s %9s %9s %s\n", "case", "objects", "tried", "free", "success", "verdict");
  for (const std::string& file : sim::listCaseFiles(args["cases"].as<std::string>())) {
    auto scene = std::make_shared<const sim::Scene>(sim::loadScene(file, cfg.sim.workspace));
    const sim::State s = world.load(scene);
    const auto res = sim::searchTargetGrasps(world, renderer.render(s), search, false);
    ++total;
    graspable += !res.successes.empty();
    std::string verdict = res.successes.empty() ? (res.exhausted ? "adversarial" : "undecided")
                                                : "graspable";
    if (!res.successes.empty()) {
      const auto& g = res.successes.front();
      char buf[96];
      std::snprintf(buf, sizeof buf, " e.g. (%.4f, %.4f, %.3f rad)", g.x, g.y, g.theta);
      verdict += buf;
    }
    std::printf("%-12s %7d %7d %9d %9zu %s\n", scene->name.c_str(), s.numObjects(), res.tried,
                res.collision_free, res.successes.size(), verdict.c_str());
  }
  std::printf("%d of %d cases have a collision-free grasp of the target\n", graspable, total);
  return 0;
}

}  // namespace

int runCases(int argc, char** argv) {
  return dispatchVerbs(
      "cases",
      {{"generate", "make adversarial cases from a seed", casesGenerate},
       {"check", "report, per case, whether any grasp of the target succeeds before a push",
        casesCheck}},
      argc, argv);
}

}  // namespace experiments

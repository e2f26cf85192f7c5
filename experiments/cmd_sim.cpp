// `moretree sim render|push|bench`: the simulator on its own.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/reports.h"
#include "sim/random_push.h"
#include "sim/renderer.h"
#include "sim/sim_pool.h"

namespace experiments {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int simRender(int argc, char** argv) {
  cxxopts::Options opts("moretree sim render", "Render a case: color.png, height.png, mask.png, scene.json");
  opts.add_options()("case", "case file", cxxopts::value<std::string>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/render"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("case")) throw std::invalid_argument("--case is required");
  std::string out;
  const Config cfg = startRun(args, out);
  auto scene = std::make_shared<const sim::Scene>(
      sim::loadScene(args["case"].as<std::string>(), cfg.sim.workspace));
  sim::World world(cfg.sim);
  const sim::State s = world.load(scene);
  sim::Renderer renderer(cfg.sim.workspace);
  const sim::Observation obs = renderer.render(s);
  writeObservation(obs, out);
  writeText(out + "/scene.json", stateJson(s, cfg.sim.workspace, &obs).dump(2) + "\n");
  std::printf("%s: %d objects rendered into %s (target %d px)\n", scene->name.c_str(),
              s.numObjects(), out.c_str(), obs.pixelCount(0));
  return 0;
}

int simPush(int argc, char** argv) {
  cxxopts::Options opts("moretree sim push", "Simulate one push on a case and render before/after");
  opts.add_options()("case", "case file", cxxopts::value<std::string>())
      ("push", "x0,y0,x1,y1 in metres (robot base frame)", cxxopts::value<std::string>())
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/push"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("case") || !args.count("push"))
    throw std::invalid_argument("--case and --push are required");
  const std::vector<double> p = parseDoubleList(args["push"].as<std::string>(), "push");
  if (p.size() != 4) throw std::invalid_argument("--push: expected x0,y0,x1,y1");
  std::string out;
  const Config cfg = startRun(args, out);
  auto scene = std::make_shared<const sim::Scene>(
      sim::loadScene(args["case"].as<std::string>(), cfg.sim.workspace));
  sim::World world(cfg.sim);
  sim::Renderer renderer(cfg.sim.workspace);
  const sim::State before = world.load(scene);
  const sim::Push push{p[0], p[1], p[2], p[3]};
  const sim::PushReport rep = world.push(push);
  const sim::State after = world.state();
  const sim::Observation ob = renderer.render(before), oa = renderer.render(after);
  writeObservation(ob, out, "before_");
  writeObservation(oa, out, "after_");
  json report = pushJson(push, rep);
  report["before"] = stateJson(before, cfg.sim.workspace, &ob);
  report["after"] = stateJson(after, cfg.sim.workspace, &oa);
  writeText(out + "/report.json", report.dump(2) + "\n");
  std::printf("push (%.3f, %.3f) -> (%.3f, %.3f): %s, moved %zu object(s), peak force %.1f N, "
              "%d steps%s\n",
              push.x0, push.y0, push.x1, push.y1,
              rep.start_blocked ? "start blocked" : (rep.failed() ? "FAILED (target left)" : "ok"),
              rep.moved.size(), rep.peak_force, rep.steps, rep.aborted ? ", aborted" : "");
  return rep.start_blocked ? 1 : 0;
}

struct BenchCase {
  sim::State initial;
  std::vector<sim::Push> pushes;
};

int simBench(int argc, char** argv) {
  cxxopts::Options opts("moretree sim bench",
                        "Random valid pushes (each from a restored state) and renders on cases");
  opts.add_options()("cases", "folder of case files", cxxopts::value<std::string>())
      ("threads", "thread counts to measure", cxxopts::value<std::string>()->default_value("1"))
      ("pushes", "pushes per case", cxxopts::value<int>()->default_value("40"))
      ("renders", "renders per case", cxxopts::value<int>()->default_value("400"))
      ("out", "JSON result file", cxxopts::value<std::string>()->default_value("sim_bench.json"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("cases")) throw std::invalid_argument("--cases is required");
  const Config cfg = resolveConfig(args);
  const std::vector<int> threads = parseIntList(args["threads"].as<std::string>(), "threads");
  for (int t : threads)
    if (t < 1 || t > 1024) throw std::invalid_argument("--threads: " + std::to_string(t) + " is out of range [1, 1024]");
  const int pushes_per_case = args["pushes"].as<int>(), renders_per_case = args["renders"].as<int>();
  if (pushes_per_case < 1 || renders_per_case < 0)
    throw std::invalid_argument("--pushes must be >= 1 and --renders >= 0");

  // The same workload for every thread count: pushes drawn once per case from its resting state.
  std::vector<BenchCase> cases;
  {
    sim::World w(cfg.sim);
    int index = 0;
    for (const std::string& file : sim::listCaseFiles(args["cases"].as<std::string>())) {
      auto scene = std::make_shared<const sim::Scene>(sim::loadScene(file, cfg.sim.workspace));
      BenchCase bc;
      bc.initial = w.load(scene);
      std::mt19937_64 rng(cfg.seed * 1000003ull + index++);
      for (int k = 0; k < pushes_per_case; ++k)
        if (auto p = sim::randomValidPush(w, rng)) bc.pushes.push_back(*p);
      cases.push_back(std::move(bc));
    }
  }
  std::vector<std::pair<size_t, size_t>> items;  // (case, push)
  for (size_t c = 0; c < cases.size(); ++c)
    for (size_t k = 0; k < cases[c].pushes.size(); ++k) items.emplace_back(c, k);
  if (items.empty()) throw std::runtime_error("sim bench: no valid push found on any case");
  const int max_threads = *std::max_element(threads.begin(), threads.end());
  sim::SimPool pool(max_threads, cfg.sim);
  sim::Renderer renderer(cfg.sim.workspace);

  json results = json::array();
  // median_ms is the median push; 1000 / median_ms is the per-thread rate at the median.
  std::printf("%7s %9s %12s %10s %11s %8s %10s %13s %8s\n", "threads", "pushes/s",
              "pushes/s/thr", "median_ms", "1000/median", "p90_ms", "renders/s", "renders/s/thr",
              "scaling");
  double base_rate = 0;
  std::atomic<long long> tipped_any{0}, tipped_target{0};
  for (int T : threads) {
    std::vector<std::vector<double>> times(T);
    std::vector<long long> steps(T, 0), renders(T, 0);
    std::vector<std::thread> workers;
    // Threads take the next push from one queue (case by case), so that the slowest pushes
    // do not pile up on one thread.
    std::atomic<size_t> next{0};
    const auto t0 = Clock::now();
    for (int t = 0; t < T; ++t) {
      workers.emplace_back([&, t] {
        sim::World& world = pool.world(t);
        for (size_t i; (i = next++) < items.size();) {
          const BenchCase& bc = cases[items[i].first];
          const auto a = Clock::now();
          const sim::PushReport r = world.push(bc.initial, bc.pushes[items[i].second]);
          times[t].push_back(seconds(a, Clock::now()));
          steps[t] += r.steps;
          if (T == threads.front()) {
            // The first pass also counts the pushes that tip an object onto a neighbour.
            const sim::State after = world.state();
            const bool target = sim::leanDegrees(after.pose(0)) > sim::kLeaningDegrees;
            bool any = target;
            for (int o = 1; o < after.numObjects() && !any; ++o) any = sim::leanDegrees(after.pose(o)) > sim::kLeaningDegrees;
            tipped_any += any;
            tipped_target += target;
          }
        }
      });
    }
    for (auto& w : workers) w.join();
    const double push_wall = seconds(t0, Clock::now());
    workers.clear();
    const auto r0 = Clock::now();
    for (int t = 0; t < T; ++t) {
      workers.emplace_back([&, t] {
        sim::Observation obs;
        for (const BenchCase& bc : cases)
          for (int k = t; k < renders_per_case; k += T) {
            renderer.render(bc.initial, obs);
            ++renders[t];
          }
      });
    }
    for (auto& w : workers) w.join();
    const double render_wall = seconds(r0, Clock::now());
    std::vector<double> all;
    long long total_steps = 0, total_renders = 0;
    for (int t = 0; t < T; ++t) {
      all.insert(all.end(), times[t].begin(), times[t].end());
      total_steps += steps[t];
      total_renders += renders[t];
    }
    std::sort(all.begin(), all.end());
    const double rate = all.size() / push_wall;
    const double rrate = total_renders / std::max(render_wall, 1e-9);
    if (base_rate == 0) base_rate = rate / T;  // per-thread rate of the first count
    const double median = all[all.size() / 2] * 1e3, p90 = all[all.size() * 9 / 10] * 1e3;
    const double scaling = rate / base_rate;
    std::printf("%7d %9.0f %12.0f %10.3f %11.0f %8.3f %10.0f %13.0f %8.2f\n", T, rate, rate / T,
                median, 1e3 / median, p90, rrate, rrate / T, scaling);
    results.push_back({{"threads", T},
                       {"pushes", all.size()},
                       {"pushes_per_s", rate},
                       {"pushes_per_s_per_thread", rate / T},
                       {"median_push_ms", median},
                       {"p90_push_ms", p90},
                       {"median_pushes_per_s_per_thread", 1e3 / median},
                       {"steps_per_push", double(total_steps) / all.size()},
                       {"renders", total_renders},
                       {"renders_per_s", rrate},
                       {"renders_per_s_per_thread", rrate / T},
                       {"scaling_vs_first", scaling}});
  }
  std::printf("pushes that left an object leaning more than %.0f degrees from its nearest face: %lld of %zu "
              "(the target: %lld)\n", sim::kLeaningDegrees, tipped_any.load(), items.size(), tipped_target.load());
  json doc = {{"cases", args["cases"].as<std::string>()},
              {"num_cases", cases.size()},
              {"pushes_tipping_an_object", tipped_any.load()},
              {"pushes_tipping_the_target", tipped_target.load()},
              {"hardware_threads", std::thread::hardware_concurrency()},
              {"results", results},
              {"config", json::parse(configToJson(cfg))}};
  writeText(args["out"].as<std::string>(), doc.dump(2) + "\n");
  std::printf("wrote %s\n", args["out"].as<std::string>().c_str());
  return 0;
}

}  // namespace

int simBenchCommand(int argc, char** argv) { return simBench(argc, argv); }

int runSim(int argc, char** argv) {
  return dispatchVerbs("sim",
                       {{"render", "render a case (color, height, mask, scene.json)", simRender},
                        {"push", "simulate one push and render before/after", simPush},
                        {"bench", "pushes/s and renders/s on a folder of cases over thread counts",
                         simBench}},
                       argc, argv);
}

}  // namespace experiments

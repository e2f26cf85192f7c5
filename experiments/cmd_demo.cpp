// `moretree demo`: the README's main job, the most complete pipeline that exists now:
// generate a case, simulate pushes on it, write the renders and reports.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/reports.h"
#include "sim/case_generator.h"
#include "sim/grasp_check.h"
#include "sim/random_push.h"
#include "sim/renderer.h"

namespace experiments {

int runDemo(int argc, char** argv) {
  cxxopts::Options opts("moretree demo",
                        "Generate a case (or read one), push in it, render every step, then "
                        "search for a grasp of the target");
  opts.add_options()("case", "case file (default: generate one from the seed)",
                     cxxopts::value<std::string>()->default_value(""))
      ("pushes", "pushes to simulate", cxxopts::value<int>()->default_value("3"))
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/demo"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const int pushes = args["pushes"].as<int>();
  if (pushes < 0 || pushes > 1000) throw std::invalid_argument("--pushes: expected 0..1000");
  std::string out;
  const Config cfg = startRun(args, out);
  const auto t0 = std::chrono::steady_clock::now();

  sim::Scene scene;
  if (args["case"].as<std::string>().empty()) {
    spdlog::info("generating an adversarial case from seed {}", cfg.seed);
    sim::GeneratedCase gc = sim::generateCase(cfg.seed, 0, cfg.cases, cfg.sim);
    scene = gc.scene;
    scene.name = "generated";
    spdlog::info("case: {} objects, target {}, {} attempt(s)", scene.objects.size(),
                 sim::shapeName(scene.objects[0].shape), gc.attempts);
  } else {
    scene = sim::loadScene(args["case"].as<std::string>(), cfg.sim.workspace);
  }
  sim::saveScene(scene, out + "/case.txt");
  auto shared = std::make_shared<const sim::Scene>(scene);
  sim::World world(cfg.sim);
  sim::Renderer renderer(cfg.sim.workspace);
  sim::State state = world.load(shared);
  sim::Observation obs = renderer.render(state);
  writeObservation(obs, out, "step0_");
  nlohmann::json steps = nlohmann::json::array();
  steps.push_back({{"step", 0}, {"state", stateJson(state, cfg.sim.workspace, &obs)}});

  std::mt19937_64 rng(cfg.seed);
  int done = 0;
  bool failed = false;
  for (int k = 1; k <= pushes && !failed; ++k) {
    const auto push = sim::randomValidPush(world, rng);
    if (!push) {
      spdlog::warn("no valid push found at step {}", k);
      break;
    }
    const sim::PushReport rep = world.push(*push);
    state = world.state();
    obs = renderer.render(state);
    const std::string prefix = "step" + std::to_string(k) + "_";
    writeObservation(obs, out, prefix);
    nlohmann::json j = pushJson(*push, rep);
    j["step"] = k;
    j["state"] = stateJson(state, cfg.sim.workspace, &obs);
    steps.push_back(j);
    std::printf("step %d: push (%.3f, %.3f) -> (%.3f, %.3f): moved %zu, peak %.1f N, %d steps%s\n",
                k, push->x0, push->y0, push->x1, push->y1, rep.moved.size(), rep.peak_force,
                rep.steps, rep.failed() ? ", target LEFT the workspace" : "");
    failed = rep.failed();
    ++done;
  }
  sim::GraspSearch search = cfg.cases.grasp_search;
  const auto grasps = sim::searchTargetGrasps(world, obs, search, true);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = {{"case", scene.name},
                            {"objects", scene.objects.size()},
                            {"pushes", done},
                            {"target_left", failed},
                            {"target_graspable", !grasps.successes.empty()},
                            {"grasps_tried", grasps.tried},
                            {"seconds", secs},
                            {"steps", steps}};
  writeText(out + "/report.json", summary.dump(2) + "\n");
  std::printf("demo: %zu objects, %d push(es), target %s, a grasp of the target %s; %.2f s; "
              "renders and report.json in %s\n",
              scene.objects.size(), done, failed ? "left the workspace" : "in the workspace",
              grasps.successes.empty() ? "is not yet possible" : "now succeeds", secs, out.c_str());
  return 0;
}

}  // namespace experiments

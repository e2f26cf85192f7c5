// `moretree demo`: the README's main job, the most complete pipeline that exists now:
// generate a case, push in it until the target can be grasped, grasp it, and write every
// step's renders and a report. Until the planners land (issue 4), each push is chosen by a
// one-step look-ahead over the method's push candidates: simulate each, keep the first after
// which a grasp of the target succeeds, else the one leaving the most collision-free grasp
// descents of the target.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>

#include "engine/push_sampler.h"
#include "engine/transition_cache.h"
#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/reports.h"
#include "sim/case_generator.h"
#include "sim/grasp_check.h"
#include "sim/renderer.h"

namespace experiments {

int runDemo(int argc, char** argv) {
  cxxopts::Options opts("moretree demo",
                        "Generate a case (or read one), push until the target can be grasped "
                        "(one-step look-ahead over the method's push candidates), grasp it, and "
                        "render every step");
  opts.add_options()("case", "case file (default: generate one from the seed)",
                     cxxopts::value<std::string>()->default_value(""))
      ("pushes", "most pushes before giving up", cxxopts::value<int>()->default_value("5"))
      ("out", "output folder", cxxopts::value<std::string>()->default_value("runs/demo"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const int max_pushes = args["pushes"].as<int>();
  if (max_pushes < 0 || max_pushes > 100) throw std::invalid_argument("--pushes: expected 0..100");
  std::string out;
  const Config cfg = startRun(args, out);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Workspace& ws = cfg.sim.workspace;

  sim::Scene scene;
  if (args["case"].as<std::string>().empty()) {
    spdlog::info("generating an adversarial case from seed {}", cfg.seed);
    sim::GeneratedCase gc = sim::generateCase(cfg.seed, 0, cfg.cases, cfg.sim);
    scene = gc.scene;
    scene.name = "generated";
    spdlog::info("case: {} objects, target {}, {} attempt(s)", scene.objects.size(),
                 sim::shapeName(scene.objects[0].shape), gc.attempts);
  } else {
    scene = sim::loadScene(args["case"].as<std::string>(), ws);
  }
  sim::saveScene(scene, out + "/case.txt");
  sim::World world(cfg.sim);
  sim::Renderer renderer(ws);
  sim::State state = world.load(std::make_shared<const sim::Scene>(scene));
  sim::Observation obs = renderer.render(state);
  writeObservation(obs, out, "step0_");
  nlohmann::json steps = nlohmann::json::array();
  steps.push_back({{"step", 0}, {"state", stateJson(state, ws, &obs)}});

  const sim::GraspSearch search = cfg.cases.grasp_search;
  sim::GraspSearchResult grasps = sim::searchTargetGrasps(world, obs, search, true);
  engine::TransitionCache cache;
  int pushes = 0;
  bool failed = false;
  while (grasps.successes.empty() && pushes < max_pushes) {
    const auto candidates = engine::samplePushes(obs, ws, cfg.seed + pushes);
    const engine::PushCandidate* best = nullptr;
    double best_score = -1;
    for (const engine::PushCandidate& c : candidates) {
      const auto t = cache.get(state, c.push, world);
      if (t->report.start_blocked || t->report.failed()) continue;
      world.restore(t->next);
      const auto g = sim::searchTargetGrasps(world, renderer.render(t->next), search, true);
      const double score = g.successes.empty() ? g.collision_free : 1e9;
      if (score > best_score) best = &c, best_score = score;
      if (!g.successes.empty()) break;
    }
    if (!best) {
      spdlog::warn("no push candidate left at step {}", pushes + 1);
      break;
    }
    const auto chosen = cache.get(state, best->push, world);  // simulated above: a hit
    const sim::PushReport& rep = chosen->report;
    state = chosen->next;
    world.restore(state);
    obs = renderer.render(state);
    ++pushes;
    writeObservation(obs, out, "step" + std::to_string(pushes) + "_");
    grasps = sim::searchTargetGrasps(world, obs, search, true);
    nlohmann::json j = pushJson(best->push, rep);
    j["step"] = pushes;
    j["pushed_object"] = best->object;
    j["candidates"] = candidates.size();
    j["target_graspable"] = !grasps.successes.empty();
    j["state"] = stateJson(state, ws, &obs);
    steps.push_back(j);
    std::printf("step %d: push object %d (%.3f, %.3f) -> (%.3f, %.3f) of %zu candidates: moved "
                "%zu, peak %.1f N%s\n",
                pushes, best->object, best->push.x0, best->push.y0, best->push.x1, best->push.y1,
                candidates.size(), rep.moved.size(), rep.peak_force,
                grasps.successes.empty() ? "" : "; the target is graspable");
    failed = rep.failed();
    if (failed) break;
  }
  nlohmann::json grasp_json = nullptr;
  bool retrieved = false;
  if (!grasps.successes.empty()) {
    const sim::Grasp g = grasps.successes.front();
    const sim::GraspReport gr = world.grasp(g);
    retrieved = gr.success();
    grasp_json = graspJson(g, gr);
    std::printf("grasp (%.3f, %.3f, %.2f rad): %s\n", g.x, g.y, g.theta,
                sim::graspOutcomeName(gr.outcome));
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = {{"case", scene.name},
                            {"objects", scene.objects.size()},
                            {"pushes", pushes},
                            {"pushes_simulated", cache.misses()},
                            {"target_left", failed},
                            {"retrieved", retrieved},
                            {"grasp", grasp_json},
                            {"seconds", secs},
                            {"steps", steps}};
  writeText(out + "/report.json", summary.dump(2) + "\n");
  std::printf("demo: %zu objects, %d push(es) (%d simulated), target %s; %.2f s; renders and "
              "report.json in %s\n",
              scene.objects.size(), pushes, static_cast<int>(cache.misses()),
              retrieved ? "retrieved" : (failed ? "left the workspace" : "not retrieved"), secs,
              out.c_str());
  return 0;
}

}  // namespace experiments

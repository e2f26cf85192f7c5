// `moretree collect mcts`: System 2 makes the data System 1 learns from. Generated scenes are
// solved with plain MCTS in collection mode (budget 300, early stops only after 50 rollouts);
// every tree of every step leaves its labelled pushes. Each arrangement is solved again with
// other objects as the target (random-target augmentation). One shard per scene, written
// atomically, so an interrupted run resumes where it stopped.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "engine/recording.h"
#include "nets/grasp_data.h"
#include "sim/random_push.h"
#include "sim/renderer.h"
#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"
#include "sim/case_generator.h"

namespace experiments {
namespace {

using nlohmann::json;

/// The scene with object `target` moved to index 0 (the target).
std::shared_ptr<const sim::Scene> withTarget(const sim::Scene& s, int target) {
  auto out = std::make_shared<sim::Scene>(s);
  std::swap(out->objects[0], out->objects[target]);
  out->name = s.name + "-target" + std::to_string(target);
  return out;
}

void progress(int done, int total, long long records, double secs) {
  const int width = 30;
  const int filled = total ? width * done / total : width;
  std::string bar(filled, '=');
  bar.resize(width, ' ');
  const double eta = done ? secs / done * (total - done) : 0.0;
  std::fprintf(stderr, "\r[%s] %d/%d scenes, %lld transitions, %.0f s, ETA %.0f s ", bar.c_str(),
               done, total, records, secs, eta);
  std::fflush(stderr);
}

/// One thread's work on scene `index`, whose shard is to be written at `path`.
using SceneWork = std::function<void(int index, const std::string& path)>;

/// Runs the scenes [0, scenes) whose shard `out/<stem>_NNNNN.shard` does not exist yet, on
/// `workers` threads (0: one per core; resolved in place). Each thread gets its own work
/// function from `make_work` (its worlds, evaluators, ...). The first error stops every thread
/// and is rethrown. Returns the number of scenes skipped because their shard exists.
int forEachMissingShard(int scenes, int& workers, const std::string& out, const char* stem,
                        const std::function<SceneWork()>& make_work) {
  if (workers <= 0) workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::min(workers, scenes);
  std::atomic<int> next{0}, skipped{0};
  std::mutex error_mutex;
  std::string first_error;
  auto loop = [&] {
    try {
      const SceneWork work = make_work();
      for (;;) {
        const int i = next++;
        if (i >= scenes) break;
        char name[96];
        std::snprintf(name, sizeof name, "/%s_%05d.shard", stem, i);
        const std::string path = out + name;
        if (std::filesystem::exists(path)) {
          ++skipped;
          continue;
        }
        work(i, path);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (first_error.empty()) first_error = e.what();
      next = scenes;  // stop the others
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(loop);
  for (std::thread& t : pool) t.join();
  std::fprintf(stderr, "\n");
  if (!first_error.empty()) throw std::runtime_error(first_error);
  return skipped.load();
}

int collectMcts(int argc, char** argv) {
  cxxopts::Options opts("moretree collect mcts",
                        "Solve generated scenes with plain MCTS and record the labelled pushes "
                        "of every tree (PPN training data)");
  opts.add_options()("scenes", "scenes to generate and solve", cxxopts::value<int>()->default_value("10"))
      ("budget", "MCTS budget per decision", cxxopts::value<int>()->default_value("300"))
      ("targets", "targets per arrangement (1 = no augmentation)", cxxopts::value<int>()->default_value("2"))
      ("workers", "scenes solved at once (0: one per core)", cxxopts::value<int>()->default_value("0"))
      ("out", "output folder (resumable)", cxxopts::value<std::string>()->default_value("runs/collect_mcts"));
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config cfg = resolveConfig(args);
  const int scenes = args["scenes"].as<int>();
  const int targets = args["targets"].as<int>();
  if (scenes < 1 || scenes > 1000000) throw std::invalid_argument("--scenes: expected 1..1000000");
  if (targets < 1 || targets > 30) throw std::invalid_argument("--targets: expected 1..30");
  cfg.search.method = "mcts";
  cfg.search.budget = args["budget"].as<int>();
  if (cfg.search.budget < 1 || cfg.search.budget > 100000)
    throw std::invalid_argument("--budget: expected 1..100000");
  cfg.search.collection = true;
  cfg.search.threads = 1;  // one scene per core instead
  int workers = args["workers"].as<int>();
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  writeResolvedConfig(cfg, out);
  const EvalOptions eo = evalOptions(args);

  std::atomic<int> done{0};
  std::atomic<long long> records{0}, episodes{0}, retrieved{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // With a network, one evaluator behind the batching server serves every worker: the workers'
  // leaves share its batches, and the replica is warmed up (tuned, its passes captured) once.
  // With a replica per worker (session 17, an H200), two workers aborted the run while capturing
  // CUDA graphs (c10::AcceleratorError), and without graphs sixteen took 276 s to warm up side
  // by side. The stand-ins are answered on each worker's own thread.
  auto shared = std::make_shared<EvalStack>(cfg, eo);
  if (!shared->server()) shared.reset();
  const int skipped = forEachMissingShard(scenes, workers, out, "scene", [&]() -> SceneWork {
    std::shared_ptr<EvalStack> evals = shared;
    if (!evals) evals = std::make_shared<EvalStack>(cfg, eo);
    auto solver = std::make_shared<Solver>(cfg, *evals);
    return [&, evals, solver](int i, const std::string& path) {
        sim::Scene scene = sim::generateCase(cfg.seed, i, cfg.cases, cfg.sim).scene;
        scene.name = "scene" + std::to_string(i);
        // The original target, then others drawn without repetition.
        std::vector<int> order(scene.objects.size());
        for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
        std::mt19937_64 rng(cfg.seed * 1000003ULL + static_cast<uint64_t>(i));
        std::shuffle(order.begin() + 1, order.end(), rng);
        std::vector<nets::PushRecord> recs;
        for (int k = 0; k < std::min<int>(targets, order.size()); ++k) {
          const auto s = withTarget(scene, order[k]);
          const engine::EpisodeResult ep = solver->solve(
              s, cfg.seed + static_cast<uint64_t>(i) * 7919 + k,
              [&](const engine::StepRecord&, const robot::Observed&, const engine::Planner& p) {
                if (const engine::Tree* t = p.lastTree()) {
                  auto r = engine::recordTree(*t, *p.rules(), solver->renderer(), i, order[k]);
                  recs.insert(recs.end(), std::make_move_iterator(r.begin()),
                              std::make_move_iterator(r.end()));
                }
              });
          ++episodes;
          retrieved += ep.success;
        }
        nets::writePushShard(path, cfg.sim.workspace.size, recs);
        records += static_cast<long long>(recs.size());
        progress(++done, scenes, records, elapsed());
    };
  });
  const json manifest = {{"scenes", scenes},
                         {"targets_per_scene", targets},
                         {"budget", cfg.search.budget},
                         {"seed", cfg.seed},
                         {"evaluator", eo.gpn + "/" + eo.ppn},
                         {"shard_format", "docs/data-formats.md (MOREPUSH v1)"},
                         {"skipped_existing", skipped},
                         {"new_transitions", records.load()},
                         {"episodes", episodes.load()},
                         {"retrieved", retrieved.load()},
                         {"seconds", elapsed()}};
  writeText(out + "/manifest.json", manifest.dump(2) + "\n");
  std::printf("collect mcts: %d scenes (%d already there), %lld episodes (%lld retrieved), %lld "
              "new transitions in %.1f s with %d workers (%s); shards in %s\n",
              scenes, skipped, episodes.load(), retrieved.load(), records.load(), elapsed(), workers,
              shared ? "one served evaluator shared" : "an evaluator each", out.c_str());
  return 0;
}

int collectGrasps(int argc, char** argv) {
  cxxopts::Options opts("moretree collect grasps",
                        "Self-supervised grasp attempts for GPN training: generated cluttered "
                        "scenes, also after random pushes; grasps on and around the target at "
                        "all 16 angles, run with the physics grasp primitive");
  opts.add_options()("scenes", "scenes to generate", cxxopts::value<int>()->default_value("10"))
      ("pushes", "states per scene: the initial one and after 1..P random pushes", cxxopts::value<int>()->default_value("3"))
      ("stride", "grasp centres on every stride-th target pixel (x 16 angles); a descent that "
                 "collides is labelled without physics", cxxopts::value<int>()->default_value("2"))
      ("physics", "collision-free descents on the target run with physics per state (at random)",
       cxxopts::value<int>()->default_value("24"))
      ("around", "grasp centres per state around the target (x 16 angles)", cxxopts::value<int>()->default_value("2"))
      ("adversarial", "every other scene adversarial (else all loose: gathered, unchecked)",
       cxxopts::value<bool>()->default_value("true"))
      ("top", "with --gpn CHECKPOINT: also run the network's K best distinct grasps of each state "
              "(on-policy: where its maximum is wrong)", cxxopts::value<int>()->default_value("0"))
      ("pick", "with --gpn CHECKPOINT: each push is the best of K random valid pushes by the "
               "network's max R in the state it leads to (the states a search on that value "
               "reaches, where the network is most often too sure; 1: random)",
       cxxopts::value<int>()->default_value("1"))
      ("leaning", "every state one in which a push tipped an object onto a neighbour (leaning more than "
                  "10 degrees from its nearest face), found with up to K random valid pushes from the state "
                  "before; that object becomes the target (the colours stay) and the chain goes on from it "
                  "(0: off)", cxxopts::value<int>()->default_value("0"))
      ("regrasp", "every state after the first is the scene a failed grasp left (the state a planner "
                  "retries in): the first of up to K grasps on the target, tried from the state before (with "
                  "--gpn, the network's best distinct grasps first, then random ones), that descends freely, "
                  "fails, moves something and leaves the target in the workspace; a random valid push where "
                  "none does (0: off)", cxxopts::value<int>()->default_value("0"))
      ("robust", "a grasp that holds counts as a success only if the same grasp moved 1..K px either "
                 "way along its closing axis holds too; else it gets the first failing one's outcome "
                 "(0: off)", cxxopts::value<int>()->default_value("0"))
      ("workers", "scenes at once (0: one per core)", cxxopts::value<int>()->default_value("0"))
      ("out", "output folder (resumable)", cxxopts::value<std::string>()->default_value("runs/collect_grasps"));
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  const int scenes = args["scenes"].as<int>(), pushes = args["pushes"].as<int>();
  const int stride = args["stride"].as<int>(), physics_per_state = args["physics"].as<int>();
  const int around = args["around"].as<int>();
  if (scenes < 1 || scenes > 1000000) throw std::invalid_argument("--scenes: expected 1..1000000");
  if (pushes < 0 || pushes > 50) throw std::invalid_argument("--pushes: expected 0..50");
  if (stride < 1 || stride > 64) throw std::invalid_argument("--stride: expected 1..64");
  if (physics_per_state < 0 || physics_per_state > 10000) throw std::invalid_argument("--physics: expected 0..10000");
  if (around < 0 || around > 1000) throw std::invalid_argument("--around: expected 0..1000");
  const int top = args["top"].as<int>();
  if (top < 0 || top > 1000) throw std::invalid_argument("--top: expected 0..1000");
  const int robust = args["robust"].as<int>();
  if (robust < 0 || robust > 8) throw std::invalid_argument("--robust: expected 0..8 px");
  const EvalOptions eo = evalOptions(args);
  if (top > 0 && eo.gpn == "oracle") throw std::invalid_argument("--top: needs --gpn CHECKPOINT");
  const int pick = args["pick"].as<int>();
  if (pick < 1 || pick > 100) throw std::invalid_argument("--pick: expected 1..100");
  if (pick > 1 && eo.gpn == "oracle") throw std::invalid_argument("--pick: needs --gpn CHECKPOINT");
  const int leaning = args["leaning"].as<int>();
  if (leaning < 0 || leaning > 100000) throw std::invalid_argument("--leaning: expected 0..100000 pushes");
  if (leaning > 0 && pick > 1) throw std::invalid_argument("--leaning: not with --pick (each finds its own pushes)");
  const int regrasp = args["regrasp"].as<int>();
  if (regrasp < 0 || regrasp > 1000) throw std::invalid_argument("--regrasp: expected 0..1000 grasps");
  if (regrasp > 0 && (pick > 1 || leaning > 0))
    throw std::invalid_argument("--regrasp: not with --pick or --leaning (each finds its own states)");
  // One evaluator (behind the batching server) for every worker.
  const bool networked = top > 0 || pick > 1 || (regrasp > 0 && eo.gpn != "oracle");
  std::unique_ptr<EvalStack> evals = networked ? std::make_unique<EvalStack>(cfg, eo) : nullptr;
  int workers = args["workers"].as<int>();
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  writeResolvedConfig(cfg, out);
  constexpr double kPi = 3.14159265358979323846;
  std::atomic<int> done{0};
  std::atomic<long long> attempts{0}, successes{0}, physics{0}, top_run{0}, top_held{0};
  std::atomic<long long> robust_checked{0}, robust_relabelled{0}, robust_physics{0};
  std::atomic<long long> picked_pushes{0}, candidate_pushes{0};
  std::atomic<long long> leaning_states{0}, leaning_retargeted{0}, leaning_pushes{0};
  std::atomic<long long> regrasp_states{0}, regrasp_tried{0}, regrasp_pushes{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const int skipped = forEachMissingShard(scenes, workers, out, "grasps", [&]() -> SceneWork {
    auto owned = std::make_shared<sim::World>(cfg.sim);
    return [&, owned](int i, const std::string& path) {
        sim::World& world = *owned;
        const sim::Renderer renderer(cfg.sim.workspace);
        const sim::Workspace& ws = cfg.sim.workspace;
        // Loose scenes (packed, not checked) give the successful grasps; adversarial ones the
        // near misses of the hard cases.
        sim::CaseGeneratorConfig gen = cfg.cases;
        gen.adversarial = args["adversarial"].as<bool>() && i % 2 == 1;
        const sim::Scene scene = sim::generateCase(cfg.seed, i, gen, cfg.sim).scene;
        world.load(std::make_shared<const sim::Scene>(scene));
        std::mt19937_64 rng(cfg.seed * 7919ULL + static_cast<uint64_t>(i));
        std::vector<nets::GraspSample> samples;
        const int n = ws.size;
        auto graspAt = [&](int px, int a) {
          sim::Grasp g;
          sim::pixelToWorld(ws, {px / n, px % n}, g.x, g.y);
          g.theta = 2 * kPi * a / nets::kGraspAngles;
          return g;
        };
        // The network's K best grasps as (pixel, angle): the K largest values of its (gated)
        // map, each at least 4 px or 2 angles away from those picked before.
        auto bestGrasps = [&](const sim::Observation& o, int k) {
          const auto obs = std::make_shared<const sim::Observation>(o);
          const nets::GraspResult g = evals->gpn().submitGrasp({obs, true}).get();
          std::vector<int> order;
          for (size_t j = 0; j < g.map.size(); ++j)
            if (g.map[j] > 0) order.push_back(static_cast<int>(j));
          const size_t keep = std::min<size_t>(order.size(), 4096);
          std::partial_sort(order.begin(), order.begin() + keep, order.end(),
                            [&](int a, int b) { return g.map[a] > g.map[b]; });
          std::vector<std::array<int, 3>> picked;  // angle, row, col
          std::vector<std::pair<int, int>> best;
          for (size_t j = 0; j < keep && static_cast<int>(picked.size()) < k; ++j) {
            const int a = order[j] / (n * n), r = (order[j] / n) % n, c = order[j] % n;
            bool close = false;
            for (const auto& q : picked) {
              const int da = std::abs(q[0] - a), dang = std::min(da, nets::kGraspAngles - da);
              close = close || (dang < 2 && std::abs(q[1] - r) < 4 && std::abs(q[2] - c) < 4);
            }
            if (close) continue;
            picked.push_back({a, r, c});
            best.emplace_back(r * n + c, a);
          }
          return best;
        };
        for (int p = 0; p <= pushes; ++p) {
          auto targetLeft = [&] {
            const sim::Pose t = world.state().pose(0);
            return t.x < ws.x_min || t.x > ws.x_max || t.y < ws.y_min || t.y > ws.y_max;
          };
          if (p > 0 && regrasp > 0) {
            // The scene a failed grasp left: of the grasps on the target whose descent is free,
            // the network's best first, then the others in random order (every stride-th
            // pixel, all angles).
            const sim::Observation o = renderer.render(world.state());
            std::vector<sim::Grasp> cands;
            if (evals)
              for (const auto& [px, a] : bestGrasps(o, regrasp)) cands.push_back(graspAt(px, a));
            std::vector<sim::Grasp> free_on = sim::freeTargetGrasps(world, o, stride, nets::kGraspAngles);
            std::shuffle(free_on.begin(), free_on.end(), rng);
            cands.insert(cands.end(), free_on.begin(), free_on.end());
            long long run = 0;
            const bool found = sim::failedGraspState(world, cands, regrasp, &run) >= 0;
            regrasp_tried += run;
            if (found) {
              ++regrasp_states;
            } else {
              const auto push = sim::randomValidPush(world, rng);
              if (!push) break;
              world.push(*push);
              ++regrasp_pushes;
              if (targetLeft()) break;
            }
          } else if (leaning > 0) {
            // A state in which some object leans on a neighbour, that object the target.
            long long simulated = 0;
            const int j = sim::pushUntilLeaning(world, rng, leaning, sim::kLeaningDegrees, &simulated);
            leaning_pushes += simulated;
            if (j < 0) break;
            ++leaning_states;
            if (j != 0) world.restore(sim::withTarget(world.state(), j)), ++leaning_retargeted;
          } else if (p > 0 && pick > 1) {
            // The best of `pick` random pushes by the network's max R where it leads (a push
            // that takes the target out of the workspace is not a candidate).
            long long simulated = 0;
            const bool moved = sim::pushBestOfRandom(world, rng, pick, [&](const sim::World&) -> std::optional<double> {
              if (targetLeft()) return std::nullopt;
              const auto obs = std::make_shared<const sim::Observation>(renderer.render(world.state()));
              return evals->gpn().submitGrasp({obs, false}).get().value;
            }, &simulated);
            candidate_pushes += simulated;
            if (!moved) break;
            ++picked_pushes;
          } else if (p > 0) {
            const auto push = sim::randomValidPush(world, rng);
            if (!push) break;
            world.push(*push);
            if (targetLeft()) break;  // the target left
          }
          const sim::State st = world.state();
          nets::GraspSample smp;
          smp.obs = renderer.render(st);
          smp.scene = i;
          smp.pushes = p;
          smp.state_hash = st.hash();
          // Target pixels, and pixels within 8 px of the target but off it.
          std::vector<int> on_px, near_px;
          for (int r = 0; r < n; ++r)
            for (int c = 0; c < n; ++c) {
              if (smp.obs.maskAt(r, c) == 1) {
                on_px.push_back(r * n + c);
                continue;
              }
              bool near = false;
              for (int dr = -8; dr <= 8 && !near; dr += 4)
                for (int dc = -8; dc <= 8 && !near; dc += 4) {
                  const int rr = r + dr, cc = c + dc;
                  near = rr >= 0 && cc >= 0 && rr < n && cc < n && smp.obs.maskAt(rr, cc) == 1;
                }
              if (near) near_px.push_back(r * n + c);
            }
          if (on_px.empty()) break;
          auto record = [&](const nets::GraspAttempt& at) {
            smp.attempts.push_back(at);
            ++attempts;
            successes += at.success();
          };
          // With --robust K a grasp that holds is run again moved 1..K px either way along its
          // closing axis (nearest first); the first of those that fails gives the label. The
          // world is restored after every grasp, and the extra runs draw nothing from rng.
          const double res = ws.resolution;
          auto runPhysics = [&](int px, int a) {
            ++physics;
            nets::GraspAttempt at{px / n, px % n, a, 0};
            const sim::Grasp g = graspAt(px, a);
            at.outcome = static_cast<uint8_t>(world.grasp(g).outcome);
            if (at.success() && robust > 0) {
              ++robust_checked;
              for (int d = 1; d <= robust && at.success(); ++d)
                for (const int sign : {-1, 1}) {
                  sim::Grasp q = g;
                  q.x += sign * d * res * std::cos(g.theta);
                  q.y += sign * d * res * std::sin(g.theta);
                  ++robust_physics;
                  const sim::GraspOutcome o = world.grasp(q).outcome;
                  if (o != sim::GraspOutcome::Success) {
                    at.outcome = static_cast<uint8_t>(o);
                    ++robust_relabelled;
                    break;
                  }
                }
            }
            record(at);
          };
          // On the target: every stride-th pixel at every angle. A colliding descent is a
          // failure without physics; of the collision-free ones, some run with physics (the
          // others stay unlabelled).
          std::vector<std::pair<int, int>> free;
          for (int px : on_px) {
            if ((px / n) % stride != 0 || (px % n) % stride != 0) continue;
            for (int a = 0; a < nets::kGraspAngles; ++a) {
              if (world.graspDescentCollision(graspAt(px, a)) < 0)
                free.emplace_back(px, a);
              else
                record({px / n, px % n, a, static_cast<uint8_t>(sim::GraspOutcome::CollisionOnDescent)});
            }
          }
          for (size_t k = 0; k < free.size() && k < static_cast<size_t>(physics_per_state); ++k) {
            std::swap(free[k], free[k + rng() % (free.size() - k)]);
            runPhysics(free[k].first, free[k].second);
          }
          // The network's own best grasps.
          if (evals && top > 0) {
            for (const auto& [px, a] : bestGrasps(smp.obs, top)) {
              ++top_run;
              if (world.graspDescentCollision(graspAt(px, a)) < 0) {
                const size_t before = smp.attempts.size();
                runPhysics(px, a);
                top_held += smp.attempts[before].success();
              } else {
                record({px / n, px % n, a, static_cast<uint8_t>(sim::GraspOutcome::CollisionOnDescent)});
              }
            }
          }
          // Around the target: whatever the fingers meet there.
          for (int k = 0; k < around && !near_px.empty(); ++k) {
            const int px = near_px[rng() % near_px.size()];
            for (int a = 0; a < nets::kGraspAngles; ++a) {
              if (world.graspDescentCollision(graspAt(px, a)) < 0)
                runPhysics(px, a);
              else
                record({px / n, px % n, a, static_cast<uint8_t>(sim::GraspOutcome::CollisionOnDescent)});
            }
          }
          samples.push_back(std::move(smp));
          world.restore(st);
        }
        nets::writeGraspShard(path, samples);
        const int d = ++done;
        std::fprintf(stderr, "\r%d/%d scenes, %lld attempts (%lld successful), %.0f s ", d, scenes,
                     attempts.load(), successes.load(), elapsed());
        if (evals) std::fprintf(stderr, "(network's best: %lld of %lld held) ", top_held.load(), top_run.load());
    };
  });
  const json manifest = {{"scenes", scenes}, {"pushes", pushes}, {"stride", stride},
                         {"physics_per_state", physics_per_state}, {"around", around},
                         {"seed", cfg.seed}, {"shard_format", "docs/data-formats.md (MOREGRSP v1)"},
                         {"skipped_existing", skipped}, {"new_attempts", attempts.load()},
                         {"new_successes", successes.load()}, {"physics_grasps", physics.load()},
                         {"top", top}, {"model", top > 0 ? eo.gpn : ""},
                         {"top_grasps", top_run.load()}, {"top_held", top_held.load()},
                         {"robust", robust}, {"robust_checked", robust_checked.load()},
                         {"robust_relabelled", robust_relabelled.load()}, {"robust_physics", robust_physics.load()},
                         {"pick", pick}, {"picked_pushes", picked_pushes.load()},
                         {"candidate_pushes", candidate_pushes.load()},
                         {"leaning", leaning}, {"leaning_states", leaning_states.load()},
                         {"leaning_retargeted", leaning_retargeted.load()},
                         {"leaning_pushes", leaning_pushes.load()},
                         {"regrasp", regrasp}, {"regrasp_states", regrasp_states.load()},
                         {"regrasp_tried", regrasp_tried.load()}, {"regrasp_pushes", regrasp_pushes.load()},
                         {"seconds", elapsed()}};
  writeText(out + "/manifest.json", manifest.dump(2) + "\n");
  std::printf("collect grasps: %d scenes (%d already there), %lld new attempts (%lld successful, "
              "%lld run with physics) in %.1f s with %d workers; shards in %s\n",
              scenes, skipped, attempts.load(), successes.load(), physics.load(), elapsed(),
              workers, out.c_str());
  if (robust > 0)
    std::printf("collect grasps: robust labels (%d px either way along the closing axis): %lld of %lld "
                "grasps that held relabelled as failures (%lld more physics grasps)\n",
                robust, robust_relabelled.load(), robust_checked.load(), robust_physics.load());
  if (pick > 1)
    std::printf("collect grasps: %lld pushes, each the best of up to %d by the network's max R (%lld "
                "simulated)\n", picked_pushes.load(), pick, candidate_pushes.load());
  if (leaning > 0)
    std::printf("collect grasps: %lld states with an object leaning on a neighbour (%lld of them with that "
                "object made the target), %lld random pushes simulated to find them (up to %d a state)\n",
                leaning_states.load(), leaning_retargeted.load(), leaning_pushes.load(), leaning);
  if (regrasp > 0)
    std::printf("collect grasps: %lld states left by a failed grasp (%lld grasps run to find them, up to %d a "
                "state), %lld random pushes where none failed that way\n",
                regrasp_states.load(), regrasp_tried.load(), regrasp, regrasp_pushes.load());
  if (top > 0)
    std::printf("collect grasps: the network's %d best per state: %lld of %lld held (%.1f%%)\n", top,
                top_held.load(), top_run.load(), top_run ? 100.0 * top_held / top_run : 0.0);
  return 0;
}

}  // namespace

int runCollect(int argc, char** argv) {
  return dispatchVerbs("collect",
                       {{"mcts", "solve generated scenes with MCTS, record PPN training data", collectMcts},
                        {"grasps", "physics grasp attempts in generated scenes (GPN training data)", collectGrasps}},
                       argc, argv);
}

}  // namespace experiments

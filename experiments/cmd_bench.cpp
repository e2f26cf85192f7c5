// `moretree bench search`: the planners' throughput and solution quality over a set of cases,
// for each method x budget x thread count: iterations/s, simulated pushes/s, evaluations/s,
// mean batch size, planning time per decision and actions per case, as a table and JSON.
// `moretree bench nets`: GPN and PPN throughput (also over several devices at once).
// `moretree bench kernels` is in cmd_bench_kernels.cpp.
// `moretree bench all`: sim, nets, search and kernels with host, GPU and build information.
#include <spdlog/spdlog.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"
#include "kernels/device_info.h"
#include "nets/torch_evaluator.h"
#include "nets/torch_info.h"
#include "sim/renderer.h"

namespace experiments {

namespace {

using nlohmann::json;

int benchSearch(int argc, char** argv) {
  cxxopts::Options opts("moretree bench search",
                        "Throughput and quality of the planners over a folder of cases");
  opts.add_options()("method", "methods, comma-separated (mcts, more, ppn)",
                     cxxopts::value<std::string>()->default_value("mcts,more"))
      ("budget", "budgets, comma-separated", cxxopts::value<std::string>()->default_value("10,50"))
      ("threads", "thread counts, comma-separated", cxxopts::value<std::string>()->default_value("1,2"))
      ("pending", "leaves pending per thread (default: search.pending)", cxxopts::value<int>())
      ("cases", "folder of case files", cxxopts::value<std::string>()->default_value("data/cases"))
      ("trials", "episodes per case, seeds seed .. seed + trials - 1", cxxopts::value<int>()->default_value("1"))
      ("limit", "use at most this many cases (0: all)", cxxopts::value<int>()->default_value("0"))
      ("out", "JSON results", cxxopts::value<std::string>()->default_value("runs/bench_search.json"));
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config base = resolveConfig(args);
  if (args.count("pending")) base.search.pending = args["pending"].as<int>();
  if (base.search.pending < 1 || base.search.pending > 64)
    throw std::invalid_argument("--pending: expected 1..64");
  const std::vector<std::string> methods = splitList(args["method"].as<std::string>());
  for (const std::string& m : methods) engine::parseMethod(m);
  const std::vector<int> budgets = parseIntList(args["budget"].as<std::string>(), "--budget");
  const std::vector<int> threads = parseIntList(args["threads"].as<std::string>(), "--threads");
  std::vector<std::string> files = sim::listCaseFiles(args["cases"].as<std::string>());
  const int limit = args["limit"].as<int>();
  if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);
  if (files.empty()) throw std::invalid_argument("--cases: no case files in " + args["cases"].as<std::string>());
  std::vector<std::shared_ptr<const sim::Scene>> scenes;
  for (const std::string& f : files) scenes.push_back(caseOrGenerated(f, base));
  const EvalOptions eo = evalOptions(args);
  const int trials = args["trials"].as<int>();
  if (trials < 1 || trials > 1000) throw std::invalid_argument("--trials: expected 1..1000");

  json rows = json::array();
  std::printf("%-5s %6s %7s %5s %9s %10s %10s %11s %11s %10s %8s %8s %8s\n", "method", "budget",
              "threads", "cases", "decisions", "plan s/case", "plan s/dec", "iter/s", "sim push/s", "evals/s",
              "batch", "actions", "success");
  for (const std::string& method : methods)
    for (int budget : budgets)
      for (int t : threads) {
        Config cfg = base;
        cfg.search.method = method;
        cfg.search.budget = budget;
        cfg.search.threads = t;
        if (t < 1 || t > 256) throw std::invalid_argument("--threads: expected 1..256");
        EvalStack evals(cfg, eo);
        Solver solver(cfg, evals);
        double plan_s = 0;
        long long decisions = 0, iterations = 0, simulated = 0, evals_n = 0;
        int actions = 0, successes = 0, early_stops = 0, abandoned = 0, leaves_ahead = 0, chains_unused = 0,
            sampled_ahead = 0, pondered = 0, pondered_grasps = 0;
        long long drawn = 0, grasp_states = 0;  // grasp states sent, and of them drawn by the evaluator
        double search_s = 0;     // thread-seconds of the searches
        engine::SearchStats tt;  // and where they went
        json per_case = json::array();
        for (const auto& scene : scenes)
          for (int trial = 0; trial < trials; ++trial) {
            const engine::EpisodeResult ep = solver.solve(scene, cfg.seed + trial);
            plan_s += ep.planning_seconds;
            decisions += static_cast<long long>(ep.steps.size());
            iterations += ep.iterations;
            simulated += ep.simulated;
            evals_n += ep.grasp_evals + ep.push_evals;
            actions += ep.actions;
            successes += ep.success;
            for (const engine::StepRecord& r : ep.steps) {
              const engine::SearchStats& ss = r.plan.stats.search;
              search_s += ss.seconds * t;
              tt.addTimes(ss);
              early_stops += ss.early_stop;
              abandoned += ss.abandoned;
              leaves_ahead += ss.leaves_ahead;
              chains_unused += ss.chains_unused;
              sampled_ahead += ss.sampled_ahead;
              pondered += ss.pondered;
              pondered_grasps += ss.pondered_grasps;
              drawn += ss.device_renders;
              grasp_states += ss.grasp_evals;
            }
            spdlog::debug("{} {} x{}: {} trial {}: {} actions, {}, {:.3f} s planning", method, budget, t,
                          scene->name, trial, ep.actions, ep.success ? "retrieved" : "not retrieved",
                          ep.planning_seconds);
            json c = episodeSummaryJson(ep);
            c["case"] = scene->name;
            c["trial"] = trial;
            per_case.push_back(c);
          }
        const double batch = evals.server() ? evals.server()->stats().meanBatch() : 1.0;
        // Where the tree threads' time went (the rest: the root's set-up, the threads' start,
        // the untimed steps between).
        const json split = {{"thread_seconds", search_s}, {"sim_s", tt.sim_s}, {"render_s", tt.render_s},
                            {"sample_s", tt.sample_s}, {"submit_s", tt.submit_s}, {"wait_s", tt.wait_s}, {"tree_s", tt.tree_s}, {"stall_s", tt.stall_s}, {"done_s", tt.done_s},
                            {"ponder_s", tt.ponder_s}, {"grasp_states", grasp_states}, {"drawn_by_evaluator", drawn}};
        if (search_s > 0)
          spdlog::info("{} {} x{}: tree threads {:.1f} s: physics {:.0f}%, render {:.0f}%, push sampling {:.0f}%, "
                       "submitting evaluations {:.0f}%, waiting on evaluations {:.0f}%, "
                       "tree lock {:.0f}%, stalled {:.0f}%, done {:.0f}%, pondering {:.0f}%, the rest {:.0f}%",
                       method, budget, t, search_s, 100 * tt.sim_s / search_s, 100 * tt.render_s / search_s,
                       100 * tt.sample_s / search_s, 100 * tt.submit_s / search_s, 100 * tt.wait_s / search_s,
                       100 * tt.tree_s / search_s, 100 * tt.stall_s / search_s, 100 * tt.done_s / search_s,
                       100 * tt.ponder_s / search_s,
                       100 * (search_s - tt.sim_s - tt.render_s - tt.sample_s - tt.submit_s - tt.wait_s - tt.tree_s -
                              tt.stall_s - tt.done_s - tt.ponder_s) / search_s);
        json phases = json::object();
        for (nets::TorchEvaluator* te : evals.replicas())
          for (const auto& [name, sec] : te->graspProfile())
            phases[name] = phases.value(name, 0.0) + sec;
        if (!phases.empty() && phases.value("states", 0.0) > 0) {
          std::string line;
          for (const auto& [name, sec] : phases.items())
            if (name != "states" && name != "windowed") line += " " + name + " " + std::to_string(1e3 * sec.get<double>() / phases["states"].get<double>()).substr(0, 6);
          spdlog::info("{} {} x{}: grasp call ms per state:{}; windowed {:.0f}% of states", method, budget, t, line,
                       100 * phases.value("windowed", 0.0) / phases["states"].get<double>());
        }
        spdlog::info("{} {} x{}: {} of {} searches stopped early, {} iterations in flight dropped", method,
                     budget, t, early_stops, decisions, abandoned);
        if (pondered > 0)
          spdlog::info("{} {} x{}: {} pushes from the likely next roots simulated by idle threads, {} of their states "
                       "sent to the GPN (search.ponder)", method, budget, t, pondered, pondered_grasps);
        if (leaves_ahead > 0)
          spdlog::info("{} {} x{}: {} leaves' rollouts simulated before their grasp value, {} of them for nothing "
                       "(the leaf was terminal)", method, budget, t, leaves_ahead, chains_unused);
        if (drawn > 0)
          spdlog::info("{} {} x{}: {} of {} grasp states drawn by the evaluator (nets.render_states)", method, budget,
                       t, drawn, grasp_states);
        if (evals.server()) {
          const nets::ServerStats ss = evals.server()->stats();
          spdlog::debug("server: {} batches, mean {:.2f}, largest {}, forward {:.2f} s, queue wait {:.2f} s",
                        ss.batches, ss.meanBatch(), ss.max_batch_seen, ss.forward_s, ss.queue_wait_s);
        }
        // The published evaluation's metrics: actions of all trials per successful retrieval;
        // completion = trials that retrieved the target.
        const double apc = successes ? static_cast<double>(actions) / successes : 0.0;
        const double episodes = static_cast<double>(scenes.size()) * trials;
        json row = {{"method", method},
                    {"budget", budget},
                    {"threads", t},
                    {"pending", cfg.search.pending},
                    {"evaluator", evals.describe()},
                    {"cases", scenes.size()},
                    {"trials", trials},
                    {"decisions", decisions},
                    {"planning_seconds", plan_s},
                    {"planning_seconds_per_decision", decisions ? plan_s / decisions : 0.0},
                    {"planning_seconds_per_case", plan_s / episodes},
                    {"iterations_per_s", plan_s > 0 ? iterations / plan_s : 0.0},
                    {"simulated_pushes_per_s", plan_s > 0 ? simulated / plan_s : 0.0},
                    {"evaluations_per_s", plan_s > 0 ? evals_n / plan_s : 0.0},
                    {"mean_batch", batch},
                    {"actions_per_case", apc},
                    {"completion", successes / episodes},
                    {"thread_time", split},
                    {"early_stops", early_stops},
                    {"abandoned_iterations", abandoned},
                    {"leaves_ahead", leaves_ahead},
                    {"leaf_chains_unused", chains_unused},
                    {"sampled_ahead", sampled_ahead}, {"pondered", pondered}, {"pondered_grasps", pondered_grasps},
                    {"per_case", per_case}};
        if (cfg.nets.profile) row["gpn_phases_s"] = phases;
        if (evals.server()) {
          const nets::ServerStats ss = evals.server()->stats();
          row["server"] = {{"batches", ss.batches}, {"mean_batch", ss.meanBatch()},
                           {"largest_batch", ss.max_batch_seen}, {"forward_s", ss.forward_s},
                           {"mean_wait_ms", ss.meanWaitMs()}};
        }
        rows.push_back(row);
        std::printf("%-5s %6d %7d %5zu %9lld %10.3f %10.3f %11.1f %11.1f %10.1f %8.2f %8.2f %7.1f%%\n",
                    method.c_str(), budget, t, scenes.size(), decisions, plan_s / episodes,
                    decisions ? plan_s / decisions : 0.0, plan_s > 0 ? iterations / plan_s : 0.0,
                    plan_s > 0 ? simulated / plan_s : 0.0, plan_s > 0 ? evals_n / plan_s : 0.0,
                    batch, apc, 100.0 * successes / episodes);
        std::fflush(stdout);
      }
  const std::string out = args["out"].as<std::string>();
  json doc = {{"benchmark", "search"}, {"rows", rows}};
  writeText(out, doc.dump(2) + "\n");
  std::printf("results in %s\n", out.c_str());
  return 0;
}

int benchNets(int argc, char** argv) {
  cxxopts::Options opts("moretree bench nets",
                        "GPN states/s (16 rotations each) and PPN pushes/s through the evaluator, "
                        "and the networks' forward passes alone");
  opts.add_options()("device", "cpu | cuda", cxxopts::value<std::string>()->default_value("cpu"))
      ("batch", "states (GPN) / pushes (PPN) per call, comma-separated", cxxopts::value<std::string>()->default_value("1,4,16"))
      ("precision", "comma-separated: fp32, fp16, bf16", cxxopts::value<std::string>()->default_value("fp32"))
      ("width", "network width (1.0: the paper's)", cxxopts::value<double>()->default_value("1.0"))
      ("iterations", "timed calls per point", cxxopts::value<int>()->default_value("5"))
      ("profile", "also time each phase of a grasp call (upload, rotate, forward, gating, reduce)")
      ("devices", "also GPN states/s over several devices at once (one replica and caller thread each): "
       "e.g. cuda:0,cuda:1, all, or cpu,cpu (two logical devices)", cxxopts::value<std::vector<std::string>>())
      ("out", "JSON results", cxxopts::value<std::string>()->default_value("runs/bench_nets.json"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config cfg = resolveConfig(args);
  const std::vector<int> batches = parseIntList(args["batch"].as<std::string>(), "--batch");
  const std::vector<std::string> precisions = splitList(args["precision"].as<std::string>());
  const int iters = args["iterations"].as<int>();
  if (iters < 1 || iters > 100000) throw std::invalid_argument("--iterations: expected 1..100000");
  const double width = args["width"].as<double>();
  // Observations of a generated case; pushes from the method's sampler.
  sim::World world(cfg.sim);
  const sim::State st = world.load(caseOrGenerated("", cfg));
  const auto obs = std::make_shared<const sim::Observation>(sim::Renderer(cfg.sim.workspace).render(st));
  const auto gpn = std::make_shared<nets::Network>(nets::gpnSpec(width), cfg.seed);
  const auto ppn = std::make_shared<nets::Network>(nets::ppnSpec(width), cfg.seed + 1);
  json rows = json::array();
  std::printf("%-9s %6s %14s %14s %14s %14s\n", "precision", "batch", "GPN states/s",
              "GPN fwd img/s", "PPN pushes/s", "PPN fwd img/s");
  for (const std::string& prec : precisions) {
    nets::TorchEvalConfig tc = torchEvalConfig(cfg);
    tc.device = args["device"].as<std::string>();
    tc.precision = prec;
    tc.profile = args.count("profile") > 0;
    nets::TorchEvaluator ev(gpn, ppn, tc);
    // Every pass size tuned (and with nets.cuda_graphs captured) before anything is timed.
    if (tc.device != "cpu") ev.warmup(*std::max_element(batches.begin(), batches.end()));
    for (int b : batches) {
      if (b < 1 || b > 100000) throw std::invalid_argument("--batch: expected 1..100000");
      std::vector<nets::GraspQuery> gq(b, nets::GraspQuery{obs, false});
      std::vector<nets::PushPoint> pts;
      for (int i = 0; i < b; ++i) pts.push_back({60 + i % 100, 50 + (7 * i) % 120, 0.1 * i});
      const std::vector<nets::PushQuery> pq = {{obs, pts}};
      ev.evaluateGrasps(gq);  // warm-up (and cudnn's algorithm search)
      ev.evaluatePushes(pq);
      auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < iters; ++i) ev.evaluateGrasps(gq);
      const double g_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / iters;
      json phases = json::object();
      if (tc.profile) {
        // A second timed round, each phase synchronised: where a call's time goes.
        ev.resetProfile();
        for (int i = 0; i < iters; ++i) ev.evaluateGrasps(gq);
        std::string line;
        for (const auto& [name, sec] : ev.graspProfile())
          if (name != "states" && name != "windowed") {
            phases[name + "_ms_per_call"] = 1e3 * sec / iters;
            line += " " + name + " " + std::to_string(1e3 * sec / iters).substr(0, 6) + " ms";
          }
        std::printf("  gpn batch %d per call:%s\n", b, line.c_str());
      }
      t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < iters; ++i) ev.evaluatePushes(pq);
      const double p_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / iters;
      const double g_fwd = ev.timeForward("gpn", 16 * b, iters);
      const double p_fwd = ev.timeForward("ppn", b, iters);
      json row = {{"precision", prec}, {"batch", b}, {"device", tc.device}, {"width", width},
                  {"gpn_states_per_s", b / g_s}, {"gpn_forward_images_per_s", 16 * b / g_fwd},
                  {"ppn_pushes_per_s", b / p_s}, {"ppn_forward_images_per_s", b / p_fwd},
                  {"max_images", tc.max_images}, {"channels_last", tc.channels_last}};
      if (tc.profile) row["gpn_phases"] = phases;
      rows.push_back(row);
      std::printf("%-9s %6d %14.1f %14.1f %14.1f %14.1f\n", prec.c_str(), b, b / g_s,
                  16 * b / g_fwd, b / p_s, b / p_fwd);
      std::fflush(stdout);
    }
  }
  // Several devices at once: each with its own replica and caller thread, the same batches.
  json multi = json::array();
  if (args.count("devices")) {
    EvalOptions eo;
    eo.devices = args["devices"].as<std::vector<std::string>>();
    const std::vector<std::string> devices = resolveDevices(eo);
    std::printf("%-9s %6s %8s %14s %14s\n", "precision", "batch", "devices", "GPN states/s", "per device");
    for (const std::string& prec : precisions) {
      std::vector<std::unique_ptr<nets::TorchEvaluator>> evs;
      for (const std::string& d : devices) {
        nets::TorchEvalConfig tc = torchEvalConfig(cfg);
        tc.device = d;
        tc.precision = prec;
        evs.push_back(std::make_unique<nets::TorchEvaluator>(
            std::make_shared<nets::Network>(nets::gpnSpec(width), cfg.seed), nullptr, tc));
        if (d != "cpu") evs.back()->warmup(*std::max_element(batches.begin(), batches.end()));
      }
      for (int b : batches) {
        const std::vector<nets::GraspQuery> gq(b, nets::GraspQuery{obs, false});
        for (auto& e : evs) e->evaluateGrasps(gq);  // warm-up
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<std::thread> callers;
        for (auto& e : evs)
          callers.emplace_back([&, ev = e.get()] {
            for (int i = 0; i < iters; ++i) ev->evaluateGrasps(gq);
          });
        for (std::thread& t : callers) t.join();
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = static_cast<double>(devices.size()) * b * iters / wall;
        std::printf("%-9s %6d %8zu %14.1f %14.1f\n", prec.c_str(), b, devices.size(), rate, rate / devices.size());
        multi.push_back({{"precision", prec}, {"batch", b}, {"devices", devices}, {"gpn_states_per_s", rate},
                         {"gpn_states_per_s_per_device", rate / devices.size()}});
      }
    }
  }
  const std::string out = args["out"].as<std::string>();
  writeText(out, json({{"benchmark", "nets"}, {"rows", rows}, {"multi_device", multi}}).dump(2) + "\n");
  std::printf("results in %s\n", out.c_str());
  return 0;
}

std::string readFirstLine(const std::string& path, const std::string& prefix) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(prefix, 0) == 0) {
      const size_t c = line.find(':');
      return c == std::string::npos ? line : line.substr(line.find_first_not_of(" \t", c + 1));
    }
  return "";
}

/// The sim, nets and search benchmarks in one folder, with the host, CPU, GPU and build in one
/// JSON and a Markdown summary: the throughput profile of a machine.
int benchAll(int argc, char** argv) {
  cxxopts::Options opts("moretree bench all",
                        "The sim, nets, search and kernels benchmarks, with host, CPU, GPU and build "
                        "information, into one JSON (all.json) and a Markdown summary (summary.md)");
  opts.add_options()("out", "output folder", cxxopts::value<std::string>()->default_value("runs/bench_all"))
      ("device", "cpu | cuda (networks)", cxxopts::value<std::string>()->default_value("cpu"))
      ("cases", "case folder for the sim and search benchmarks", cxxopts::value<std::string>()->default_value("data/cases"))
      ("gpn", "the search benchmark's grasp evaluator: oracle or a GPN checkpoint", cxxopts::value<std::string>()->default_value("oracle"))
      ("quick", "small settings (minutes on 2 CPU cores): a few cases, width 0.25 networks, budget 10");
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string out = args["out"].as<std::string>();
  makeOutputDir(out);
  const bool quick = args.count("quick") > 0;
  const std::string device = args["device"].as<std::string>(), cases = args["cases"].as<std::string>();
  const bool cuda = device != "cpu";
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  // The common flags (--config, --set, --seed) go to every benchmark.
  std::vector<std::string> common;
  if (args.count("config")) common.insert(common.end(), {"--config", args["config"].as<std::string>()});
  if (args.count("set"))
    for (const std::string& s : args["set"].as<std::vector<std::string>>()) common.insert(common.end(), {"--set", s});
  if (args.count("seed")) common.insert(common.end(), {"--seed", std::to_string(args["seed"].as<uint64_t>())});
  // Each part runs as its own process (this binary again), so that one that fails or aborts
  // (a CUDA error, say) costs only its own file: the others still run and are summarised, and
  // the failure is named in all.json, summary.md and the exit status.
  // part -> {"failed": why, "last_lines": the end of its output, "log": its output's file}
  std::map<std::string, json> failed;
  auto call = [&](const std::string& part, std::vector<std::string> a) {
    a.insert(a.end(), common.begin(), common.end());
    std::vector<char*> v;
    std::string self = "moretree";
    v.push_back(self.data());
    for (std::string& x : a) v.push_back(x.data());
    v.push_back(nullptr);
    std::printf("== moretree");
    for (size_t i = 1; i + 1 < v.size(); ++i) std::printf(" %s", v[i]);
    std::printf("\n");
    std::fflush(stdout);
    std::fflush(stderr);
    // The part's stdout and stderr come through a pipe: shown here as they come and kept in
    // OUT/<part>.log, so that a failed part's own message survives a console that keeps only
    // the end (its last lines also go into all.json and summary.md).
    const std::string log_path = out + "/" + part + ".log";
    std::ofstream log(log_path);
    int fds[2];
    if (pipe(fds) != 0) {
      failed[part] = {{"failed", std::string("could not start: pipe: ") + std::strerror(errno)},
                      {"last_lines", json::array()}, {"log", log_path}};
    } else {
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addclose(&fa, fds[0]);
      posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
      posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
      posix_spawn_file_actions_addclose(&fa, fds[1]);
      pid_t pid = -1;
      const int err = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, v.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      close(fds[1]);
      std::string tail;  // the part's output, its last few KB
      char buf[4096];
      for (;;) {
        const ssize_t got = read(fds[0], buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) break;
        std::fwrite(buf, 1, static_cast<size_t>(got), stdout);
        std::fflush(stdout);
        log.write(buf, got);
        tail.append(buf, static_cast<size_t>(got));
        if (tail.size() > 16384) tail.erase(0, tail.size() - 8192);
      }
      close(fds[0]);
      log.flush();
      if (err != 0) {
        failed[part]["failed"] = std::string("could not start: ") + std::strerror(err);
      } else {
        int status = 0;
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        if (WIFSIGNALED(status))
          failed[part]["failed"] = "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
        else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
          failed[part]["failed"] = "exit status " + std::to_string(WEXITSTATUS(status));
      }
      if (failed.count(part)) {
        // Its last three lines that are not empty, oldest first.
        std::vector<std::string> lines;
        std::istringstream in(tail);
        for (std::string line; std::getline(in, line);)
          if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
        if (lines.size() > 3) lines.erase(lines.begin(), lines.end() - 3);
        failed[part]["last_lines"] = lines;
        failed[part]["log"] = log_path;
      }
    }
    if (failed.count(part))
      std::fprintf(stderr, "bench all: %s failed (%s); going on\n", part.c_str(), failed[part]["failed"].get<std::string>().c_str());
  };
  const std::string threads = "1," + std::to_string(hw);
  call("sim", {"sim", "bench", "--cases", cases, "--threads", threads, "--pushes", quick ? "4" : "40",
               "--renders", quick ? "20" : "400", "--out", out + "/sim.json"});
  call("nets", {"bench", "nets", "--device", device, "--batch", quick ? "1,4" : cuda ? "1,4,16,64,256" : "1,4,16",
                "--precision", cuda ? "fp32,fp16,bf16" : "fp32", "--width", quick ? "0.25" : "1.0",
                "--iterations", quick ? "2" : "5", "--out", out + "/nets.json"});
  std::vector<std::string> search = {"bench", "search", "--cases", cases, "--method", "mcts,more", "--budget",
                                     quick ? "10" : "10,50", "--threads", threads, "--limit", quick ? "2" : "0",
                                     "--gpn", args["gpn"].as<std::string>(), "--out", out + "/search.json"};
  if (args["gpn"].as<std::string>() != "oracle") search.insert(search.end(), {"--device", device, "--precision", cuda ? "fp16" : "fp32"});
  call("search", search);
  // The image kernels: on CUDA the kernels against the composed torch ops; on the CPU the
  // references (loops, small batches) against the composed ops.
  call("kernels", {"bench", "kernels", "--device", device, "--batch", quick ? "1,4" : cuda ? "1,16,64,256" : "1,16",
                   "--iterations", quick ? "1" : "5", "--cpu-max-batch", quick ? "4" : "16", "--states",
                   quick ? "2" : "8", "--out", out + "/kernels.json"});

  // A part's file, or {"failed": why} for a part that failed (an old file of the same name is
  // not taken for this run's).
  auto load = [&](const std::string& part) {
    if (failed.count(part)) return failed[part];
    const std::string f = out + "/" + part + ".json";
    std::ifstream in(f);
    if (!in) return json{{"failed", "no " + f}};
    try {
      return json::parse(in);
    } catch (const json::exception& e) {
      return json{{"failed", f + ": " + e.what()}};
    }
  };
  std::vector<std::string> gpus = kernels::cudaDevices();
  json doc;
  doc["host"] = {{"name", hostName()},
                 {"cpu", readFirstLine("/proc/cpuinfo", "model name")},
                 {"hardware_threads", hw},
                 {"memory", readFirstLine("/proc/meminfo", "MemTotal")}};
  doc["gpu"] = {{"torch_cuda_devices", nets::torchCudaDevices()}, {"devices", gpus}};
  doc["build"] = {{"version", MORE_VERSION}, {"commit", MORE_GIT_COMMIT}, {"libtorch", nets::torchVersion()},
                  {"cuda_kernels_compiled", kernels::cudaCompiled()}, {"compiler", __VERSION__},
                  {"command", commandLine("bench all", argc, argv)}};
  for (const char* part : {"sim", "nets", "search", "kernels"}) doc[part] = load(part);
  writeText(out + "/all.json", doc.dump(2) + "\n");

  std::ostringstream md;
  md << "# moretree throughput profile\n\n"
     << "- host: " << doc["host"]["name"].get<std::string>() << ", " << doc["host"]["cpu"].get<std::string>() << ", "
     << hw << " hardware threads, " << doc["host"]["memory"].get<std::string>() << "\n"
     << "- GPUs: " << (gpus.empty() ? std::string("none") : "") ;
  for (size_t i = 0; i < gpus.size(); ++i) md << (i ? "; " : "") << gpus[i];
  md << "\n- build: moretree " << MORE_VERSION << " (commit " << MORE_GIT_COMMIT << "), LibTorch "
     << nets::torchVersion() << ", CUDA kernels " << (kernels::cudaCompiled() ? "compiled" : "not compiled") << "\n\n";
  // A failed part's section says so instead of its table.
  auto failedPart = [&](const char* part) {
    if (!doc[part].contains("failed")) return false;
    md << "**Failed**: " << doc[part]["failed"].get<std::string>() << " (its output: " << part << ".log)\n";
    for (const json& line : doc[part].value("last_lines", json::array())) md << "\n    " << line.get<std::string>() << "\n";
    return true;
  };
  md << "## Simulator\n\n";
  if (!failedPart("sim")) md << "| threads | pushes/s | renders/s |\n| ---: | ---: | ---: |\n";
  if (doc["sim"].contains("results"))
    for (const json& r : doc["sim"]["results"])
      md << "| " << r.value("threads", 0) << " | " << r.value("pushes_per_s", 0.0) << " | " << r.value("renders_per_s", 0.0) << " |\n";
  md << "\n## Networks (" << device << ")\n\n";
  if (!failedPart("nets")) md << "| precision | batch | GPN states/s | PPN pushes/s |\n| --- | ---: | ---: | ---: |\n";
  for (const json& r : doc["nets"].value("rows", json::array()))
    md << "| " << r["precision"].get<std::string>() << " | " << r["batch"].get<int>() << " | "
       << r["gpn_states_per_s"].get<double>() << " | " << r["ppn_pushes_per_s"].get<double>() << " |\n";
  md << "\n## Search\n\n";
  if (!failedPart("search"))
    md << "| method | budget | threads | plan s/decision | iterations/s | mean batch | actions |\n"
          "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const json& r : doc["search"].value("rows", json::array()))
    md << "| " << r.value("method", std::string()) << " | " << r.value("budget", 0) << " | " << r.value("threads", 0)
       << " | " << r.value("planning_seconds_per_decision", 0.0) << " | " << r.value("iterations_per_s", 0.0) << " | "
       << r.value("mean_batch", 0.0) << " | " << r.value("actions_per_case", 0.0) << " |\n";
  md << "\n## Image kernels (" << doc["kernels"].value("device", std::string()) << ", CUDA kernels "
     << (doc["kernels"].value("cuda_kernels", false) ? "on" : "off") << ")\n\n";
  if (!failedPart("kernels"))
    md << "| kernel | batch | kernel ms | CPU reference ms | composed torch ms | speed-up | states/s |\n"
          "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  auto cell = [](const json& v) {
    if (v.is_null()) return std::string("-");
    std::ostringstream s;
    s.precision(4);
    s << v.get<double>();
    return s.str();
  };
  for (const json& r : doc["kernels"].value("rows", json::array()))
    md << "| " << r["kernel"].get<std::string>() << " | " << r["batch"].get<int>() << " | " << cell(r["kernel_ms"])
       << " | " << cell(r["reference_ms"]) << " | " << cell(r["composed_ms"]) << " | " << cell(r["speedup_vs_composed"])
       << " | " << cell(r["states_per_s"]) << " |\n";
  writeText(out + "/summary.md", md.str());
  std::printf("bench all: %s/all.json and %s/summary.md\n", out.c_str(), out.c_str());
  if (failed.empty()) return 0;
  std::string names;
  for (const auto& entry : failed) names += (names.empty() ? "" : ", ") + entry.first;
  std::fprintf(stderr, "bench all: failed: %s (the other parts are in %s)\n", names.c_str(), out.c_str());
  return 1;
}

}  // namespace

int runBench(int argc, char** argv) {
  return dispatchVerbs("bench",
                       {{"search", "planners: throughput and quality over cases", benchSearch},
                        {"nets", "GPN and PPN throughput over batch sizes and precisions", benchNets},
                        {"kernels", "the image kernels against their CPU references and the composed torch ops",
                         benchKernels},
                        {"all", "sim, nets, search and kernels with host, GPU and build information", benchAll}},
                       argc, argv);
}

}  // namespace experiments

// `moretree eval`: the grid of cases x methods x budgets x trials into a study database,
// resumable (finished episodes are skipped), with a progress bar and the summary table at the
// end; and `moretree tables`: the paper-style tables of a study. `moretree eval gpn` is the
// GPN check of cmd_train.cpp.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/solver.h"
#include "experiments/study.h"
#include "experiments/tables.h"

#ifndef MORE_GIT_COMMIT
#define MORE_GIT_COMMIT "unknown"
#endif

namespace experiments {

namespace {

/// done/total, the ETA and the current item on stderr: one line redrawn on a terminal, plain
/// lines when piped.
class Progress {
 public:
  Progress(int total, int done) : total_(total), done_(done), skipped_(done), tty_(isatty(fileno(stderr)) != 0) {}
  void show(const std::string& item) {
    const double el = std::chrono::duration<double>(Clock::now() - t0_).count();
    const int ran = done_ - skipped_;
    std::string eta = "?";
    if (ran > 0) eta = duration(el / ran * (total_ - done_));
    char line[256];
    const int width = 30;
    const int fill = total_ ? width * done_ / total_ : width;
    if (tty_) {
      std::snprintf(line, sizeof line, "\r[%s%s] %d/%d  ETA %s  %s\033[K", std::string(fill, '#').c_str(),
                    std::string(width - fill, '.').c_str(), done_, total_, eta.c_str(), item.c_str());
    } else {
      std::snprintf(line, sizeof line, "eval: %d/%d done, ETA %s, next %s\n", done_, total_, eta.c_str(), item.c_str());
    }
    std::fputs(line, stderr);
    std::fflush(stderr);
  }
  void step() { ++done_; }
  void finish() {
    if (tty_) std::fputs("\n", stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static std::string duration(double s) {
    char b[32];
    if (s >= 3600) std::snprintf(b, sizeof b, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
    else if (s >= 60) std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(s) % 60);
    else std::snprintf(b, sizeof b, "%.0fs", s);
    return b;
  }
  int total_, done_, skipped_;
  bool tty_;
  Clock::time_point t0_ = Clock::now();
};

std::string hostName() {
  char b[256] = {0};
  if (gethostname(b, sizeof b - 1) != 0) return "unknown";
  return b;
}

int evalGrid(int argc, char** argv) {
  cxxopts::Options opts("moretree eval",
                        "Run the grid cases x methods x budgets x trials into a study database "
                        "(resumable: finished episodes are skipped), then print its table. "
                        "`moretree eval gpn --help`: the GPN check");
  opts.add_options()("cases", "case folders, comma-separated", cxxopts::value<std::string>()->default_value("data/cases"))
      ("methods", "mcts, more, ppn, comma-separated", cxxopts::value<std::string>()->default_value("mcts,more,ppn"))
      ("budgets", "budgets, comma-separated (the PPN policy has none)", cxxopts::value<std::string>()->default_value("10,20,50"))
      ("trials", "episodes per case, seeds seed .. seed + trials - 1", cxxopts::value<int>()->default_value("5"))
      ("threads", "tree threads", cxxopts::value<int>()->default_value("1"))
      ("limit", "use at most this many cases per folder (0: all)", cxxopts::value<int>()->default_value("0"))
      ("data-label", "the PPN checkpoint's data-size label (default: its file name; '-' with the constant prior)",
       cxxopts::value<std::string>()->default_value(""))
      ("db", "the study database (SQLite)", cxxopts::value<std::string>()->default_value("runs/study.db"));
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  Config base = resolveConfig(args);
  const std::vector<std::string> methods = splitList(args["methods"].as<std::string>());
  for (const std::string& m : methods) engine::parseMethod(m);
  const std::vector<int> budgets = parseIntList(args["budgets"].as<std::string>(), "budgets");
  for (int b : budgets)
    if (b < 1 || b > 100000) throw std::invalid_argument("--budgets: expected 1..100000, got " + std::to_string(b));
  const int trials = args["trials"].as<int>(), threads = args["threads"].as<int>();
  if (trials < 1 || trials > 1000) throw std::invalid_argument("--trials: expected 1..1000");
  if (threads < 1 || threads > 256) throw std::invalid_argument("--threads: expected 1..256");
  const EvalOptions eo = evalOptions(args);
  std::string data = args["data-label"].as<std::string>();
  if (data.empty()) data = eo.ppn == "constant" ? "" : std::filesystem::path(eo.ppn).stem().string();
  if (data == "-") data = "";

  struct Case {
    std::string name;
    std::shared_ptr<const sim::Scene> scene;
  };
  std::vector<Case> cases;
  for (const std::string& folder : splitList(args["cases"].as<std::string>())) {
    std::vector<std::string> files = sim::listCaseFiles(folder);
    if (files.empty()) throw std::invalid_argument("--cases: no case files in " + folder);
    const int limit = args["limit"].as<int>();
    if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);
    // Named by folder and file (hard/test04.txt): the tables know the published sets by it.
    std::string dir = folder;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    const std::string set = std::filesystem::path(dir).filename().string();
    for (const std::string& f : files)
      cases.push_back({set + "/" + std::filesystem::path(f).filename().string(), caseOrGenerated(f, base)});
  }

  // The grid, in the order it runs.
  struct Item {
    EpisodeKey key;
    const Case* c;
  };
  std::vector<Item> grid;
  for (const std::string& m : methods)
    for (int b : (m == "ppn" ? std::vector<int>{0} : budgets))
      for (const Case& c : cases)
        for (int t = 0; t < trials; ++t) grid.push_back({{c.name, m, b, data, threads, t}, &c});

  const std::string db_path = args["db"].as<std::string>();
  StudyDb db(db_path);
  const std::set<EpisodeKey> done = db.finished();
  int already = 0;
  for (const Item& it : grid) already += done.count(it.key) ? 1 : 0;
  spdlog::info("eval: {} episodes in the grid, {} already in {}", grid.size(), already, db_path);
  RunInfo info;
  info.config_json = configToJson(base);
  info.git_commit = MORE_GIT_COMMIT;
  info.host = hostName();
  for (const std::string& d : resolveDevices(eo)) info.device += (info.device.empty() ? "" : ",") + d;
  info.threads = threads;
  info.seed = base.seed;
  info.command = commandLine("eval", argc, argv);
  const int64_t run = already < static_cast<int>(grid.size()) ? db.beginRun(info) : 0;

  Progress progress(static_cast<int>(grid.size()), already);
  std::unique_ptr<EvalStack> evals;
  std::unique_ptr<Solver> solver;
  std::string current;  // the method-budget of the solver
  for (const Item& it : grid) {
    if (done.count(it.key)) continue;
    const std::string conf = it.key.method + "-" + std::to_string(it.key.budget);
    progress.show(it.key.case_name + " " + conf + " trial " + std::to_string(it.key.trial));
    if (conf != current) {
      solver.reset();
      evals.reset();
      Config cfg = base;
      cfg.search.method = it.key.method;
      if (it.key.budget > 0) cfg.search.budget = it.key.budget;
      cfg.search.threads = threads;
      evals = std::make_unique<EvalStack>(cfg, eo);
      solver = std::make_unique<Solver>(cfg, *evals);
      current = conf;
    }
    EpisodeRow row;
    row.key = it.key;
    row.run_id = run;
    row.seed = base.seed + static_cast<uint64_t>(it.key.trial);
    nets::ServerStats last = evals->server() ? evals->server()->stats() : nets::ServerStats{};
    uint64_t states_all = 0, batches_all = 0;
    const engine::EpisodeResult ep = solver->solve(it.c->scene, row.seed,
        [&](const engine::StepRecord& r, const robot::Observed&, const engine::Planner&) {
          StepRow s;
          s.step = r.step;
          s.action = r.plan.stuck ? "none" : r.plan.action.kind == robot::Action::Kind::Push ? "push" : "grasp";
          s.planning_s = r.plan_seconds;
          s.iterations = r.plan.stats.search.iterations;
          s.evaluations = r.plan.stats.grasp_evals + r.plan.stats.push_evals;
          s.mean_batch = 1.0;
          if (evals->server()) {
            const nets::ServerStats now = evals->server()->stats();
            const uint64_t states = now.grasp_states + now.push_states - last.grasp_states - last.push_states;
            const uint64_t batches = now.batches - last.batches;
            s.mean_batch = batches ? static_cast<double>(states) / batches : 0.0;
            states_all += states, batches_all += batches;
            last = now;
          }
          row.steps.push_back(s);
        });
    row.actions = ep.actions;
    row.pushes = ep.pushes;
    row.grasps = ep.grasps;
    row.success = ep.success;
    row.end = ep.end;
    row.planning_s = ep.planning_seconds;
    row.execution_s = ep.execution_seconds;
    row.iterations = ep.iterations;
    row.simulated = ep.simulated;
    row.grasp_evals = ep.grasp_evals;
    row.push_evals = ep.push_evals;
    row.mean_batch = evals->server() ? (batches_all ? static_cast<double>(states_all) / batches_all : 0.0) : 1.0;
    db.addEpisode(row);  // one transaction: a kill loses at most this episode
    progress.step();
  }
  progress.show("done");
  progress.finish();
  if (run) db.endRun(run);
  const std::vector<std::string> group = {"method", "budget", "data"};
  std::cout << formatTable(summarize(db.episodes(), group), group, "md");
  std::printf("eval: %zu episodes in the grid (%d were already there); study %s\n", grid.size(), already,
              db_path.c_str());
  return 0;
}

int tablesCommand(int argc, char** argv) {
  cxxopts::Options opts("moretree tables",
                        "The paper-style tables of a study: actions, time, completion and grasp "
                        "success per group, each a mean with a 95% interval over trials, with the "
                        "paper's numbers beside groups that hold its cases");
  opts.add_options()("db", "the study database", cxxopts::value<std::string>())
      ("format", "md | latex | csv", cxxopts::value<std::string>()->default_value("md"))
      ("group", "fields to group by: method, budget, data, threads, case (case: the per-case tables of Fig. 6 and 7)",
       cxxopts::value<std::string>()->default_value("method,budget,data"))
      ("no-reference", "leave the paper's rows out");
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("db")) throw std::invalid_argument("--db is required");
  const std::string path = args["db"].as<std::string>();
  if (!std::filesystem::exists(path)) throw std::invalid_argument("--db " + path + ": no such file");
  const std::vector<std::string> group = parseGroup(args["group"].as<std::string>());
  const std::string format = args["format"].as<std::string>();
  StudyDb db(path);
  std::cout << formatTable(summarize(db.episodes(), group), group, format, !args.count("no-reference"));
  return 0;
}

}  // namespace

int runEval(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "gpn") return evalGpnCommand(argc - 1, argv + 1);
  return evalGrid(argc, argv);
}

int runTables(int argc, char** argv) { return tablesCommand(argc, argv); }

}  // namespace experiments

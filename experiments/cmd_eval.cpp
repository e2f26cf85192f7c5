// `moretree eval`: the grid of cases x methods x budgets x trials into a study database,
// resumable (finished episodes are skipped), with a progress bar and the summary table at the
// end; and `moretree tables`: the paper-style tables of a study. `moretree eval gpn` is the
// GPN check of cmd_train.cpp.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/grid.h"
#include "experiments/study.h"
#include "experiments/tables.h"

namespace experiments {

namespace {

int evalGrid(int argc, char** argv) {
  cxxopts::Options opts("moretree eval",
                        "Run the grid cases x methods x budgets x trials into a study database "
                        "(resumable: finished episodes are skipped), then print its table. "
                        "`moretree eval gpn --help`: the GPN check; `moretree eval ppn --help`: a PPN on push records");
  opts.add_options()("cases", "case folders, comma-separated", cxxopts::value<std::string>()->default_value("data/cases"))
      ("methods", "mcts, more, ppn, comma-separated", cxxopts::value<std::string>()->default_value("mcts,more,ppn"))
      ("budgets", "budgets, comma-separated (the PPN policy has none)", cxxopts::value<std::string>()->default_value("10,20,50"))
      ("trials", "episodes per case, seeds seed .. seed + trials - 1", cxxopts::value<int>()->default_value("5"))
      ("threads", "tree threads", cxxopts::value<int>()->default_value("1"))
      ("workers", "episodes run side by side, each worker with its own evaluators (on device w mod D of "
       "--devices)", cxxopts::value<int>()->default_value("1"))
      ("limit", "use at most this many cases per folder (0: all)", cxxopts::value<int>()->default_value("0"))
      ("data-label", "the PPN checkpoint's data-size label (default: its file name; '-' with the constant prior)",
       cxxopts::value<std::string>()->default_value(""))
      ("db", "the study database (SQLite)", cxxopts::value<std::string>()->default_value("runs/study.db"));
  addEvalOptions(opts);
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const Config base = resolveConfig(args);
  const EvalOptions eo = evalOptions(args);
  GridAxes axes;
  axes.methods = splitList(args["methods"].as<std::string>());
  axes.budgets = parseIntList(args["budgets"].as<std::string>(), "budgets");
  axes.trials = args["trials"].as<int>();
  axes.threads = {args["threads"].as<int>()};
  std::string data = args["data-label"].as<std::string>();
  if (data.empty()) data = eo.ppn == "constant" ? "" : std::filesystem::path(eo.ppn).stem().string();
  if (data == "-") data = "";
  axes.ppn = {{data, eo.ppn}};
  const std::vector<GridCase> cases =
      loadGridCases(splitList(args["cases"].as<std::string>()), args["limit"].as<int>(), base);
  const std::vector<GridItem> grid = makeGrid(axes, cases);

  const std::string db_path = args["db"].as<std::string>();
  StudyDb db(db_path);
  const std::set<EpisodeKey> done = db.finished();
  int already = 0;
  for (const GridItem& it : grid) already += done.count(it.key) ? 1 : 0;
  spdlog::info("eval: {} episodes in the grid, {} already in {}", grid.size(), already, db_path);
  runGrid(grid, done, base, eo, db, commandLine("eval", argc, argv), args["workers"].as<int>());
  const std::vector<EpisodeRow> eps = db.episodes(true);
  std::cout << formatTable(summarize(eps, defaultGroup()), defaultGroup(), "md");
  const std::vector<FailureSummary> failures = summarizeFailures(eps, defaultGroup());
  if (std::any_of(failures.begin(), failures.end(), [](const FailureSummary& f) {
        return f.not_retrieved > 0 || f.collision + f.empty + f.wrong_object + f.cause_unrecorded > 0;
      }))
    std::cout << "\nFailed grasps, and where the target was not retrieved:\n\n"
              << formatFailures(failures, defaultGroup(), "md");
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
      ("group", "fields to group by: set (the case's folder), method, budget, data, threads, case (case: the "
       "per-case tables of Fig. 6 and 7)",
       cxxopts::value<std::string>()->default_value(defaultGroupText()))
      ("no-reference", "leave the paper's rows out")
      ("failures", "instead, what failed: each failed grasp (retried ones too) by its outcome in the executing "
       "world (collision, empty, wrong object) with GPN's max R where it grasped, and how the episodes that "
       "did not retrieve the target ended: at a failed grasp, target lost, action cap (md or csv)");
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  const std::string path = requireExistingFile(args, "db");
  const std::vector<std::string> group = parseGroup(args["group"].as<std::string>());
  const std::string format = args["format"].as<std::string>();
  StudyDb db(path);
  if (args.count("failures")) {
    std::cout << formatFailures(summarizeFailures(db.episodes(true), group), group, format);
    return 0;
  }
  std::cout << formatTable(summarize(db.episodes(), group), group, format, !args.count("no-reference"));
  return 0;
}

}  // namespace

int runEval(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "gpn") return evalGpnCommand(argc - 1, argv + 1);
  if (argc >= 2 && std::string(argv[1]) == "ppn") return evalPpnCommand(argc - 1, argv + 1);
  return evalGrid(argc, argv);
}

int runTables(int argc, char** argv) { return tablesCommand(argc, argv); }

}  // namespace experiments

#include "experiments/grid.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "experiments/cli.h"
#include "experiments/solver.h"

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
      std::snprintf(line, sizeof line, "%d/%d episodes done, ETA %s, next %s\n", done_, total_, eta.c_str(), item.c_str());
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


}  // namespace

std::vector<GridCase> loadGridCases(const std::vector<std::string>& folders, int limit, const Config& cfg) {
  std::vector<GridCase> cases;
  for (const std::string& folder : folders) {
    std::vector<std::string> files = sim::listCaseFiles(folder);
    if (files.empty()) throw std::invalid_argument("cases: no case files in " + folder);
    if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);
    // Named by folder and file (hard/test04.txt): the tables know the published sets by it.
    std::string dir = folder;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    const std::string set = std::filesystem::path(dir).filename().string();
    for (const std::string& f : files)
      cases.push_back({set + "/" + std::filesystem::path(f).filename().string(), caseOrGenerated(f, cfg)});
  }
  return cases;
}

std::vector<GridItem> makeGrid(const GridAxes& a, const std::vector<GridCase>& cases) {
  for (const std::string& m : a.methods) engine::parseMethod(m);
  for (int b : a.budgets)
    if (b < 1 || b > 100000) throw std::invalid_argument("budgets: expected 1..100000, got " + std::to_string(b));
  for (int t : a.threads)
    if (t < 1 || t > 256) throw std::invalid_argument("threads: expected 1..256, got " + std::to_string(t));
  if (a.trials < 1 || a.trials > 1000) throw std::invalid_argument("trials: expected 1..1000");
  if (a.methods.empty() || a.ppn.empty() || a.threads.empty()) throw std::invalid_argument("the grid is empty");
  for (const PpnChoice& p : a.ppn)
    if (p.file != "constant" && !std::filesystem::exists(p.file))
      throw std::invalid_argument("ppn checkpoint " + p.file + ": no such file");
  std::vector<GridItem> grid;
  for (const std::string& m : a.methods)
    for (int b : (m == "ppn" ? std::vector<int>{0} : a.budgets)) {
      for (const PpnChoice& p : a.ppn)
        for (int t : a.threads)
          for (const GridCase& c : cases)
            for (int trial = 0; trial < a.trials; ++trial) grid.push_back({{c.name, m, b, p.label, t, trial}, &c, p.file});
    }
  return grid;
}

namespace {

/// StepRow::outcome of a step.
std::string stepOutcome(const engine::StepRecord& r) {
  if (r.plan.stuck) return "";
  if (r.outcome.fault) return "fault";
  if (!r.outcome.executed) return "refused";
  if (r.plan.action.kind == robot::Action::Kind::Grasp) return sim::graspOutcomeName(r.outcome.grasp.outcome);
  return r.outcome.target_lost ? "target-lost" : "";
}

EpisodeRow runEpisode(const GridItem& it, EvalStack& evals, Solver& solver, uint64_t seed) {
  EpisodeRow row;
  row.key = it.key;
  row.seed = seed + static_cast<uint64_t>(it.key.trial);
  nets::ServerStats last = evals.server() ? evals.server()->stats() : nets::ServerStats{};
  uint64_t states_all = 0, batches_all = 0;
  const engine::EpisodeResult ep = solver.solve(it.c->scene, row.seed,
      [&](const engine::StepRecord& r, const robot::Observed&, const engine::Planner&) {
        StepRow s;
        s.step = r.step;
        s.action = r.plan.stuck ? "none" : r.plan.action.kind == robot::Action::Kind::Push ? "push" : "grasp";
        s.planning_s = r.plan_seconds;
        s.iterations = r.plan.stats.search.iterations;
        s.evaluations = r.plan.stats.grasp_evals + r.plan.stats.push_evals;
        s.max_r = r.plan.root_grasp.value;
        s.outcome = stepOutcome(r);
        s.mean_batch = 1.0;
        if (evals.server()) {
          const nets::ServerStats now = evals.server()->stats();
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
  row.mean_batch = evals.server() ? (batches_all ? static_cast<double>(states_all) / batches_all : 0.0) : 1.0;
  return row;
}

}  // namespace

int runGrid(const std::vector<GridItem>& items, const std::set<EpisodeKey>& skip, const Config& base,
            const EvalOptions& eo_base, StudyDb& db, const std::string& command, int workers) {
  std::vector<const GridItem*> todo;
  for (const GridItem& it : items)
    if (!skip.count(it.key)) todo.push_back(&it);
  if (todo.empty()) return 0;
  if (workers < 1 || workers > 256) throw std::invalid_argument("workers: expected 1..256");
  // Whole episodes go to the workers; worker w's networks sit on device w mod D.
  const std::vector<std::string> devices = resolveDevices(eo_base);
  RunInfo info;
  info.config_json = configToJson(base);
  info.git_commit = MORE_GIT_COMMIT;
  info.host = hostName();
  for (const std::string& d : devices) info.device += (info.device.empty() ? "" : ",") + d;
  info.threads = items.front().key.threads;
  info.seed = base.seed;
  info.command = command;
  const int64_t run = db.beginRun(info);

  Progress progress(static_cast<int>(items.size()), static_cast<int>(items.size() - todo.size()));
  std::mutex mutex;  // the database, the progress bar, the first error
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  int ran = 0;
  auto work = [&](int w) {
    try {
      EvalOptions eo = eo_base;
      // One device per worker when there are several workers; one worker keeps them all.
      if (workers > 1) eo.devices = {devices[static_cast<size_t>(w) % devices.size()]};
      std::unique_ptr<EvalStack> evals;
      std::unique_ptr<Solver> solver;
      std::string current;  // the set-up the solver was made for
      for (size_t i; !failed && (i = next++) < todo.size();) {
        const GridItem& it = *todo[i];
        const std::string conf = it.key.method + (it.key.method == "ppn" ? "" : "-" + std::to_string(it.key.budget)) +
                                 (it.key.data_size.empty() ? "" : " " + it.key.data_size) + " x" +
                                 std::to_string(it.key.threads);
        {
          std::lock_guard<std::mutex> lock(mutex);
          progress.show(it.key.case_name + " " + conf + " trial " + std::to_string(it.key.trial));
        }
        if (conf != current) {
          solver.reset();
          evals.reset();
          Config cfg = base;
          cfg.search.method = it.key.method;
          if (it.key.budget > 0) cfg.search.budget = it.key.budget;
          cfg.search.threads = it.key.threads;
          eo.ppn = it.ppn_file;
          evals = std::make_unique<EvalStack>(cfg, eo);
          solver = std::make_unique<Solver>(cfg, *evals);
          current = conf;
        }
        EpisodeRow row = runEpisode(it, *evals, *solver, base.seed);
        row.run_id = run;
        std::lock_guard<std::mutex> lock(mutex);
        db.addEpisode(row);  // one transaction: a kill loses at most the episodes in flight
        progress.step();
        ++ran;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(work, w);
    for (std::thread& t : threads) t.join();
  }
  if (error) std::rethrow_exception(error);
  progress.show("done");
  progress.finish();
  db.endRun(run);
  return ran;
}

}  // namespace experiments

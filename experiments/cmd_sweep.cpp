// `moretree sweep --spec FILE.json --db FILE`: the full product of a spec's axes (methods,
// budgets, PPN checkpoints of several data sizes, threads, trials, case folders) with fixed
// settings, run or resumed into a study database. Under `mpirun -np K` each rank runs every
// K-th episode into its own shard (FILE.rankR) and rank 0 merges the shards into FILE.
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#ifdef MORE_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C interface only
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include "experiments/cli.h"
#include "experiments/commands.h"
#include "experiments/grid.h"
#include "experiments/tables.h"

namespace experiments {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// The process's place in an MPI job: rank 0 of 1 unless started by mpirun.
class MpiJob {
 public:
  MpiJob() {
    const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (!n) n = std::getenv("PMI_SIZE");
    if (!n || std::atoi(n) <= 1) return;
#ifdef MORE_HAVE_MPI
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    active_ = true;
#else
    throw std::runtime_error("sweep: started by mpirun, but this build has no MPI (install libopenmpi-dev and rebuild)");
#endif
  }
  ~MpiJob() {
#ifdef MORE_HAVE_MPI
    if (active_) MPI_Finalize();
#endif
  }
  void barrier() {
#ifdef MORE_HAVE_MPI
    if (active_) MPI_Barrier(MPI_COMM_WORLD);
#endif
  }
  /// Ends the whole job (a failing rank must not leave the others waiting at a barrier).
  [[noreturn]] void abort(int code) {
#ifdef MORE_HAVE_MPI
    if (active_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
    std::exit(code);
  }
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false;
};

struct Spec {
  std::vector<std::string> cases;
  int limit = 0;
  GridAxes axes;
  EvalOptions eval;
  json set = json::object();
  int workers = 1;
};

/// Reads a spec; every error names the file and the key. Paths in it are relative to its folder.
Spec readSpec(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(path + ": cannot be read");
  json doc;
  try {
    doc = json::parse(f, nullptr, true, true);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object()) throw std::invalid_argument(path + ": expected a JSON object of axes and settings");
  const fs::path dir = fs::path(path).parent_path();
  auto rel = [&](const std::string& p) { return fs::path(p).is_absolute() || dir.empty() ? p : (dir / p).lexically_normal().string(); };
  auto bad = [&](const std::string& key, const std::string& what) {
    return std::invalid_argument(path + ": " + key + ": " + what);
  };
  auto strings = [&](const std::string& key) {
    const json& v = doc[key];
    if (!v.is_array() || v.empty()) throw bad(key, "expected a non-empty list of strings");
    std::vector<std::string> out;
    for (const json& x : v) {
      if (!x.is_string()) throw bad(key, "expected a non-empty list of strings");
      out.push_back(x.get<std::string>());
    }
    return out;
  };
  auto ints = [&](const std::string& key) {
    const json& v = doc[key];
    if (!v.is_array() || v.empty()) throw bad(key, "expected a non-empty list of integers");
    std::vector<int> out;
    for (const json& x : v) {
      if (!x.is_number_integer()) throw bad(key, "expected a non-empty list of integers");
      out.push_back(x.get<int>());
    }
    return out;
  };
  auto str = [&](const std::string& key) {
    if (!doc[key].is_string()) throw bad(key, "expected a string");
    return doc[key].get<std::string>();
  };
  auto integer = [&](const std::string& key) {
    if (!doc[key].is_number_integer()) throw bad(key, "expected an integer");
    return doc[key].get<int>();
  };
  static const std::vector<std::string> known = {"cases", "limit", "methods", "budgets", "ppn", "threads", "trials",
                                                 "gpn", "device", "devices", "precision", "server", "server_threads", "workers",
                                                 "set"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(path + ": unknown axis or setting '" + it.key() + "' (expected " + list + ")");
    }
  Spec s;
  if (!doc.contains("cases")) throw bad("cases", "required");
  if (!doc.contains("methods")) throw bad("methods", "required");
  for (const std::string& c : strings("cases")) s.cases.push_back(rel(c));
  s.axes.methods = strings("methods");
  for (const std::string& m : s.axes.methods)
    if (m != "mcts" && m != "more" && m != "ppn") throw bad("methods", "expected mcts, more or ppn, got '" + m + "'");
  if (doc.contains("budgets")) s.axes.budgets = ints("budgets");
  if (doc.contains("threads")) s.axes.threads = ints("threads");
  if (doc.contains("trials")) s.axes.trials = integer("trials");
  if (doc.contains("limit")) s.limit = integer("limit");
  if (doc.contains("ppn")) {
    const json& v = doc["ppn"];
    if (!v.is_array() || v.empty()) throw bad("ppn", "expected a list of {\"label\": ..., \"file\": ...} (file \"constant\" for the stand-in)");
    s.axes.ppn.clear();
    for (const json& x : v) {
      if (!x.is_object() || !x.contains("file") || !x["file"].is_string() || (x.contains("label") && !x["label"].is_string()))
        throw bad("ppn", "expected a list of {\"label\": ..., \"file\": ...} (file \"constant\" for the stand-in)");
      const std::string file = x["file"].get<std::string>();
      const std::string label = x.value("label", file == "constant" ? std::string() : fs::path(file).stem().string());
      const std::string resolved = file == "constant" ? file : rel(file);
      if (file != "constant" && !fs::exists(resolved)) throw bad("ppn", "checkpoint " + resolved + ": no such file");
      s.axes.ppn.push_back({label, resolved});
    }
  }
  if (doc.contains("gpn")) s.eval.gpn = str("gpn") == "oracle" ? "oracle" : rel(str("gpn"));
  if (s.eval.gpn != "oracle" && !fs::exists(s.eval.gpn)) throw bad("gpn", "checkpoint " + s.eval.gpn + ": no such file");
  if (doc.contains("device")) s.eval.device = str("device");
  if (doc.contains("devices")) s.eval.devices = strings("devices");
  if (doc.contains("precision")) s.eval.precision = str("precision");
  if (doc.contains("server")) s.eval.server = str("server");
  if (doc.contains("server_threads")) s.eval.server_threads = integer("server_threads");
  if (doc.contains("workers")) s.workers = integer("workers");
  if (doc.contains("set")) {
    if (!doc["set"].is_object()) throw bad("set", "expected an object of configuration keys (\"search.early_stop\": true)");
    // Dotted keys become the nested layout of configs/paper.json.
    for (auto it = doc["set"].begin(); it != doc["set"].end(); ++it) {
      json* at = &s.set;
      std::string key = it.key();
      size_t dot;
      while ((dot = key.find('.')) != std::string::npos) {
        at = &(*at)[key.substr(0, dot)];
        key = key.substr(dot + 1);
      }
      (*at)[key] = it.value();
    }
  }
  return s;
}

int sweep(int argc, char** argv) {
  cxxopts::Options opts("moretree sweep",
                        "Run or resume the full product of a spec's axes into a study database; "
                        "under mpirun each rank runs its share into a shard that rank 0 merges");
  opts.add_options()("spec", "the sweep spec (JSON: cases, methods, budgets, ppn, threads, trials, limit, "
                             "gpn, device, devices, precision, server, server_threads, workers, set)",
                     cxxopts::value<std::string>())
      ("db", "the study database (SQLite)", cxxopts::value<std::string>()->default_value("runs/sweep.db"));
  addCommonOptions(opts);
  cxxopts::ParseResult args;
  if (!parseOrHelp(opts, argc, argv, args)) return 0;
  if (!args.count("spec")) throw std::invalid_argument("--spec is required");
  const std::string spec_path = args["spec"].as<std::string>();
  const Spec spec = readSpec(spec_path);
  Config base = resolveConfig(args);
  if (!spec.set.empty()) applyJson(base, spec.set.dump(), spec_path + ": set");
  const std::vector<GridCase> cases = loadGridCases(spec.cases, spec.limit, base);
  const std::vector<GridItem> grid = makeGrid(spec.axes, cases);  // (it points into cases)
  const std::string db_path = args["db"].as<std::string>();

  MpiJob mpi;
  const std::string command = commandLine("sweep", argc, argv);
  try {
    // What the study already holds (with one process the study is the shard, read below).
    // The ranks read it in turns, never two connections at once: the database is only read
    // here, but opening a study writes its schema, and SQLite can refuse a second writer
    // ("database is locked") while the first one closes its write-ahead log.
    std::set<EpisodeKey> done;
    if (mpi.size() > 1) {
      const bool exists = fs::exists(db_path);
      for (int turn = 0; turn < mpi.size(); ++turn) {
        if (turn == mpi.rank() && exists) done = StudyDb(db_path).finished();
        mpi.barrier();
      }
    }
    // This rank's share: every size-th item.
    std::vector<GridItem> mine;
    for (size_t i = static_cast<size_t>(mpi.rank()); i < grid.size(); i += static_cast<size_t>(mpi.size()))
      mine.push_back(grid[i]);
    const std::string shard = mpi.size() == 1 ? db_path : db_path + ".rank" + std::to_string(mpi.rank());
    {
      StudyDb db(shard);
      for (const EpisodeKey& k : db.finished()) done.insert(k);
      int already = 0;
      for (const GridItem& it : mine) already += done.count(it.key) ? 1 : 0;
      spdlog::info("sweep: rank {} of {}: {} of the grid's {} episodes, {} already done", mpi.rank(), mpi.size(),
                   mine.size(), grid.size(), already);
      runGrid(mine, done, base, spec.eval, db, command, spec.workers);
    }
    mpi.barrier();
    if (mpi.rank() == 0) {
      StudyDb db(db_path);
      if (mpi.size() > 1) {
        int merged = 0;
        for (int r = 0; r < mpi.size(); ++r) {
          const std::string s = db_path + ".rank" + std::to_string(r);
          merged += db.merge(s);
          for (const char* ext : {"", "-wal", "-shm"}) fs::remove(s + ext);
        }
        spdlog::info("sweep: merged {} episodes from {} shards into {}", merged, mpi.size(), db_path);
      }
      std::vector<std::string> group = defaultGroup();
      group.push_back("threads");
      std::cout << formatTable(summarize(db.episodes(), group), group, "md");
      std::printf("sweep: %zu episodes in the grid, %zu in %s\n", grid.size(), db.finished().size(), db_path.c_str());
    }
    mpi.barrier();
  } catch (const std::exception& e) {
    if (mpi.size() > 1) {
      std::fprintf(stderr, "moretree sweep (rank %d): error: %s\n", mpi.rank(), e.what());
      mpi.abort(1);
    }
    throw;
  }
  return 0;
}

}  // namespace

int runSweep(int argc, char** argv) { return sweep(argc, argv); }

}  // namespace experiments

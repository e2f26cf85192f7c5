// The episode grid of `moretree eval` and `moretree sweep`: cases x methods x budgets x PPN
// checkpoints (data sizes) x threads x trials, run into a study database. Finished episodes
// are skipped, so the same command resumes; a share of the grid (every k-th item) serves one
// MPI rank.
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "experiments/config.h"
#include "experiments/eval_setup.h"
#include "experiments/study.h"
#include "sim/scene.h"

namespace experiments {

struct GridCase {
  std::string name;  ///< folder/file, e.g. hard/test04.txt
  std::shared_ptr<const sim::Scene> scene;
};

/// The cases of each folder (at most `limit` per folder when > 0), named folder/file.
std::vector<GridCase> loadGridCases(const std::vector<std::string>& folders, int limit, const Config& cfg);

struct PpnChoice {
  std::string label;  ///< the data-size label ("" for the constant prior)
  std::string file;   ///< "constant" or a checkpoint
};

struct GridAxes {
  std::vector<std::string> methods;
  std::vector<int> budgets;
  std::vector<PpnChoice> ppn = {{"", "constant"}};
  std::vector<int> threads = {1};
  int trials = 1;
};

struct GridItem {
  EpisodeKey key;
  const GridCase* c = nullptr;
  std::string ppn_file;
};

/// The full product, in the order it runs (method, budget, data, threads, case, trial). The
/// PPN policy has no budget (0). Checks every value. The items point into `cases`.
std::vector<GridItem> makeGrid(const GridAxes& axes, const std::vector<GridCase>& cases);

/// Runs the items not in `skip` into `db` (one transaction each), with a progress bar on
/// stderr; returns how many ran. With several workers, whole episodes run side by side, each
/// worker with its own evaluators on device w mod D of eo's devices (one worker uses them all
/// through one batching server).
int runGrid(const std::vector<GridItem>& items, const std::set<EpisodeKey>& skip, const Config& base,
            const EvalOptions& eo, StudyDb& db, const std::string& command, int workers = 1);

}  // namespace experiments

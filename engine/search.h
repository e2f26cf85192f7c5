// The one search loop of plain MCTS and MORE: selection, expansion through the physics
// simulator, rollouts, backup. The two differ only in the pieces plugged in (SearchRules):
// the selection rule, the priors and the rollout policy. T tree threads work on one tree with
// virtual loss, each with its own world from the pool, and each may keep several leaves
// pending on evaluation so that batches grow beyond T.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <future>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "engine/search_config.h"
#include "engine/transition_cache.h"
#include "engine/tree.h"
#include "nets/evaluator.h"
#include "sim/renderer.h"
#include "sim/sim_pool.h"

namespace engine {

/// The pluggable pieces of the search.
class SearchRules {
 public:
  virtual ~SearchRules() = default;
  /// The selection score of `child` under `parent`, with the virtual loss of pending visits.
  virtual double score(const Node& parent, const Node& child) const = 0;
  /// The score of the final choice at the root.
  virtual double finalScore(const Node& child) const = 0;
  virtual bool usesPriors() const = 0;      ///< children get PPN priors when created
  virtual int initialVisits() const = 0;    ///< N(s, a) of a new edge
  virtual bool greedyRollout() const = 0;   ///< PPN-greedy rollouts (else uniformly random)
  virtual int maxDepth() const = 0;
  virtual int keep() const = 0;             ///< rewards kept per edge
  virtual int qM() const = 0;               ///< m of the Q shown in trees and recorded
};

/// Plain MCTS (1), (2) or MORE (3), (4), with the configured virtual loss.
std::unique_ptr<SearchRules> makeRules(Method m, const SearchConfig& cfg);

/// Grasp evaluations by state, shared by the threads (and kept across decisions).
class GraspCache {
 public:
  bool find(uint64_t key, nets::GraspResult& out) const;
  void insert(uint64_t key, const nets::GraspResult& r);
  size_t size() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  std::unordered_map<uint64_t, nets::GraspResult> map_;
};

/// A push the tree does not keep: its start was blocked, it moved nothing, or an object left
/// the workspace (the PPN policy's search.ppn_valid_pushes uses the same rule).
bool rejectedTransition(const Transition& t);

/// What the search uses. The pool must hold at least `threads` worlds.
struct SearchContext {
  sim::SimPool* pool = nullptr;
  const sim::Renderer* renderer = nullptr;
  nets::AsyncEvaluator* gpn = nullptr;  ///< grasp evaluations
  nets::AsyncEvaluator* ppn = nullptr;  ///< push values (MORE's priors and rollouts)
  TransitionCache* transitions = nullptr;
  GraspCache* grasps = nullptr;
};

struct SearchStats {
  int iterations = 0;        ///< rollouts backed up
  int expansions = 0;        ///< edges simulated into new nodes
  int rejected = 0;          ///< pushes rejected (start blocked, nothing moved, an object left)
  int rollout_steps = 0;
  long long simulated = 0;   ///< pushes run through physics (transition cache misses)
  long long cache_hits = 0;  ///< transitions found in the cache
  int grasp_evals = 0;       ///< states sent to the GPN
  int grasp_cache_hits = 0;  ///< states whose grasp value was known
  int device_renders = 0;    ///< of grasp_evals, states sent without an observation (the evaluator drew them)
  int push_evals = 0;        ///< states sent to the PPN
  long long pushes_valued = 0;
  int stalls = 0;            ///< selections that found every path pending
  int abandoned = 0;         ///< iterations in flight dropped when the search stopped (early, or the budget finished)
  int leaves_ahead = 0;      ///< fresh leaves whose rollout was simulated before their grasp value came back (search.leaf_ahead)
  int chains_unused = 0;     ///< of those, leaves found terminal: their rollout was simulated for nothing
  int sampled_ahead = 0;     ///< states (fresh leaves, the root) whose candidates were sampled while their grasp value was on its way (search.sample_ahead)
  int reniced = 0;           ///< tree threads that ran at the lowered priority of search.tree_nice
  int pondered = 0;          ///< pushes from the likely next root simulated by idle threads (search.ponder)
  int pondered_grasps = 0;   ///< of their states, those sent to the GPN for the next decision
  int nodes = 0;
  int max_depth = 0;
  bool early_stop = false;
  double seconds = 0;
  // Tree threads' seconds, summed over threads: physics (transition cache misses and hits),
  // rendering leaves, sampling push candidates, submitting evaluations (the grasp cache's
  // lookup, the query's preparation and queueing; an evaluator answering directly computes
  // the result there), waiting on the evaluators' futures, in the tree's lock (waiting for it
  // and holding it), stalled (every selectable path pending on other threads), and done (a
  // thread that found nothing left to start, until the search ends; less ponder_s), and
  // pondering (search.ponder: such a thread working for the next decision).
  double sim_s = 0, render_s = 0, sample_s = 0, submit_s = 0, wait_s = 0, tree_s = 0, stall_s = 0, done_s = 0;
  double ponder_s = 0;
  /// Adds o's thread-seconds (the nine above) to these.
  void addTimes(const SearchStats& o) {
    sim_s += o.sim_s, render_s += o.render_s, sample_s += o.sample_s, submit_s += o.submit_s;
    wait_s += o.wait_s, tree_s += o.tree_s, stall_s += o.stall_s, done_s += o.done_s;
    ponder_s += o.ponder_s;
  }
};

struct SearchResult {
  bool found = false;        ///< a push was chosen
  int child = -1;            ///< its node
  PushCandidate push;
  double score = 0;          ///< its final score
  SearchStats stats;
};

class TreeSearch {
 public:
  TreeSearch(const SearchConfig& cfg, const SearchContext& ctx);
  ~TreeSearch();

  /// Searches from `root` (its observation and grasp evaluation given) and picks a push.
  /// `root_candidates`, where given, are candidates(root, *root_obs, seed), sampled ahead.
  /// `next_seed`, where given, is the seed of the next decision's search: with search.ponder,
  /// threads left idle at the end of this one simulate the pushes that search will try first
  /// from the likely next root and ask for their grasp values (the search is the same: only
  /// the transition and grasp caches learn more).
  SearchResult run(const sim::State& root, std::shared_ptr<const sim::Observation> root_obs,
                   const nets::GraspResult& root_grasp, uint64_t seed,
                   const std::vector<PushCandidate>* root_candidates = nullptr,
                   std::optional<uint64_t> next_seed = std::nullopt);
  /// A state's push candidates in a search of this seed (run(root, ..., seed) gives the root
  /// these children, and its threads sample every other state the same way).
  std::vector<PushCandidate> candidates(const sim::State& s, const sim::Observation& obs, uint64_t seed) const;

  /// The tree of the last run (valid until the next).
  const Tree& tree() const { return tree_; }
  const SearchRules& rules() const { return *rules_; }
  /// Sum of pending visits over the tree (0 after every run).
  int outstandingVirtualLoss() const;

 private:
  struct Iteration;
  enum class Select { Ok, Stall, Dead };
  Select select(Iteration& it);
  void worker(int thread, uint64_t seed);
  std::exception_ptr workerCaught(int thread, uint64_t seed);  // worker(); on a throw stops the search
  void poolLoop(int thread);  // search.thread_pool: a tree thread kept between decisions
  void runThreads(uint64_t seed);  // threads 1.. and the caller's (thread 0), until the search ends
  void backup(Iteration& it, SearchStats& local);
  void checkEarlyStop();  // under mutex_
  int bestRootChild(double* score) const;  // under mutex_ (or after the threads): the final choice, or -1
  void ponder(sim::World& world, SearchStats& st);  // a thread's end: for the next decision (search.ponder)
  bool budgetStarted() const;  // under mutex_: no further iteration may start

  SearchConfig cfg_;
  SearchContext ctx_;
  Method method_;
  std::unique_ptr<SearchRules> rules_;
  Tree tree_;
  std::mutex mutex_;          // guards tree_ and the counters below
  int started_ = 0;           // iterations selected
  int done_iterations_ = 0;   // iterations backed up
  bool device_render_ = false;  // the grasp evaluator draws states itself (nets.render_states)
  bool count_finished_ = true;  // search.budget_counts: finished (or auto, for MORE)
  bool stop_ = false;
  bool early_stop_ = false;
  // Set with early_stop_, or when a budget of finished iterations is met: the iterations still
  // in flight are dropped (their rollouts are not finished, their fresh leaves not simulated),
  // as one thread would never have started them.
  std::atomic<bool> abandon_{false};
  std::vector<int> graspable_parents_;  // nodes with a graspable expanded child
  std::vector<std::chrono::steady_clock::time_point> exits_;  // when each thread found nothing left
  uint64_t seed_ = 0;
  SearchStats totals_;

  // search.ponder (under mutex_ but ponder_stop_): the threads still in their search loop; the
  // last one to leave it stops the pondering ones. Phase 0: nothing yet, 1: a thread is
  // sampling the likely next root's candidates, 2: they are ready, 3: nothing to ponder.
  std::optional<uint64_t> next_seed_;
  int active_ = 0;
  std::atomic<bool> ponder_stop_{false};
  int ponder_phase_ = 0;
  sim::State ponder_state_;
  std::vector<PushCandidate> ponder_cands_;
  size_t ponder_next_ = 0;
  std::mutex ponder_grasps_mutex_;  // guards ponder_grasps_: read into the grasp cache by the next run
  std::vector<std::pair<uint64_t, std::future<nets::GraspResult>>> ponder_grasps_;

  // search.thread_pool: threads 1 .. threads-1, started by the first run and kept. Each run
  // bumps generation_ (under pool_mutex_) and waits for pool_busy_ to fall back to 0.
  std::vector<std::thread> pool_;
  std::vector<int> pool_reniced_;  // per pool thread: 1 where it runs at search.tree_nice
  std::mutex pool_mutex_;
  std::condition_variable pool_wake_, pool_idle_;
  uint64_t generation_ = 0;
  uint64_t pool_seed_ = 0;
  int pool_busy_ = 0;
  bool pool_quit_ = false;
  std::exception_ptr pool_error_;
};

}  // namespace engine

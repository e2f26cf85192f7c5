// Configuration of the planners (method.md: plain MCTS IV-B, MORE IV-D, PPN alone) and of the
// parallel search. Defaults are the paper's values; configs/paper.json repeats them.
#pragma once

#include <string>

#include "engine/push_sampler.h"

namespace engine {

enum class Method { Mcts, More, Ppn };
const char* methodName(Method m);
/// "mcts", "more" or "ppn"; throws naming the text otherwise.
Method parseMethod(const std::string& text);

enum class VirtualLoss { Visits, Weighted };

struct SearchConfig {
  std::string method = "more";      ///< mcts | more | ppn
  int budget = 50;                  ///< N_max: rollouts per decision, [1, 100000]
  int threads = 1;                  ///< tree threads on one tree, [1, 256]
  int pending = 1;                  ///< leaves a thread keeps waiting on evaluation, [1, 64]
  /// visits (WU-UCT) or weighted (KataGo-style). Weighted is the default: on the H100 host, 22
  /// hard cases x 2 trials, MCTS-50 at 16 threads took 2.68 actions per case with it (1 thread:
  /// 2.67) against 2.83 with virtual visits, and 0.092 against 0.098 s per case.
  std::string virtual_loss = "weighted";
  double virtual_loss_weight = 1.0; ///< weighted: virtual zero rewards per pending visit, [0, 100]

  double grasp_threshold = 0.8;     ///< R_g*: graspable when max R exceeds it, [0, 2]
  double reward_delta = 0.2;        ///< delta: terminal reward 1[max R > R_g*] + delta * max R
  double discount = 0.5;            ///< gamma per level, (0, 1]
  double eta = 1.2;                 ///< max reward of a terminal state (PPN values clip here)

  // Plain MCTS (IV-B).
  double mcts_c = 2.0;              ///< exploration constant of (1) while expanding, [0, 100]
  int mcts_m = 10;                  ///< best-m rewards in Q (2) while expanding, [1, 1000]
  int mcts_m_final = 1;             ///< best-m for the final choice, [1, 1000]
  int mcts_depth = 4;               ///< max depth below the root, [1, 20]

  // MORE (IV-D).
  int more_m = 3;                   ///< best-m rewards in (3), [1, 1000]
  int more_depth = 3;               ///< max depth below the root, [1, 20]

  // Stopping rules.
  bool early_stop = true;           ///< stop when a graspable node is expanded and its level is full
  bool collection = false;          ///< collection mode: early stops only after min_rollouts
  int min_rollouts = 50;            ///< collection mode's minimum, [0, 100000]

  int action_cap = 16;              ///< actions per episode, [1, 1000]
  /// A failed grasp is followed by more actions from the scene it left, as in the paper's
  /// metrics, where completion (trials retrieved) and grasp success (grasps held / attempts)
  /// differ; false: a failed grasp ends the episode (every study before session 41).
  bool retry_grasps = true;
  /// The PPN policy pushes at the best PPN value among the pushes the tree would keep: the
  /// sampled candidates in value order, each simulated from the observed state (through the
  /// transition cache) until one is not rejected (its start blocked, nothing moved, or an
  /// object left the workspace), at most rollout_tries of them, as a MORE greedy rollout steps.
  /// Where every try is rejected it pushes at the best value. Without it (false) the policy
  /// pushes at the best value always, and a refused or no-op push leaves the state as it was,
  /// so the next decision tends to pick it again (the host's Table I of sessions 35 and 38,
  /// with the GPN's fp16 values still wrong: 26 episodes at the action cap with refused and
  /// no-op pushes, 5 with the target pushed out; 23 and 0 with this on). On this machine in
  /// fp32 the shipped networks never chose a rejected push in Table I's 110 episodes.
  bool ppn_valid_pushes = true;
  int rollout_tries = 8;            ///< candidates tried per rollout step before it ends, [1, 1000]
  /// Rollouts simulate their whole chain of pushes before waiting on any of its grasp values
  /// (the next push does not depend on them): one wait per rollout instead of one per step.
  /// (MORE's greedy rollouts still wait on each state's push values, with `greedy_ahead`.) The reward is the same (the chain is cut at its first graspable state); the
  /// pushes beyond that state are simulated for nothing, so it pays only where evaluations
  /// take a while to come back (several threads through the batching server).
  /// 0 never, 1 with more than one tree thread (the default), 2 always. On the H100 host,
  /// MCTS-50 at 16 threads with one pending leaf took 0.105 s per case with it and 0.150
  /// without (two runs whose 1-thread baselines agreed within 3%); with two pending leaves it
  /// was worse (0.133 against 0.117 in one run): each thread then simulates two chains before
  /// it waits.
  int rollout_ahead = 1;
  /// rollout_ahead applies to MORE's greedy rollouts too. A greedy rollout orders each state's
  /// pushes by their PPN values, which come back with (or, from a constant prior, before) the
  /// state's grasp value, so it waits on those at each step; what it no longer waits on is
  /// each state's grasp value, read at the chain's end. The rewards are the same; the pushes
  /// simulated beyond a graspable state are the price. (Session 29; off: session 28's search.)
  bool greedy_ahead = true;
  /// A fresh leaf's rollout is simulated before the leaf's own grasp value comes back (both
  /// rollout kinds): the thread then simulates while its leaf is evaluated, instead of waiting
  /// twice an iteration (once on the leaf, once on the rollout's last state). Where the leaf
  /// turns out graspable, its rollout's pushes were simulated for nothing (the transitions
  /// stay cached). A greedy rollout (MORE) orders each state's pushes by their values, so it
  /// still waits on those: at once with the constant prior; with a PPN they come back with
  /// the state's grasp value, and a state already known to be graspable ends the chain. The
  /// rewards are those of the rollouts read step by step (the chain is cut at its first
  /// graspable state). Before each of the chain's pushes the leaf's grasp value is looked at:
  /// once it is back the leaf goes into the tree (so that the early stop sees it), and a
  /// terminal leaf ends its chain there (since session 29; session 24's version read the
  /// leaf only after the whole chain). 0 never (the default: on the CUDA host, session 24,
  /// the old version made 16 threads slower, MCTS-50 0.095 s a case against 0.083 s), 1 with
  /// more than one tree thread, 2 always.
  int leaf_ahead = 0;
  /// Plain MCTS samples a fresh leaf's push candidates (its children, and its random rollout's
  /// first step) while the leaf's grasp value is on its way, instead of after it came back:
  /// only where the value is not known yet when the thread would wait for it (the batching
  /// server; an evaluator answering directly has it already). Where the leaf turns out
  /// graspable, its candidates were sampled for nothing. The search is the same either way
  /// (the candidates of a state do not depend on when they are sampled). MORE asks for a
  /// leaf's push values with its grasp value already (several threads), which samples them.
  /// Both planners (and both search kinds) sample the root's candidates while the root's grasp
  /// value is on its way, before the search starts.
  bool sample_ahead = true;
  /// What the budget counts. "started": N_max iterations are started, and the search ends when
  /// the last of them is backed up, so with several threads most of them idle at the end of
  /// every decision. "finished": threads go on starting iterations until N_max are backed up;
  /// those still in flight then are dropped (their virtual loss taken back, as after an early
  /// stop). Either way the tree gets N_max backups (fewer after an early stop); with one thread
  /// and one pending leaf the two are the same search. The backed-up set then leans to the
  /// iterations that come back first, the short ones.
  /// "auto" (the default): finished for MORE, started for plain MCTS. On the H100 host (22 hard
  /// cases, budget 50, 16 threads, one run): MORE 0.068 s per case finished against 0.115
  /// started, 2.89 and 3.06 actions (1 thread: 3.06); plain MCTS 0.277 against 0.270, but 3.50
  /// actions finished against 2.89 started (1 thread: 2.94): its random rollouts differ most
  /// in length, so the lean to short ones costs it quality.
  std::string budget_counts = "auto";
  /// The tree threads other than the caller's run this much nicer than the process (Linux
  /// niceness, [0, 19]; 0 leaves them alone), so that on a machine with as many tree threads as
  /// cores the batching server's thread, which every waiting leaf depends on, is not queued
  /// behind them. Lowering a priority needs no privilege; the caller's thread is never changed
  /// (raising it back would). Default 5 (session 26 on an H100: 16 threads 7% faster a case
  /// than at 0 for MCTS-50, 1-7% for MORE-50).
  int tree_nice = 5;
  /// The tree threads other than the caller's are started once, by the first search of this
  /// planner, and wait between its decisions (reniced once), instead of being started, reniced
  /// and joined at every decision. The search is the same either way.
  bool thread_pool = true;
  /// Tree threads that find nothing left to start while others finish the decision's last
  /// iterations work for the next decision: from the likely next root (the final choice so
  /// far, unless graspable) they simulate the pushes the next search will try first (its
  /// candidates under the next decision's seed, in the order it expands them) and ask for
  /// their states' grasp values. Transitions and grasp values are cached, so the searches are
  /// the same either way. With one thread nothing is idle, and nothing happens.
  bool ponder = true;

  PushSamplerConfig sampler;        ///< push candidates
};

/// The parsed forms, validated (throws naming the key).
Method searchMethod(const SearchConfig& c);
VirtualLoss searchVirtualLoss(const SearchConfig& c);

}  // namespace engine

#include "engine/search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>

namespace engine {

// ---- Configuration names.

const char* methodName(Method m) {
  switch (m) {
    case Method::Mcts: return "mcts";
    case Method::More: return "more";
    case Method::Ppn: return "ppn";
  }
  return "?";
}

Method parseMethod(const std::string& t) {
  if (t == "mcts") return Method::Mcts;
  if (t == "more") return Method::More;
  if (t == "ppn") return Method::Ppn;
  throw std::invalid_argument("method: expected mcts, more or ppn, got '" + t + "'");
}

Method searchMethod(const SearchConfig& c) { return parseMethod(c.method); }

VirtualLoss searchVirtualLoss(const SearchConfig& c) {
  if (c.virtual_loss == "visits") return VirtualLoss::Visits;
  if (c.virtual_loss == "weighted") return VirtualLoss::Weighted;
  throw std::invalid_argument("search.virtual_loss: expected visits or weighted, got '" +
                              c.virtual_loss + "'");
}

// ---- The rules.

namespace {

class PlainMcts : public SearchRules {
 public:
  explicit PlainMcts(const SearchConfig& c)
      : c_(c.mcts_c), m_(c.mcts_m), m_final_(c.mcts_m_final), depth_(c.mcts_depth),
        weighted_(searchVirtualLoss(c) == VirtualLoss::Weighted), w_(c.virtual_loss_weight) {}
  double score(const Node& parent, const Node& child) const override {
    const double vl = weighted_ ? w_ : 1.0;
    const double n_sa = child.visits + vl * child.in_flight;
    const double n_s = parent.node_visits + vl * parent.node_in_flight;
    double q = meanBestM(child.results, m_);
    if (weighted_ && child.in_flight > 0) {
      // Pending visits count as zero rewards in the mean.
      const double k = std::min<double>(m_, child.results.size());
      q = k > 0 ? q * k / (k + w_ * child.in_flight) : 0.0;
    }
    return uctScore(q, n_s, n_sa, c_);
  }
  double finalScore(const Node& child) const override { return meanBestM(child.results, m_final_); }
  bool usesPriors() const override { return false; }
  int initialVisits() const override { return 0; }
  bool greedyRollout() const override { return false; }
  int maxDepth() const override { return depth_; }
  int keep() const override { return std::max(m_, m_final_); }
  int qM() const override { return m_; }

 private:
  double c_;
  int m_, m_final_, depth_;
  bool weighted_;
  double w_;
};

class GuidedMcts : public SearchRules {
 public:
  explicit GuidedMcts(const SearchConfig& c)
      : m_(c.more_m), depth_(c.more_depth),
        w_(searchVirtualLoss(c) == VirtualLoss::Weighted ? c.virtual_loss_weight : 1.0) {}
  double score(const Node&, const Node& child) const override {
    // A pending visit adds to N(s, a) and nothing to the sum: (3) with a virtual loss.
    return moreScore(child.prior, child.results, m_, child.visits + w_ * child.in_flight);
  }
  double finalScore(const Node& child) const override {
    return moreFinal(child.prior, child.results);
  }
  bool usesPriors() const override { return true; }
  int initialVisits() const override { return 1; }
  bool greedyRollout() const override { return true; }
  int maxDepth() const override { return depth_; }
  int keep() const override { return m_; }
  int qM() const override { return m_; }

 private:
  int m_, depth_;
  double w_;
};

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// A grasp evaluation that may already be known.
struct GraspTicket {
  bool ready = false;
  nets::GraspResult result;
  std::future<nets::GraspResult> future;
  uint64_t key = 0;
};

}  // namespace

std::unique_ptr<SearchRules> makeRules(Method m, const SearchConfig& cfg) {
  if (m == Method::Mcts) return std::make_unique<PlainMcts>(cfg);
  if (m == Method::More) return std::make_unique<GuidedMcts>(cfg);
  throw std::invalid_argument("the PPN policy does not search");
}

// ---- Grasp cache.

bool GraspCache::find(uint64_t key, nets::GraspResult& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = map_.find(key);
  if (it == map_.end()) return false;
  out = it->second;
  return true;
}

void GraspCache::insert(uint64_t key, const nets::GraspResult& r) {
  nets::GraspResult small = r;
  small.map.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  map_.emplace(key, std::move(small));
}

size_t GraspCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return map_.size();
}

void GraspCache::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  map_.clear();
}

// ---- The search.

struct TreeSearch::Iteration {
  std::vector<int> path;      // the nodes below the root, root's child first
  int leaf = -1;
  bool fresh = false;         // the leaf is new: simulate its push
  bool rejected = false;
  bool abandoned = false;     // dropped in flight by an early stop
  Node::Reject reason = Node::Reject::None;
  sim::State from;            // the parent's state (fresh leaves)
  sim::Push push;
  int depth = 0;              // depth of the current rollout state
  sim::State state;
  std::shared_ptr<const sim::Observation> obs;
  GraspTicket grasp;
  nets::GraspResult leaf_grasp;
  float value = 0;            // max R of the current state
  bool terminal = false;      // the leaf node ends the search path
  bool rolling = false;
  bool recorded = false;      // the fresh leaf is in the tree (recordLeaf)
  std::vector<PushCandidate> cands;
  std::future<std::vector<float>> priors;
  std::vector<float> values;  // PPN values of cands, once known
  double reward = 0;
  int reward_depth = 0;
};

bool rejectedTransition(const Transition& t) {
  return t.report.start_blocked || t.report.moved.empty() || !t.report.left_workspace.empty();
}

namespace {
// The PPN's query points of a state's candidates.
std::vector<nets::PushPoint> pushPoints(const std::vector<PushCandidate>& cands) {
  std::vector<nets::PushPoint> pts;
  for (const PushCandidate& c : cands) pts.push_back({c.start.row, c.start.col, c.angle});
  return pts;
}

// Push indices in greedy order: by value, ties in candidate order.
std::vector<int> byValue(const std::vector<float>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return v[a] > v[b]; });
  return order;
}

// Adds the seconds of its scope to `to` (a thread-time counter), however the scope is left.
struct AddSeconds {
  double& to;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~AddSeconds() { to += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

// Makes the calling thread `by` nicer than it is (Linux: PRIO_PROCESS with a thread id acts on
// that thread alone); true when it then runs at that niceness.
bool lowerThisThreadsPriority(int by) {
  const id_t tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int now = ::getpriority(PRIO_PROCESS, tid);
  if (now == -1 && errno != 0) return false;
  const int want = std::min(19, now + by);
  if (::setpriority(PRIO_PROCESS, tid, want) != 0) return false;
  errno = 0;
  return ::getpriority(PRIO_PROCESS, tid) == want && errno == 0;
}
}  // namespace

TreeSearch::TreeSearch(const SearchConfig& cfg, const SearchContext& ctx)
    : cfg_(cfg), ctx_(ctx), method_(searchMethod(cfg)), rules_(makeRules(method_, cfg)) {
  if (!ctx.pool || !ctx.renderer || !ctx.gpn || !ctx.ppn || !ctx.transitions || !ctx.grasps)
    throw std::invalid_argument("search: incomplete context");
  if (ctx.pool->size() < cfg.threads)
    throw std::invalid_argument("search: the pool has fewer worlds than threads");
  if (cfg.budget_counts != "started" && cfg.budget_counts != "finished" && cfg.budget_counts != "auto")
    throw std::invalid_argument("search.budget_counts: expected auto, started or finished, got '" +
                                cfg.budget_counts + "'");
  if (cfg.tree_nice < 0 || cfg.tree_nice > 19)
    throw std::invalid_argument("search.tree_nice: expected 0..19, got " + std::to_string(cfg.tree_nice));
  count_finished_ = cfg.budget_counts == "finished" || (cfg.budget_counts == "auto" && method_ == Method::More);
  device_render_ = ctx.gpn->rendersStates();
}

bool TreeSearch::budgetStarted() const {
  return (count_finished_ ? done_iterations_ : started_) >= cfg_.budget;
}

TreeSearch::~TreeSearch() {
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    pool_quit_ = true;
  }
  pool_wake_.notify_all();
  for (std::thread& t : pool_) t.join();
}

void TreeSearch::poolLoop(int thread) {
  uint64_t seen = 0;
  for (;;) {
    uint64_t seed = 0;
    {
      std::unique_lock<std::mutex> lock(pool_mutex_);
      pool_wake_.wait(lock, [&] { return pool_quit_ || generation_ != seen; });
      if (pool_quit_) return;
      seen = generation_;
      seed = pool_seed_;
    }
    const std::exception_ptr error = workerCaught(thread, seed);
    std::lock_guard<std::mutex> lock(pool_mutex_);
    if (error && !pool_error_) pool_error_ = error;
    if (--pool_busy_ == 0) pool_idle_.notify_all();
  }
}

std::exception_ptr TreeSearch::workerCaught(int thread, uint64_t seed) {
  try {
    worker(thread, seed);
    return nullptr;
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;  // the others start nothing more, and stop what they ponder
    abandon_.store(true, std::memory_order_relaxed);
    ponder_stop_.store(true, std::memory_order_relaxed);
    return std::current_exception();
  }
}

void TreeSearch::runThreads(uint64_t seed) {
  if (!cfg_.thread_pool) {
    std::vector<std::exception_ptr> errors(cfg_.threads);
    std::vector<std::thread> threads;
    for (int t = 1; t < cfg_.threads; ++t)
      threads.emplace_back([this, t, seed, &errors] { errors[t] = workerCaught(t, seed); });
    errors[0] = workerCaught(0, seed);
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
    return;
  }
  if (pool_.empty() && cfg_.threads > 1) {
    // Each pool thread renices itself once and reports it before it waits for a search.
    pool_reniced_.assign(cfg_.threads - 1, 0);
    std::atomic<int> ready{0};
    for (int t = 1; t < cfg_.threads; ++t)
      pool_.emplace_back([this, t, &ready] {
        if (cfg_.tree_nice > 0) pool_reniced_[t - 1] = lowerThisThreadsPriority(cfg_.tree_nice) ? 1 : 0;
        ready.fetch_add(1, std::memory_order_release);
        poolLoop(t);
      });
    while (ready.load(std::memory_order_acquire) < cfg_.threads - 1) std::this_thread::yield();
  }
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    pool_seed_ = seed;
    pool_busy_ = cfg_.threads - 1;
    pool_error_ = nullptr;
    ++generation_;
  }
  pool_wake_.notify_all();
  std::exception_ptr error = workerCaught(0, seed);
  std::unique_lock<std::mutex> lock(pool_mutex_);
  pool_idle_.wait(lock, [&] { return pool_busy_ == 0; });
  if (!error) error = pool_error_;
  if (error) std::rethrow_exception(error);
}

int TreeSearch::outstandingVirtualLoss() const {
  int s = 0;
  for (int i = 0; i < tree_.size(); ++i)
    s += tree_.node(i).in_flight + tree_.node(i).node_in_flight;
  return s;
}

TreeSearch::Select TreeSearch::select(Iteration& it) {
  int i = 0;
  it.path.clear();
  for (;;) {
    Node& n = tree_.node(i);
    if (i != 0 && n.terminal) {
      it.leaf = i;
      it.fresh = false;
      break;
    }
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    bool pending = false, any_valid = false;
    for (int c = n.first_child; c >= 0 && c < n.first_child + n.num_children; ++c) {
      const Node& ch = tree_.node(c);
      if (ch.status == Node::Status::Invalid) continue;
      any_valid = true;
      if (ch.status == Node::Status::Expanding) {
        pending = true;
        continue;
      }
      const double s = rules_->score(n, ch);
      if (s > best_score) best_score = s, best = c;
    }
    if (best < 0) {
      if (pending) return Select::Stall;
      if (i == 0) return Select::Dead;
      if (!any_valid) {
        // Every push from here was rejected: a dead end, scored by its own grasp value.
        n.terminal = true;
        n.reward = static_cast<float>(
            terminalReward(n.grasp.value, cfg_.grasp_threshold, cfg_.reward_delta));
        it.leaf = i;
        it.fresh = false;
        break;
      }
      return Select::Stall;
    }
    it.path.push_back(best);
    Node& ch = tree_.node(best);
    if (ch.status == Node::Status::Unexpanded) {
      ch.status = Node::Status::Expanding;
      it.leaf = best;
      it.fresh = true;
      it.from = n.state;
      it.push = ch.push.push;
      it.depth = ch.depth;
      break;
    }
    i = best;
  }
  if (it.path.empty()) return Select::Dead;
  // The virtual loss of the pending visit.
  int parent = 0;
  for (int e : it.path) {
    tree_.node(e).in_flight++;
    tree_.node(parent).node_in_flight++;
    parent = e;
  }
  if (!it.fresh) {
    it.reward = tree_.node(it.leaf).reward;
    it.reward_depth = tree_.node(it.leaf).depth;
  }
  ++started_;
  return Select::Ok;
}

void TreeSearch::backup(Iteration& it, SearchStats& st) {
  // Under mutex_.
  int parent = 0;
  std::vector<int> parents;
  for (int e : it.path) parents.push_back(parent), parent = e;
  Node& leaf = tree_.node(it.leaf);
  // Counting finished iterations, one that comes back after the last of the budget is dropped.
  if (count_finished_ && done_iterations_ >= cfg_.budget && !it.rejected) it.abandoned = true;
  if (it.abandoned) {
    // Only its virtual loss is taken back; a leaf never simulated is unexpanded again.
    if (leaf.status == Node::Status::Expanding) leaf.status = Node::Status::Unexpanded;
    ++st.abandoned;
    --started_;
  } else if (it.rejected) {
    // A rejected push frees its slot of the budget.
    leaf.status = Node::Status::Invalid;
    leaf.reject = it.reason;
    ++st.rejected;
    --started_;
  }
  const bool counts = !it.rejected && !it.abandoned;
  for (size_t k = it.path.size(); k-- > 0;) {
    Node& e = tree_.node(it.path[k]);
    Node& p = tree_.node(parents[k]);
    e.in_flight--;
    p.node_in_flight--;
    if (!counts) continue;
    const double r = it.reward * std::pow(cfg_.discount, it.reward_depth - e.depth);
    Tree::addResult(e, static_cast<float>(r), rules_->keep());
    e.visits++;
    p.node_visits++;
  }
  if (counts) {
    // N(s) of the leaf itself (it is the s of its own children).
    leaf.node_visits++;
    ++done_iterations_;
  }
  if (done_iterations_ >= cfg_.budget) {
    stop_ = true;
    // What is still in flight is beyond the budget.
    if (count_finished_) abandon_.store(true, std::memory_order_relaxed);
  }
  checkEarlyStop();
}

void TreeSearch::checkEarlyStop() {
  // Early stop: a graspable node was expanded and every node of its level below the same
  // parent is expanded or rejected (checked as each leaf is expanded and on every backup, as
  // siblings finish).
  if (early_stop_) return;
  if (cfg_.early_stop && (!cfg_.collection || done_iterations_ >= cfg_.min_rollouts)) {
    for (int pi : graspable_parents_) {
      const Node& p = tree_.node(pi);
      bool full = true;
      for (int c = p.first_child; full && c < p.first_child + p.num_children; ++c) {
        const Node::Status s = tree_.node(c).status;
        full = s == Node::Status::Expanded || s == Node::Status::Invalid;
      }
      if (full) {
        stop_ = early_stop_ = true;
        abandon_.store(true, std::memory_order_relaxed);
        break;
      }
    }
  }
}

void TreeSearch::worker(int thread, uint64_t seed) {
  sim::World& world = ctx_.pool->world(thread);
  std::mt19937_64 rng(splitmix(seed ^ splitmix(static_cast<uint64_t>(thread) + 1)));
  SearchStats st;
  // A thread of its own (not the caller's, which runs thread 0) may be made nicer.
  // (A pool thread was reniced once, when it started.)
  if (thread > 0 && cfg_.thread_pool)
    st.reniced = pool_reniced_[thread - 1];
  else if (thread > 0 && cfg_.tree_nice > 0)
    st.reniced = lowerThisThreadsPriority(cfg_.tree_nice) ? 1 : 0;
  const int max_depth = rules_->maxDepth();
  const double thr = cfg_.grasp_threshold;

  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  // Without an observation (the evaluator renders states: device_render_) the state itself
  // goes, and the evaluator's drawing comes back with the result where want_obs.
  auto submit = [&](const sim::State& s, const std::shared_ptr<const sim::Observation>& obs, bool want_obs) {
    GraspTicket g;
    const AddSeconds timed{st.submit_s};  // on every return
    g.key = s.hash();
    if (ctx_.grasps->find(g.key, g.result)) {
      g.ready = true;
      ++st.grasp_cache_hits;
      return g;
    }
    nets::GraspQuery q;
    q.obs = obs;
    if (!obs) {
      q.state = std::make_shared<const sim::State>(s);
      q.want_obs = want_obs;
      ++st.device_renders;
    }
    g.future = ctx_.gpn->submitGrasp(std::move(q));
    ++st.grasp_evals;
    return g;
  };
  auto submitGrasp = [&](Iteration& it) { it.grasp = submit(it.state, it.obs, it.depth < max_depth); };
  // Null: the push was cut short because what is in flight is being dropped (abandon_).
  auto transition = [&](const sim::State& from, const sim::Push& push) {
    const Clock::time_point t0 = Clock::now();
    auto t = ctx_.transitions->get(from, push, world, &abandon_);
    st.sim_s += since(t0);
    return t;
  };
  auto renderOf = [&](const sim::State& s) {
    const Clock::time_point t0 = Clock::now();
    auto o = std::make_shared<const sim::Observation>(ctx_.renderer->render(s));
    st.render_s += since(t0);
    return o;
  };
  auto awaitPriors = [&](Iteration& it) {
    const Clock::time_point t0 = Clock::now();
    it.values = it.priors.get();
    st.wait_s += since(t0);
  };
  auto await = [&](GraspTicket& g) -> const nets::GraspResult& {
    if (!g.ready) {
      const Clock::time_point t0 = Clock::now();
      g.result = g.future.get();
      st.wait_s += since(t0);
      g.ready = true;
      // (The cache keeps no observations: a state found there is rendered where needed.)
      std::shared_ptr<const sim::Observation> drawn = std::move(g.result.obs);
      ctx_.grasps->insert(g.key, g.result);
      g.result.obs = std::move(drawn);
    }
    return g.result;
  };
  auto awaitGrasp = [&](Iteration& it) -> const nets::GraspResult& { return await(it.grasp); };
  // The observation of it.state, where its grasp query went without one: the evaluator's
  // drawing (awaiting the query), else (a cached grasp value) rendered here.
  auto observe = [&](Iteration& it) {
    if (it.obs) return;
    if (it.grasp.ready || it.grasp.future.valid()) it.obs = await(it.grasp).obs;
    if (!it.obs) it.obs = renderOf(it.state);
  };
  // A state's observation, or none where the evaluator draws it and nothing needs it before
  // its grasp value comes back.
  auto obsUnlessDrawn = [&](const sim::State& s, bool needed_now) {
    return device_render_ && !needed_now ? nullptr : renderOf(s);
  };
  auto candidates = [&](const sim::Observation& obs, const sim::State& s) {
    const Clock::time_point t0 = Clock::now();
    auto c = this->candidates(s, obs, seed_);
    st.sample_s += since(t0);
    return c;
  };
  auto candidatesOf = [&](Iteration& it) {
    observe(it);
    return candidates(*it.obs, it.state);
  };
  // A uniformly random order of n candidates.
  auto shuffled = [&](size_t n) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    return order;
  };
  // The first of `order` (at most rollout_tries of them) that leads on from s, or null (none
  // does, or a push was cut short: then abandon_ is set).
  auto firstValid = [&](const sim::State& s, const std::vector<PushCandidate>& cands,
                        const std::vector<int>& order) -> std::shared_ptr<const Transition> {
    for (int k = 0; k < std::min<int>(cfg_.rollout_tries, order.size()); ++k) {
      auto t = transition(s, cands[order[k]].push);
      if (!t || !rejectedTransition(*t)) return t;
    }
    return nullptr;
  };
  auto dropped = [&] { return abandon_.load(std::memory_order_relaxed); };
  const bool greedy = rules_->greedyRollout();
  // search.leaf_ahead: a fresh leaf's rollout is simulated before the leaf's grasp value is
  // awaited (both rollout kinds). search.rollout_ahead: a rollout is simulated whole before any
  // of its grasp values is awaited (a greedy one still waits on each state's push values).
  const bool leaf_ahead = cfg_.leaf_ahead == 2 || (cfg_.leaf_ahead == 1 && cfg_.threads > 1);
  const bool ahead = leaf_ahead || ((!greedy || cfg_.greedy_ahead) &&
                                    (cfg_.rollout_ahead == 2 || (cfg_.rollout_ahead == 1 && cfg_.threads > 1)));
  // With several threads (or pending leaves) MORE values the pushes of a state below the depth
  // limit as its grasp value is asked for, not after it comes back: the two queries then wait
  // together. If the state turns out to be graspable, the push values are not needed and their
  // future is dropped. One thread answered directly gains nothing from it, so it asks after.
  const bool early_priors = cfg_.threads > 1 || cfg_.pending > 1;
  // The push values of a state's candidates, asked for (and counted).
  auto ask = [&](const std::shared_ptr<const sim::Observation>& obs, const std::vector<PushCandidate>& cands) {
    ++st.push_evals;
    st.pushes_valued += cands.size();
    const Clock::time_point t0 = Clock::now();
    auto f = ctx_.ppn->submitPushes({obs, pushPoints(cands)});
    st.submit_s += since(t0);
    return f;
  };
  auto submitPriors = [&](Iteration& it) {
    if (it.cands.empty()) it.cands = candidatesOf(it);
    if (it.cands.empty() || it.priors.valid()) return;
    observe(it);
    it.priors = ask(it.obs, it.cands);
  };
  auto dropPriors = [](Iteration& it) {
    it.cands.clear();
    it.values.clear();
    it.priors = {};
  };
  auto valued = [](const Iteration& it) { return it.values.size() == it.cands.size(); };
  auto known = [](GraspTicket& g) {
    return g.ready || (g.future.valid() && g.future.wait_for(std::chrono::seconds(0)) == std::future_status::ready);
  };
  // A rollout from it.state (its candidates, and for a greedy rollout their values, already in
  // it), simulated to its end with each state's grasp value asked for but not awaited. A
  // greedy rollout needs each later state's push values to order its pushes: they are asked
  // for with the state's grasp value and awaited (at once with the constant prior); a state
  // whose grasp value is back by then and graspable ends the chain. Sets it.abandoned where
  // dropped. `stop`, where given, is asked before each push: true ends the chain there.
  struct Step {
    int depth;
    GraspTicket grasp;
  };
  auto simulateChain = [&](Iteration& it, std::vector<Step>& chain, const std::function<bool()>& stop) {
    sim::State s = it.state;
    if (it.cands.empty()) observe(it);
    std::shared_ptr<const sim::Observation> obs = it.obs;
    std::vector<PushCandidate> cands = it.cands;
    std::vector<float> values = it.values;
    std::future<std::vector<float>> asked;  // the push values of s (greedy)
    for (int depth = it.depth; depth < max_depth; ++depth) {
      if (dropped()) {
        it.abandoned = true;
        return;
      }
      if (stop && stop()) return;
      if (cands.empty()) cands = candidates(*obs, s);
      if (greedy && values.size() != cands.size()) {
        if (!asked.valid()) asked = ask(obs, cands);
        const Clock::time_point t0 = Clock::now();
        values = asked.get();
        st.wait_s += since(t0);
        if (!chain.empty() && known(chain.back().grasp) && await(chain.back().grasp).value > thr) return;
      }
      const std::shared_ptr<const Transition> next =
          firstValid(s, cands, greedy ? byValue(values) : shuffled(cands.size()));
      cands.clear();
      values.clear();
      if (!next) {
        it.abandoned = dropped();
        return;  // no push leads on: the rollout ends at s
      }
      ++st.rollout_steps;
      s = next->next;
      // The chain's last state is only valued: the evaluator may draw it.
      const bool last = depth + 1 >= max_depth;
      obs = obsUnlessDrawn(s, !last);
      chain.push_back({depth + 1, submit(s, obs, !last)});
      if (greedy && !last) {
        cands = candidates(*obs, s);
        if (cands.empty()) return;  // nothing to push from s: the rollout ends there
        asked = ask(obs, cands);
      }
    }
  };

  // A fresh leaf's grasp value awaited: a graspable leaf, or one at the depth limit, ends its
  // path; any other gets its children's candidates (and with priors their values asked for).
  auto settleLeaf = [&](Iteration& it) {
    it.leaf_grasp = awaitGrasp(it);
    it.value = it.leaf_grasp.value;
    const bool graspable = it.value > thr;
    it.terminal = graspable || it.depth >= max_depth;
    if (it.terminal) dropPriors(it);
    else if (rules_->usesPriors()) {
      if (it.cands.empty() || !valued(it)) submitPriors(it);  // (asked for already with early_priors)
    } else if (it.cands.empty()) {
      it.cands = candidatesOf(it);
    }
  };
  // The settled leaf into the tree: its state, value, children (with their priors), and the
  // early stop's check. `chained`: its rollout was simulated ahead.
  auto recordLeaf = [&](Iteration& it, bool chained) {
    it.recorded = true;
    if (chained && it.terminal) ++st.chains_unused;
    if (!it.terminal && rules_->usesPriors() && !it.cands.empty() && !valued(it)) awaitPriors(it);
    const std::vector<float>& priors = it.values;
    const Clock::time_point t0 = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    Node& n = tree_.node(it.leaf);
    n.state = it.state;
    n.grasp = it.leaf_grasp;
    n.graspable = it.value > thr;
    n.terminal = it.terminal || it.cands.empty();
    n.reward = static_cast<float>(terminalReward(it.value, thr, cfg_.reward_delta));
    if (!n.terminal) tree_.addChildren(it.leaf, it.cands, priors, rules_->initialVisits());
    tree_.node(it.leaf).status = Node::Status::Expanded;
    it.terminal = tree_.node(it.leaf).terminal;
    if (it.terminal) {
      it.reward = n.reward;
      it.reward_depth = n.depth;
    }
    it.rolling = !it.terminal;
    const Node& done = tree_.node(it.leaf);  // (addChildren may have moved n)
    if (done.graspable && std::find(graspable_parents_.begin(), graspable_parents_.end(), done.parent) ==
                              graspable_parents_.end())
      graspable_parents_.push_back(done.parent);
    checkEarlyStop();
    st.tree_s += since(t0);
  };

  for (;;) {
    std::vector<Iteration> wave;
    Select last = Select::Ok;
    Clock::time_point tl = Clock::now();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (static_cast<int>(wave.size()) < cfg_.pending && !stop_ && !budgetStarted()) {
        Iteration it;
        last = select(it);
        if (last != Select::Ok) break;
        wave.push_back(std::move(it));
      }
      if (wave.empty()) {
        if (stop_ || budgetStarted()) break;  // nothing left to start
        if (last == Select::Dead) {
          stop_ = true;  // no push from the root is left
          break;
        }
      }
      st.tree_s += since(tl);
    }
    if (wave.empty()) {
      // Everything selectable is pending on other threads.
      ++st.stalls;
      const Clock::time_point t0 = Clock::now();
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      st.stall_s += since(t0);
      continue;
    }

    // Expansion: simulate each new leaf's push, render, ask for its grasp value.
    for (Iteration& it : wave) {
      if (!it.fresh) continue;
      if (dropped()) {
        it.abandoned = true;
        continue;
      }
      auto t = transition(it.from, it.push);
      if (!t) {
        it.abandoned = true;
        continue;
      }
      if (rejectedTransition(*t)) {
        it.rejected = true;
        it.reason = t->report.moved.empty() && !t->report.start_blocked ? Node::Reject::NoMotion
                                                                         : Node::Reject::Invalid;
        continue;
      }
      it.state = t->next;
      const bool priors_now = early_priors && rules_->usesPriors() && it.depth < max_depth;
      it.obs = obsUnlessDrawn(it.state, priors_now);
      submitGrasp(it);
      if (priors_now) submitPriors(it);
      ++st.expansions;
    }
    // With leaf_ahead, each fresh leaf below the depth limit gets its rollout now, while its
    // grasp value is on its way; the chain is read below if the leaf is not terminal.
    std::vector<std::vector<Step>> chains(wave.size());
    std::vector<char> chained(wave.size(), 0);
    if (leaf_ahead)
      for (size_t w = 0; w < wave.size(); ++w) {
        Iteration& it = wave[w];
        if (!it.fresh || it.rejected || it.abandoned || it.depth >= max_depth) continue;
        if (rules_->usesPriors()) submitPriors(it);  // (asked for already with early_priors)
        else if (it.cands.empty()) it.cands = candidatesOf(it);
        if (it.cands.empty()) continue;  // a dead end: terminal below
        if (greedy && !valued(it)) awaitPriors(it);
        // Before each of the chain's pushes: a leaf whose grasp value (and priors) came back
        // goes into the tree at once, so that the early stop sees it, and a terminal one ends
        // its chain.
        chained[w] = 1;
        const auto settled = [&] {
          const bool priors_back = !rules_->usesPriors() || valued(it) || !it.priors.valid() ||
                                   it.priors.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
          if (!it.recorded && priors_back && known(it.grasp)) {
            settleLeaf(it);
            recordLeaf(it, true);
          }
          return it.recorded && it.terminal;
        };
        simulateChain(it, chains[w], settled);
        ++st.leaves_ahead;
      }
    // search.sample_ahead: a random rollout's leaf still being evaluated has its candidates
    // sampled now (dropped below if the leaf turns out terminal).
    if (cfg_.sample_ahead && !rules_->usesPriors())
      for (size_t w = 0; w < wave.size(); ++w) {
        Iteration& it = wave[w];
        if (!it.fresh || it.rejected || it.abandoned || chained[w] || it.depth >= max_depth || !it.cands.empty() ||
            !it.obs || known(it.grasp))
          continue;
        it.cands = candidates(*it.obs, it.state);
        ++st.sampled_ahead;
      }
    for (Iteration& it : wave)
      if (it.fresh && !it.rejected && !it.abandoned && !it.recorded) settleLeaf(it);
    for (size_t w = 0; w < wave.size(); ++w) {
      Iteration& it = wave[w];
      if (it.fresh && !it.rejected && !it.abandoned && !it.recorded) recordLeaf(it, chained[w]);
    }

    if (ahead) {
      // Rollouts each simulated to its end first (their grasp values on their way; with
      // leaf_ahead, before the leaf's came back), then read up to the first graspable state.
      for (size_t w = 0; w < wave.size(); ++w) {
        Iteration& it = wave[w];
        if (it.rolling && !chained[w]) simulateChain(it, chains[w], nullptr);
      }
      for (size_t w = 0; w < wave.size(); ++w) {
        Iteration& it = wave[w];
        if (!it.rolling) continue;
        it.rolling = false;
        if (it.abandoned) continue;
        double value = it.value;
        int depth = it.depth;
        for (Step& step : chains[w]) {
          value = await(step.grasp).value;
          depth = step.depth;
          if (value > thr) break;
        }
        it.reward = terminalReward(value, thr, cfg_.reward_delta);
        it.reward_depth = depth;
      }
    }

    // Rollouts, in lockstep over the wave's leaves so that their evaluations batch.
    for (;;) {
      bool any = false;
      for (Iteration& it : wave) {
        if (!it.rolling) continue;
        if (dropped()) {
          it.rolling = false;
          it.abandoned = true;
          continue;
        }
        // The leaf's own candidates were valued for its children's priors already, and a
        // rollout state's as its grasp value was asked for.
        if (!rules_->greedyRollout()) {
          if (it.cands.empty()) it.cands = candidatesOf(it);
        } else if (it.cands.empty() || it.values.size() != it.cands.size()) {
          submitPriors(it);
        }
      }
      for (Iteration& it : wave) {
        if (!it.rolling) continue;
        std::vector<int> order;
        if (rules_->greedyRollout() && !it.cands.empty()) {
          if (!valued(it)) awaitPriors(it);
          order = byValue(it.values);
        } else {
          order = shuffled(it.cands.size());
        }
        const std::shared_ptr<const Transition> next = firstValid(it.state, it.cands, order);
        it.cands.clear();
        it.values.clear();
        if (!next) {
          // No push leads on: the rollout ends at this state.
          it.rolling = false;
          it.abandoned = dropped();
          it.reward = terminalReward(it.value, thr, cfg_.reward_delta);
          it.reward_depth = it.depth;
          continue;
        }
        ++st.rollout_steps;
        it.state = next->next;
        it.depth++;
        const bool priors_now = early_priors && rules_->greedyRollout() && it.depth < max_depth;
        it.obs = obsUnlessDrawn(it.state, priors_now);
        submitGrasp(it);
        if (priors_now) submitPriors(it);
        any = true;
      }
      if (!any) break;
      for (Iteration& it : wave) {
        if (!it.rolling) continue;
        it.value = awaitGrasp(it).value;
        if (it.value > thr || it.depth >= max_depth) {
          it.rolling = false;
          it.reward = terminalReward(it.value, thr, cfg_.reward_delta);
          it.reward_depth = it.depth;
          dropPriors(it);
        }
      }
    }

    tl = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    for (Iteration& it : wave) backup(it, st);
    st.tree_s += since(tl);
  }
  ponder(world, st);
  std::lock_guard<std::mutex> lock(mutex_);
  exits_.push_back(Clock::now());
  totals_.expansions += st.expansions;
  totals_.rejected += st.rejected;
  totals_.rollout_steps += st.rollout_steps;
  totals_.grasp_evals += st.grasp_evals;
  totals_.grasp_cache_hits += st.grasp_cache_hits;
  totals_.device_renders += st.device_renders;
  totals_.push_evals += st.push_evals;
  totals_.pushes_valued += st.pushes_valued;
  totals_.stalls += st.stalls;
  totals_.abandoned += st.abandoned;
  totals_.leaves_ahead += st.leaves_ahead;
  totals_.chains_unused += st.chains_unused;
  totals_.sampled_ahead += st.sampled_ahead;
  totals_.reniced += st.reniced;
  totals_.pondered += st.pondered;
  totals_.pondered_grasps += st.pondered_grasps;
  totals_.addTimes(st);  // done_s stays 0 in st: run() adds it after the join
}

int TreeSearch::bestRootChild(double* score) const {
  const Node& r = tree_.node(0);
  int best = -1;
  double best_score = 0;
  for (int c = r.first_child; c >= 0 && c < r.first_child + r.num_children; ++c) {
    const Node& ch = tree_.node(c);
    if (ch.status != Node::Status::Expanded || ch.results_seen == 0) continue;
    const double s = rules_->finalScore(ch);
    if (best < 0 || s > best_score || (s == best_score && ch.results_seen > tree_.node(best).results_seen)) {
      best = c;
      best_score = s;
    }
  }
  if (score) *score = best_score;
  return best;
}

void TreeSearch::ponder(sim::World& world, SearchStats& st) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--active_ == 0) {
      // The last thread of the search: the ones pondering stop (their push is cut short).
      ponder_stop_.store(true, std::memory_order_relaxed);
      return;
    }
    if (!next_seed_ || early_stop_ || ponder_phase_ == 3) return;
  }
  const AddSeconds timed{st.ponder_s};  // on every return
  bool setup = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (ponder_phase_ == 0) {
      // The likely next root: today's final choice, unless graspable (the next decision then
      // grasps) or unknown.
      const int c = bestRootChild(nullptr);
      if (c < 0 || tree_.node(c).graspable || tree_.node(c).terminal) {
        ponder_phase_ = 3;
        return;
      }
      ponder_state_ = tree_.node(c).state;
      ponder_phase_ = 1;
      setup = true;
    }
  }
  if (setup) {
    // Its candidates as the next decision's root will have them, in the order that decision
    // expands them: candidate order (plain MCTS's unvisited children, MORE's equal priors), or
    // MORE's priors, highest first.
    const auto obs = std::make_shared<const sim::Observation>(ctx_.renderer->render(ponder_state_));
    std::vector<PushCandidate> cands = candidates(ponder_state_, *obs, *next_seed_);
    if (rules_->usesPriors() && cands.size() > 1) {
      std::vector<PushCandidate> sorted;
      for (int i : byValue(ctx_.ppn->submitPushes({obs, pushPoints(cands)}).get())) sorted.push_back(cands[i]);
      cands.swap(sorted);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ponder_cands_ = std::move(cands);
    ponder_phase_ = 2;
  }
  for (;;) {
    PushCandidate job;
    bool have = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (ponder_phase_ == 3) return;
      if (ponder_phase_ == 2) {
        if (ponder_next_ >= ponder_cands_.size()) return;
        job = ponder_cands_[ponder_next_++];
        have = true;
      }
    }
    if (ponder_stop_.load(std::memory_order_relaxed)) return;
    if (!have) {  // another thread is sampling the candidates
      std::this_thread::sleep_for(std::chrono::microseconds(20));
      continue;
    }
    auto t = ctx_.transitions->get(ponder_state_, job.push, world, &ponder_stop_);
    if (!t) return;  // cut short: the search is over
    ++st.pondered;
    if (rejectedTransition(*t)) continue;
    // Its grasp value, asked for now and read by the next decision (a state already valued is
    // not asked again).
    const uint64_t key = t->next.hash();
    nets::GraspResult known;
    if (ctx_.grasps->find(key, known)) continue;
    nets::GraspQuery q;
    q.obs = std::make_shared<const sim::Observation>(ctx_.renderer->render(t->next));
    auto f = ctx_.gpn->submitGrasp(std::move(q));
    ++st.pondered_grasps;
    std::lock_guard<std::mutex> lock(ponder_grasps_mutex_);
    ponder_grasps_.emplace_back(key, std::move(f));
  }
}

std::vector<PushCandidate> TreeSearch::candidates(const sim::State& s, const sim::Observation& obs,
                                                  uint64_t seed) const {
  return samplePushes(obs, ctx_.renderer->workspace(), seed ^ s.hash(), cfg_.sampler);
}

SearchResult TreeSearch::run(const sim::State& root, std::shared_ptr<const sim::Observation> obs,
                             const nets::GraspResult& root_grasp, uint64_t seed,
                             const std::vector<PushCandidate>* root_candidates,
                             std::optional<uint64_t> next_seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const long long misses0 = static_cast<long long>(ctx_.transitions->misses());
  const long long hits0 = static_cast<long long>(ctx_.transitions->hits());
  tree_.reset(root);
  graspable_parents_.clear();
  started_ = done_iterations_ = 0;
  exits_.clear();
  stop_ = early_stop_ = false;
  abandon_.store(false);
  seed_ = seed;
  totals_ = {};
  // search.ponder: what the last decision's idle threads asked of the GPN, read into the cache.
  {
    std::lock_guard<std::mutex> lock(ponder_grasps_mutex_);
    for (auto& [key, f] : ponder_grasps_) {
      try {
        ctx_.grasps->insert(key, f.get());
      } catch (const std::exception&) {
        // Work done ahead only: the state is asked for again where the search reaches it.
      }
    }
    ponder_grasps_.clear();
  }
  next_seed_.reset();
  if (cfg_.ponder && next_seed) next_seed_ = *next_seed;
  ponder_stop_.store(false);
  ponder_phase_ = 0;
  ponder_next_ = 0;
  ponder_cands_.clear();
  active_ = cfg_.threads;
  SearchResult res;
  {
    Node& r = tree_.node(0);
    r.grasp = root_grasp;
    r.graspable = root_grasp.value > cfg_.grasp_threshold;
    r.status = Node::Status::Expanded;
  }
  // The root's children, with their priors.
  std::vector<PushCandidate> cands = root_candidates ? *root_candidates : candidates(root, *obs, seed);
  if (root_candidates) ++totals_.sampled_ahead;
  std::vector<float> priors;
  if (rules_->usesPriors() && !cands.empty()) {
    priors = ctx_.ppn->submitPushes({obs, pushPoints(cands)}).get();
    totals_.push_evals++;
    totals_.pushes_valued += cands.size();
  }
  tree_.addChildren(0, cands, priors, rules_->initialVisits());
  if (!cands.empty()) {
    runThreads(seed);
    const auto end = std::chrono::steady_clock::now();
    for (const auto& e : exits_) totals_.done_s += std::chrono::duration<double>(end - e).count();
  }
  // The final choice.
  if (const int c = bestRootChild(&res.score); c >= 0) {
    res.found = true;
    res.child = c;
    res.push = tree_.node(c).push;
  }
  totals_.iterations = done_iterations_;
  totals_.early_stop = early_stop_;
  totals_.nodes = tree_.size();
  for (int i = 0; i < tree_.size(); ++i)
    if (tree_.node(i).status == Node::Status::Expanded)
      totals_.max_depth = std::max(totals_.max_depth, tree_.node(i).depth);
  totals_.simulated = static_cast<long long>(ctx_.transitions->misses()) - misses0;
  totals_.cache_hits = static_cast<long long>(ctx_.transitions->hits()) - hits0;
  totals_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.stats = totals_;
  return res;
}

}  // namespace engine
